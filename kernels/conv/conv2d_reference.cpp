// Direct convolution reference (see conv2d_reference.h).
#include "kernels/conv/conv2d_reference.h"

#include <cmath>

namespace irtrack {

void conv2d_reference(const Conv2dShape& s, const float* x, const float* w, const float* bias, Activation act,
                      float* y, int64_t plane_begin, int64_t plane_end) {
  const int64_t icg = s.ic / s.groups, ocg = s.oc / s.groups;
  for (int64_t plane = plane_begin; plane < plane_end; ++plane) {
    const int64_t n = plane / s.oc, oc = plane % s.oc, g = oc / ocg;
    const float* wo = w + oc * icg * s.kh * s.kw;
    float* yo = y + plane * s.oh * s.ow;
    for (int64_t oy = 0; oy < s.oh; ++oy) {
      for (int64_t ox = 0; ox < s.ow; ++ox) {
        float acc = 0.0f;
        for (int64_t c = 0; c < icg; ++c) {
          const float* xc = x + ((n * s.ic) + g * icg + c) * s.ih * s.iw;
          const float* wc = wo + c * s.kh * s.kw;
          for (int64_t ky = 0; ky < s.kh; ++ky) {
            const int64_t iy = oy * s.stride_h - s.pad_top + ky * s.dil_h;
            if (iy < 0 || iy >= s.ih) continue;
            for (int64_t kx = 0; kx < s.kw; ++kx) {
              const int64_t ix = ox * s.stride_w - s.pad_left + kx * s.dil_w;
              if (ix < 0 || ix >= s.iw) continue;
              acc = std::fma(xc[iy * s.iw + ix], wc[ky * s.kw + kx], acc);
            }
          }
        }
        if (bias) acc += bias[oc];
        yo[oy * s.ow + ox] = activate_ref(act, acc);
      }
    }
  }
}

}  // namespace irtrack

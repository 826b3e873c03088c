// Max pooling reference (see maxpool_reference.h).
#include "kernels/pool/maxpool_reference.h"

#include <cmath>
#include <limits>

namespace irtrack {

void maxpool2d_reference(const Pool2dShape& s, const float* x, float* y, int64_t plane_begin, int64_t plane_end) {
  for (int64_t p = plane_begin; p < plane_end; ++p) {
    const float* xp = x + p * s.ih * s.iw;
    float* yp = y + p * s.oh * s.ow;
    for (int64_t oy = 0; oy < s.oh; ++oy) {
      for (int64_t ox = 0; ox < s.ow; ++ox) {
        float m = -std::numeric_limits<float>::infinity();
        for (int64_t ky = 0; ky < s.kh; ++ky) {
          const int64_t iy = oy * s.stride_h - s.pad_top + ky * s.dil_h;
          if (iy < 0 || iy >= s.ih) continue;
          for (int64_t kx = 0; kx < s.kw; ++kx) {
            const int64_t ix = ox * s.stride_w - s.pad_left + kx * s.dil_w;
            if (ix < 0 || ix >= s.iw) continue;
            const float v = xp[iy * s.iw + ix];
            if (v > m || std::isnan(v)) m = v;
            if (std::isnan(m)) break;
          }
        }
        yp[oy * s.ow + ox] = m;
      }
    }
  }
}

}  // namespace irtrack

// 2-D max pooling, scalar reference: NCHW float32, kernel, stride, padding, dilation
// (padding never wins: padded taps are skipped, as ONNX's -inf padding). NaN propagates
// (a NaN tap makes the output NaN, as PyTorch).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace irtrack {

struct Pool2dShape {
  int64_t n = 1, c = 0, ih = 0, iw = 0, oh = 0, ow = 0;
  int64_t kh = 1, kw = 1, stride_h = 1, stride_w = 1, pad_top = 0, pad_left = 0, dil_h = 1, dil_w = 1;
};

// Planes [plane_begin, plane_end) of the n*c planes.
void maxpool2d_reference(const Pool2dShape& s, const float* x, float* y, int64_t plane_begin, int64_t plane_end);

// One output of one plane: the taps in (ky, kx) order, the first NaN met wins.
inline float maxpool2d_at(const Pool2dShape& s, const float* plane, int64_t oy, int64_t ox) {
  float m = -std::numeric_limits<float>::infinity();
  for (int64_t ky = 0; ky < s.kh; ++ky) {
    const int64_t iy = oy * s.stride_h - s.pad_top + ky * s.dil_h;
    if (iy < 0 || iy >= s.ih) continue;
    for (int64_t kx = 0; kx < s.kw; ++kx) {
      const int64_t ix = ox * s.stride_w - s.pad_left + kx * s.dil_w;
      if (ix < 0 || ix >= s.iw) continue;
      const float v = plane[iy * s.iw + ix];
      if (std::isnan(v)) return v;
      if (v > m) m = v;
    }
  }
  return m;
}

}  // namespace irtrack

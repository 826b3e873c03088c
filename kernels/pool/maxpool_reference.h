// 2-D max pooling, scalar reference: NCHW float32, kernel, stride, padding, dilation
// (padding never wins: padded taps are skipped, as ONNX's -inf padding). NaN propagates
// (a NaN tap makes the output NaN, as PyTorch).
#pragma once

#include <cstdint>

namespace irtrack {

struct Pool2dShape {
  int64_t n = 1, c = 0, ih = 0, iw = 0, oh = 0, ow = 0;
  int64_t kh = 1, kw = 1, stride_h = 1, stride_w = 1, pad_top = 0, pad_left = 0, dil_h = 1, dil_w = 1;
};

// Planes [plane_begin, plane_end) of the n*c planes.
void maxpool2d_reference(const Pool2dShape& s, const float* x, float* y, int64_t plane_begin, int64_t plane_end);

}  // namespace irtrack

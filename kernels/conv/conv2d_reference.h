// 2-D convolution, scalar reference: NCHW float32, weights [OC, IC/groups, KH, KW], any kernel
// size, stride, padding (top, left, bottom, right), dilation and group count (depthwise when
// groups == IC == OC), fused bias and activation.
//
// Order of operations (the contract a fast kernel keeps to be bit-identical): each output is
// acc = 0; for ic in the group, kh, kw (this order, i.e. the GEMM's K = ic*KH*KW + kh*KW + kw):
// acc = fma(x, w, acc), taps in the padding skipped; then acc + bias; then the activation.
#pragma once

#include <cstdint>

#include "kernels/eltwise/activation_reference.h"

namespace irtrack {

struct Conv2dShape {
  int64_t n = 1, ic = 0, ih = 0, iw = 0;
  int64_t oc = 0, oh = 0, ow = 0;
  int64_t kh = 1, kw = 1;
  int64_t stride_h = 1, stride_w = 1;
  int64_t pad_top = 0, pad_left = 0;
  int64_t dil_h = 1, dil_w = 1;
  int64_t groups = 1;
};

// Output size along one axis (ONNX's formula, floor); <= 0 means the input is too small.
inline int64_t conv_out_size(int64_t in, int64_t k, int64_t stride, int64_t pad_begin, int64_t pad_end,
                             int64_t dil) {
  return (in + pad_begin + pad_end - dil * (k - 1) - 1) / stride + 1;
}

// Output planes [plane_begin, plane_end) of the n*oc planes (one plane = one (n, oc) pair), for
// splitting over threads; bias may be null.
void conv2d_reference(const Conv2dShape& s, const float* x, const float* w, const float* bias, Activation act,
                      float* y, int64_t plane_begin, int64_t plane_end);

inline int64_t conv2d_flops(const Conv2dShape& s) {
  return 2 * s.n * s.oc * s.oh * s.ow * (s.ic / s.groups) * s.kh * s.kw;
}

}  // namespace irtrack

// The DFL head's box-side decoding as one pass: the graph's Reshape [B, S * R, A] ->
// [B, S, R, A], Transpose to [B, R, S, A], Softmax over the R bins and the 1x1 Conv of R bins
// to one value (weights w, optional bias), computed without storing the three intermediates:
//   out[b][s][a] = sum_i w[i] * softmax_i(x[b][s * R + i][a])  (+ bias)
// The softmax is softmax_reference's (max by fmax in bin order, e_i = exp_poly(x_i - max),
// a float sum of e_i in bin order, then e_i / sum) and the sum the convolution's (fma from 0 in
// bin order, then + bias), so the result has the four nodes' bits. Scalar reference plus
// per-ISA xsimd rows (dfl_expectation_simd.cpp) across anchors, bit-identical.
#pragma once

#include <cmath>
#include <cstdint>

#include "kernels/common/isa.h"
#include "kernels/eltwise/exp_poly.h"

namespace irtrack {

constexpr int64_t kMaxDflBins = 32;

struct DflArgs {
  const float* x = nullptr;     // [B][S * R][A]
  const float* w = nullptr;     // [R]
  const float* bias = nullptr;  // one value, or null
  float* out = nullptr;         // [B][S][A], rows out_stride apart
  int64_t bins = 0;             // R, 1..kMaxDflBins
  int64_t anchors = 0;          // A
  int64_t out_stride = 0;       // floats from one output row to the next; 0: A (a piece of a
                                // wider output when larger: one level's anchors of the head's)
  int64_t out_row_stride() const { return out_stride ? out_stride : anchors; }
};

// Anchor p of row `row` (row = b * S + s), the reference's operations (SIMD tails use it too).
inline float dfl_reference_anchor(const DflArgs& a, int64_t row, int64_t p) {
  const int64_t r = a.bins, n = a.anchors;
  const float* xv = a.x + row * r * n + p;
  float m = xv[0];
  for (int64_t i = 1; i < r; ++i) m = std::fmax(m, xv[i * n]);
  float e[kMaxDflBins];
  float sum = 0.0f;
  for (int64_t i = 0; i < r; ++i) {
    e[i] = exp_poly(xv[i * n] - m);
    sum += e[i];
  }
  float acc = 0.0f;
  for (int64_t i = 0; i < r; ++i) acc = std::fma(e[i] / sum, a.w[i], acc);
  if (a.bias) acc += *a.bias;
  return acc;
}

// Rows [row_begin, row_end) of the B * S rows of A anchors; row `row` into out + row * out_row_stride().
void dfl_reference(const DflArgs& a, int64_t row_begin, int64_t row_end);

struct DflTable {
  const char* isa;
  void (*rows)(const DflArgs& a, int64_t row_begin, int64_t row_end);
};

// Null for the scalar ISA and SSE4.2 (no FMA for exp_poly's and the sum's std::fma): the
// reference runs there.
const DflTable* dfl_table(Isa isa);

}  // namespace irtrack

// The ASFF fusion's weighted sum of n same-shaped maps by per-pixel weights:
//   out[b][c][p] = ((x_0[b][c][p] * w[b][k_0][p] + x_1[b][c][p] * w[b][k_1][p]) + x_2 ...)
// with w [B, K, P] (the softmax over levels) shared by all C channels. Each product and each
// sum is one IEEE operation, left to right: the bits of the graph's Mul nodes and its chain
// of Add nodes one by one (both commutative, so their operand order does not matter). Scalar
// reference plus per-ISA xsimd rows (weighted_sum_simd.cpp), bit-identical.
#pragma once

#include <cstdint>

#include "kernels/common/isa.h"

namespace irtrack {

constexpr int kMaxWeightedTerms = 8;

struct WeightedSumArgs {
  int terms = 0;                           // n, 2..kMaxWeightedTerms
  const float* x[kMaxWeightedTerms] = {};  // each [B, C, P]
  int64_t channel[kMaxWeightedTerms] = {}; // k_i: the weight channel of term i
  const float* w = nullptr;                // [B, K, P]
  int64_t k = 0, c = 0, p = 0;             // K, C, P
  float* out = nullptr;                    // [B, C, P]
};

// Rows [row_begin, row_end) of the B * C rows of P pixels.
void weighted_sum_reference(const WeightedSumArgs& a, int64_t row_begin, int64_t row_end);

struct WeightedSumTable {
  const char* isa;
  void (*rows)(const WeightedSumArgs& a, int64_t row_begin, int64_t row_end);
};

// Null for the scalar ISA (the reference is the scalar kernel).
const WeightedSumTable* weighted_sum_table(Isa isa);

}  // namespace irtrack

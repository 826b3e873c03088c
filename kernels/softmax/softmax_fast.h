// Fast softmax and matrix product with xsimd, compiled per ISA, bit-identical to
// softmax_reference / matmul_reference (same contract and order of operations):
//  * softmax over an axis with inner stride >= one vector: lanes are independent vectors
//    (consecutive inner positions), each reduced in axis order as the reference does;
//    with inner stride 1 (the last axis): max and exponentials vectorised (both exact
//    elementwise), the sum taken in axis order, the division vectorised; other strides run
//    the reference;
//  * matmul: each output row in blocks of vectors over N, K accumulated in order with fma.
// SSE4.2 (no FMA, and exp_poly needs std::fma's bits) has no table: those run the reference.
#pragma once

#include <cstdint>

#include "kernels/common/isa.h"

namespace irtrack {

struct SoftmaxFastTable {
  const char* isa;
  int lanes;  // floats per vector
  // Same arguments as softmax_reference.
  void (*softmax)(const float* x, float* y, int64_t outer, int64_t axis, int64_t inner, int64_t begin, int64_t end);
  // Same arguments as matmul_reference.
  void (*matmul)(const float* a, const float* b, float* c, int64_t m, int64_t k, int64_t n, int64_t row_begin,
                 int64_t row_end);
};

// Null when `isa` has none (scalar, SSE4.2).
const SoftmaxFastTable* softmax_fast_table(Isa isa);

// Work items of the fast softmax for a shape: vectors of the reference split (outer*inner)
// when inner < lanes, else (outer * ceil(inner / lanes)) lane groups. `begin`/`end` of the
// table's softmax index these items.
int64_t softmax_fast_items(int64_t outer, int64_t inner, int lanes);

}  // namespace irtrack

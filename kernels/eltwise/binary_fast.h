// Float32 elementwise binary ops (Add, Sub, Mul, Div) with xsimd, compiled per ISA: rows in
// vectors where both operands are contiguous or one is a broadcast scalar (what the engine's
// axis coalescing leaves for [1,C,H,W] op [1,C,H,W] / [1,1,H,W] / [1,C,1,1]), other stride
// patterns row by row through the reference. One IEEE operation per element either way (IEEE
// division, no contraction), so the bits are binary_reference's on every ISA.
#pragma once

#include <cstdint>

#include "kernels/common/isa.h"
#include "kernels/eltwise/binary_reference.h"

namespace irtrack {

struct BinaryFastTable {
  const char* isa;
  // o[i] = a[i * sa] op b[i * sb] for i < n when (sa, sb) is (1, 1), (1, 0) or (0, 1);
  // returns false, writing nothing, for any other pattern.
  bool (*row_f32)(BinaryOp op, int64_t n, const float* a, int64_t sa, const float* b, int64_t sb, float* o);
};

// Null for the scalar ISA (the reference is the scalar kernel).
const BinaryFastTable* binary_fast_table(Isa isa);

// binary_reference<float>'s contract, rows [row_begin, row_end), through table `t`.
void binary_fast_f32(const BinaryFastTable& t, BinaryOp op, const NdShape& out, const float* a,
                     const int64_t* a_strides, const float* b, const int64_t* b_strides, float* dst, int64_t row_begin,
                     int64_t row_end);

}  // namespace irtrack

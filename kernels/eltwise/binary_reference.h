// Elementwise binary ops with NumPy broadcasting (Add, Sub, Mul, Div), scalar reference.
// Output shape `out` (rank r); each operand is given by its strides over `out`'s dimensions
// (0 where it broadcasts). Float ops are one IEEE operation per element, so any vectorised
// version is bit-identical; integer Div truncates toward zero (C++), integer division by zero
// yields 0 instead of trapping; uint8 wraps around (NumPy's rule). Types: float, double,
// int64_t, int32_t, uint8_t.
#pragma once

#include <cstdint>

#include "kernels/tensor/nd_shape.h"

namespace irtrack {

enum class BinaryOp { kAdd, kSub, kMul, kDiv };

template <class T>
void binary_reference(BinaryOp op, const NdShape& out, const T* a, const int64_t* a_strides, const T* b,
                      const int64_t* b_strides, T* dst, int64_t row_begin, int64_t row_end);

// Offsets of row `row` of `out` (all dimensions but the last) into each operand.
inline void binary_row_offsets(const NdShape& out, const int64_t* a_strides, const int64_t* b_strides, int64_t row,
                               int64_t* oa, int64_t* ob) {
  int64_t rem = row;
  *oa = *ob = 0;
  for (int j = out.rank - 2; j >= 0; --j) {
    const int64_t k = rem % out.d[j];
    rem /= out.d[j];
    *oa += k * a_strides[j];
    *ob += k * b_strides[j];
  }
}

// Rows of `out` (all dimensions but the last), for splitting over threads.
inline int64_t binary_rows(const NdShape& out) {
  int64_t rows = 1;
  for (int j = 0; j + 1 < out.rank; ++j) rows *= out.d[j];
  return rows;
}

}  // namespace irtrack

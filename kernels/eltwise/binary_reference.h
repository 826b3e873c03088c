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

// Rows of `out` (all dimensions but the last), for splitting over threads.
inline int64_t binary_rows(const NdShape& out) {
  int64_t rows = 1;
  for (int j = 0; j + 1 < out.rank; ++j) rows *= out.d[j];
  return rows;
}

}  // namespace irtrack

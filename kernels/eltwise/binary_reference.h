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

// Calls fn(row, n, a_offset, a_stride, b_offset, b_stride) for rows [row_begin, row_end) of
// `out` (all dimensions but the last): each row's n elements, where each operand's first
// element is and how it steps. The walk every binary kernel shares.
template <class Fn>
void for_each_binary_row(const NdShape& out, const int64_t* a_strides, const int64_t* b_strides, int64_t row_begin,
                         int64_t row_end, const Fn& fn) {
  const int r = out.rank;
  const int64_t n = r ? out.d[r - 1] : 1;
  const int64_t ia = r ? a_strides[r - 1] : 0, ib = r ? b_strides[r - 1] : 0;
  for (int64_t row = row_begin; row < row_end; ++row) {
    int64_t rem = row, oa = 0, ob = 0;
    for (int j = r - 2; j >= 0; --j) {
      const int64_t k = rem % out.d[j];
      rem /= out.d[j];
      oa += k * a_strides[j];
      ob += k * b_strides[j];
    }
    fn(row, n, oa, ia, ob, ib);
  }
}

// Rows of `out` (all dimensions but the last), for splitting over threads.
inline int64_t binary_rows(const NdShape& out) {
  int64_t rows = 1;
  for (int j = 0; j + 1 < out.rank; ++j) rows *= out.d[j];
  return rows;
}

}  // namespace irtrack

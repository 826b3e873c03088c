// Strided gather-copy: the one data-movement primitive behind Transpose, Expand, Slice and
// Split. dst is contiguous with shape `dims`; element i of dst (multi-index k) comes from
// src + sum_j k_j * src_strides[j] (strides in elements, may be 0 to broadcast or negative to
// reverse). Elements are moved as bytes, so every dtype is exact.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/tensor/nd_shape.h"

namespace irtrack {

void strided_copy(size_t elem_bytes, const NdShape& dims, const uint8_t* src, const int64_t* src_strides, uint8_t* dst);

// dst rows [row_begin, row_end) of the same copy, a row being the innermost dimension (for
// splitting the copy over threads).
void strided_copy_rows(size_t elem_bytes, const NdShape& dims, const uint8_t* src, const int64_t* src_strides,
                       uint8_t* dst, int64_t row_begin, int64_t row_end);

}  // namespace irtrack

// Batched matrix product, scalar reference, float32: C[b] = A[b] (M x K) * B[b] (K x N), each
// output acc = 0; acc = fma(a_k, b_k, acc) for k = 0..K-1 in order. Batch offsets are given
// per batch (broadcast batches repeat an offset).
#pragma once

#include <cstdint>

namespace irtrack {

// Rows [row_begin, row_end) of one product (for splitting over threads).
void matmul_reference(const float* a, const float* b, float* c, int64_t m, int64_t k, int64_t n, int64_t row_begin,
                      int64_t row_end);

}  // namespace irtrack

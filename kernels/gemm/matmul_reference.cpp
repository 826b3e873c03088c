// Matrix product reference (see matmul_reference.h).
#include "kernels/gemm/matmul_reference.h"

#include <cmath>

namespace irtrack {

void matmul_reference(const float* a, const float* b, float* c, int64_t m, int64_t k, int64_t n, int64_t row_begin,
                      int64_t row_end) {
  (void)m;
  for (int64_t i = row_begin; i < row_end; ++i) {
    for (int64_t j = 0; j < n; ++j) {
      float acc = 0.0f;
      for (int64_t p = 0; p < k; ++p) acc = std::fma(a[i * k + p], b[p * n + j], acc);
      c[i * n + j] = acc;
    }
  }
}

}  // namespace irtrack

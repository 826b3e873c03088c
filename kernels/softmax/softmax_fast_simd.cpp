// Fast softmax and matmul with xsimd, compiled once per ISA (IRTRACK_ARCH); contract in
// softmax_fast.h.
#include <xsimd/xsimd.hpp>

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "kernels/common/simd_convert.h"
#include "kernels/eltwise/exp_poly.h"
#include "kernels/gemm/matmul_reference.h"
#include "kernels/softmax/softmax_fast.h"
#include "kernels/softmax/softmax_reference.h"

namespace irtrack {
namespace {

using Arch = IRTRACK_ARCH;
using F = xsimd::batch<float, Arch>;
constexpr int64_t kW = static_cast<int64_t>(F::size);

// Lanes = kW consecutive inner positions i0.. of outer block o (count <= kW valid).
void softmax_lanes(const float* x, float* y, int64_t axis, int64_t inner, int64_t o, int64_t i0) {
  const float* xv = x + o * axis * inner + i0;
  float* yv = y + o * axis * inner + i0;
  F m = F::load_unaligned(xv);
  for (int64_t k = 1; k < axis; ++k) m = simd::fmax_lanes<Arch>(m, F::load_unaligned(xv + k * inner));
  F sum(0.0f);
  for (int64_t k = 0; k < axis; ++k) {
    const F e = exp_poly(F::load_unaligned(xv + k * inner) - m);
    e.store_unaligned(yv + k * inner);
    sum = sum + e;
  }
  for (int64_t k = 0; k < axis; ++k)
    simd::div_exact<Arch>(F::load_unaligned(yv + k * inner), sum).store_unaligned(yv + k * inner);
}

// inner == 1: one contiguous vector of `axis` values.
void softmax_contiguous(const float* xv, float* yv, int64_t axis) {
  float m = xv[0];
  int64_t k = 1;
  if (axis >= kW) {
    F mv = F::load_unaligned(xv);
    for (k = kW; k + kW <= axis; k += kW) mv = simd::fmax_lanes<Arch>(mv, F::load_unaligned(xv + k));
    alignas(64) float lanes[64];
    mv.store_aligned(lanes);
    m = lanes[0];
    for (int64_t l = 1; l < kW; ++l) m = std::fmax(m, lanes[l]);
  }
  for (; k < axis; ++k) m = std::fmax(m, xv[k]);
  const F mv(m);
  k = 0;
  for (; k + kW <= axis; k += kW) exp_poly(F::load_unaligned(xv + k) - mv).store_unaligned(yv + k);
  for (; k < axis; ++k) yv[k] = exp_poly(xv[k] - m);
  float sum = 0.0f;
  for (k = 0; k < axis; ++k) sum += yv[k];  // the reference's order
  const F sv(sum);
  k = 0;
  for (; k + kW <= axis; k += kW) simd::div_exact<Arch>(F::load_unaligned(yv + k), sv).store_unaligned(yv + k);
  for (; k < axis; ++k) yv[k] /= sum;
}

void softmax(const float* x, float* y, int64_t outer, int64_t axis, int64_t inner, int64_t begin, int64_t end) {
  if (inner >= kW) {
    const int64_t groups = (inner + kW - 1) / kW;
    for (int64_t it = begin; it < end; ++it) {
      const int64_t o = it / groups, i0 = (it % groups) * kW;
      if (i0 + kW <= inner) {
        softmax_lanes(x, y, axis, inner, o, i0);
      } else {
        // The tail positions: the reference on those vectors (same values).
        softmax_reference(x, y, outer, axis, inner, o * inner + i0, o * inner + inner);
      }
    }
    return;
  }
  if (inner == 1) {
    for (int64_t v = begin; v < end; ++v) softmax_contiguous(x + v * axis, y + v * axis, axis);
    return;
  }
  softmax_reference(x, y, outer, axis, inner, begin, end);
}

// Rows of A per register block: kRows x kBlock vectors of accumulators share each B load (24
// of AVX-512's 32 registers; 8 of the 16 elsewhere). One row at a time, each B vector feeds
// one fma: the loads, not the fmas, were the limit (the PSA attention's 64 x 320 x 320 ran at
// a quarter of the peak).
constexpr int64_t kBlock = 4;
constexpr int64_t kRows = kW >= 16 ? 6 : 2;

// Output rows [i, i + kRows), columns [j, j + kBlock * kW): K in order with fma, per output.
inline void matmul_rows_block(const float* a, const float* b, float* c, int64_t k, int64_t n, int64_t i, int64_t j) {
  F acc[kRows][kBlock];
  for (int64_t r = 0; r < kRows; ++r)
    for (int64_t q = 0; q < kBlock; ++q) acc[r][q] = F(0.0f);
  for (int64_t p = 0; p < k; ++p) {
    const float* bp = b + p * n + j;
    F bv[kBlock];
    for (int64_t q = 0; q < kBlock; ++q) bv[q] = F::load_unaligned(bp + q * kW);
    for (int64_t r = 0; r < kRows; ++r) {
      const F av(a[(i + r) * k + p]);
      for (int64_t q = 0; q < kBlock; ++q) acc[r][q] = simd::fma_exact<Arch>(av, bv[q], acc[r][q]);
    }
  }
  for (int64_t r = 0; r < kRows; ++r)
    for (int64_t q = 0; q < kBlock; ++q) acc[r][q].store_unaligned(c + (i + r) * n + j + q * kW);
}

void matmul(const float* a, const float* b, float* c, int64_t m, int64_t k, int64_t n, int64_t row_begin,
            int64_t row_end) {
  (void)m;
  // Whole blocks of kRows rows over their first `wide` columns; then, one row at a time, the
  // columns left (all of them for the rows after the last whole block).
  const int64_t wide = n / (kBlock * kW) * (kBlock * kW);
  int64_t blocked_end = row_begin;
  for (; blocked_end + kRows <= row_end; blocked_end += kRows)
    for (int64_t j = 0; j < wide; j += kBlock * kW) matmul_rows_block(a, b, c, k, n, blocked_end, j);
  for (int64_t r = row_begin; r < row_end; ++r) {
    const float* ai = a + r * k;
    float* ci = c + r * n;
    int64_t j = r < blocked_end ? wide : 0;
    for (; j + kBlock * kW <= n; j += kBlock * kW) {
      F acc[kBlock] = {F(0.0f), F(0.0f), F(0.0f), F(0.0f)};
      for (int64_t p = 0; p < k; ++p) {
        const F av(ai[p]);
        const float* bp = b + p * n + j;
        for (int64_t q = 0; q < kBlock; ++q) acc[q] = simd::fma_exact<Arch>(av, F::load_unaligned(bp + q * kW), acc[q]);
      }
      for (int64_t q = 0; q < kBlock; ++q) acc[q].store_unaligned(ci + j + q * kW);
    }
    for (; j + kW <= n; j += kW) {
      F acc(0.0f);
      for (int64_t p = 0; p < k; ++p) acc = simd::fma_exact<Arch>(F(ai[p]), F::load_unaligned(b + p * n + j), acc);
      acc.store_unaligned(ci + j);
    }
    for (; j < n; ++j) {
      float acc = 0.0f;
      for (int64_t p = 0; p < k; ++p) acc = std::fma(ai[p], b[p * n + j], acc);
      ci[j] = acc;
    }
  }
}

}  // namespace

const SoftmaxFastTable* IRTRACK_ISA_FN(softmax_fast_isa_table)() {
  // No FMA on SSE4.2: exp_poly and the products could not match the reference's std::fma.
  if constexpr (std::is_same<Arch, xsimd::sse4_2>::value) return nullptr;
  static const SoftmaxFastTable table{IRTRACK_ISA_NAME, static_cast<int>(kW), &softmax, &matmul};
  return &table;
}

}  // namespace irtrack

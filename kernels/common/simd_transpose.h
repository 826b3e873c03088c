// In-register transpose of a square tile of float64 batches (as many rows as lanes): lets a
// kernel run independent rows in vector lanes. Pure data movement, so exact on every ISA.
// Per-ISA shuffles where xsimd 8.1 has no cross-lane interleave; 2-lane ISAs use zip.
#pragma once

#include <cstddef>
#include <type_traits>

#include <xsimd/xsimd.hpp>

#include "kernels/common/simd_convert.h"

namespace irtrack::simd {

// r[i] holds row i of the tile on entry and column i on return.
template <class A>
inline void transpose_square(xsimd::batch<double, A>* r) {
  using dv = xsimd::batch<double, A>;
  constexpr size_t n = dv::size;
#if IRTRACK_X86_INTRINSICS
  if constexpr (std::is_same<A, xsimd::avx512bw>::value) {
    // Three perfect shuffles: each rotates the (row, lane) index bits by one, so three of
    // them swap the row and lane bits.
    const __m512i lo = _mm512_setr_epi64(0, 8, 1, 9, 2, 10, 3, 11);
    const __m512i hi = _mm512_setr_epi64(4, 12, 5, 13, 6, 14, 7, 15);
    for (int round = 0; round < 3; ++round) {
      __m512d t[8];
      for (int i = 0; i < 4; ++i) {
        t[2 * i] = _mm512_permutex2var_pd(r[i], lo, r[i + 4]);
        t[2 * i + 1] = _mm512_permutex2var_pd(r[i], hi, r[i + 4]);
      }
      for (int i = 0; i < 8; ++i) r[i] = t[i];
    }
    return;
  } else if constexpr (std::is_base_of<xsimd::avx, A>::value) {
    const __m256d t0 = _mm256_unpacklo_pd(r[0], r[1]), t1 = _mm256_unpackhi_pd(r[0], r[1]);
    const __m256d t2 = _mm256_unpacklo_pd(r[2], r[3]), t3 = _mm256_unpackhi_pd(r[2], r[3]);
    r[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
    r[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
    r[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
    r[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
    return;
  }
#endif
  if constexpr (n == 2) {
    const dv a = xsimd::zip_lo(r[0], r[1]), b = xsimd::zip_hi(r[0], r[1]);
    r[0] = a;
    r[1] = b;
  } else if constexpr (n > 1) {
    alignas(64) double t[n * n];
    for (size_t i = 0; i < n; ++i) r[i].store_aligned(t + i * n);
    for (size_t i = 0; i < n; ++i) {
      alignas(64) double c[n];
      for (size_t j = 0; j < n; ++j) c[j] = t[j * n + i];
      r[i] = dv::load_aligned(c);
    }
  }
}

}  // namespace irtrack::simd

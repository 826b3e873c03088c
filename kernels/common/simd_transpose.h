// In-register reshuffles xsimd 8.1 has no cross-lane form for, per-ISA shuffles with portable
// fallbacks; pure data movement, so exact on every ISA: the transpose of a square tile of
// float64 batches (as many rows as lanes; lets a kernel run independent rows in vector lanes;
// 2-lane ISAs use zip), the split of interleaved float32 into 2 or 4 phases, lane shifts
// by one with a zero shifted in, and the lanes of two batches joined at an offset.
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
    // In-lane pairs, then 128-bit lanes twice (vunpck + vshuff64x2): box_rows_f64 ran 8 %
    // faster than with three rounds of two-source permutes (bench_farneback_rows).
    __m512d t[8], u[8];
    for (int i = 0; i < 4; ++i) {
      t[2 * i] = _mm512_unpacklo_pd(r[2 * i], r[2 * i + 1]);
      t[2 * i + 1] = _mm512_unpackhi_pd(r[2 * i], r[2 * i + 1]);
    }
    for (int h = 0; h < 2; ++h) {
      u[4 * h + 0] = _mm512_shuffle_f64x2(t[4 * h + 0], t[4 * h + 2], 0x88);
      u[4 * h + 1] = _mm512_shuffle_f64x2(t[4 * h + 0], t[4 * h + 2], 0xDD);
      u[4 * h + 2] = _mm512_shuffle_f64x2(t[4 * h + 1], t[4 * h + 3], 0x88);
      u[4 * h + 3] = _mm512_shuffle_f64x2(t[4 * h + 1], t[4 * h + 3], 0xDD);
    }
    r[0] = _mm512_shuffle_f64x2(u[0], u[4], 0x88);
    r[4] = _mm512_shuffle_f64x2(u[0], u[4], 0xDD);
    r[2] = _mm512_shuffle_f64x2(u[1], u[5], 0x88);
    r[6] = _mm512_shuffle_f64x2(u[1], u[5], 0xDD);
    r[1] = _mm512_shuffle_f64x2(u[2], u[6], 0x88);
    r[5] = _mm512_shuffle_f64x2(u[2], u[6], 0xDD);
    r[3] = _mm512_shuffle_f64x2(u[3], u[7], 0x88);
    r[7] = _mm512_shuffle_f64x2(u[3], u[7], 0xDD);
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

// Splits 16 * M consecutive floats (M = 2, 4 or 6) into M phases of 16:
// out[q * stride + i] = src[i * M + q]. Two-source permutes on AVX-512 (M = 2, 4: M loads,
// M log2 M permutes, M stores — the compiler's per-phase loop reloads all M vectors for each
// phase; M = 6: per phase one permute of each pair of vectors, the same indices, and two
// blends choosing each lane's pair);
// has_deinterleave16<A> tells where it exists (only that branch is instantiated).
template <class A>
constexpr bool has_deinterleave16() {
#if IRTRACK_X86_INTRINSICS
  return std::is_same<A, xsimd::avx512bw>::value;
#else
  return false;
#endif
}

template <class A, int M>
inline void deinterleave16(const float* src, float* out, std::ptrdiff_t stride) {
  static_assert(M == 2 || M == 4 || M == 6, "phases: 2, 4 or 6");
#if IRTRACK_X86_INTRINSICS
  if constexpr (std::is_same<A, xsimd::avx512bw>::value) {
    if constexpr (M == 2) {
      const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
      const __m512i odd = _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
      const __m512 a = _mm512_loadu_ps(src), b = _mm512_loadu_ps(src + 16);
      _mm512_storeu_ps(out, _mm512_permutex2var_ps(a, even, b));
      _mm512_storeu_ps(out + stride, _mm512_permutex2var_ps(a, odd, b));
    } else if constexpr (M == 6) {
      // Lane i of phase q is entry g = 6 i + q: entry g % 32 of vector pair g / 32.
      const __m512 v0 = _mm512_loadu_ps(src), v1 = _mm512_loadu_ps(src + 16), v2 = _mm512_loadu_ps(src + 32);
      const __m512 v3 = _mm512_loadu_ps(src + 48), v4 = _mm512_loadu_ps(src + 64), v5 = _mm512_loadu_ps(src + 80);
      const __m512i six_i = _mm512_mullo_epi32(_mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
                                               _mm512_set1_epi32(6));
      for (int q = 0; q < 6; ++q) {
        const __m512i g = _mm512_add_epi32(six_i, _mm512_set1_epi32(q));
        const __m512i idx = _mm512_and_si512(g, _mm512_set1_epi32(31));
        const __mmask16 from1 = _mm512_cmpge_epi32_mask(g, _mm512_set1_epi32(32));
        const __mmask16 from2 = _mm512_cmpge_epi32_mask(g, _mm512_set1_epi32(64));
        __m512 r = _mm512_permutex2var_ps(v0, idx, v1);
        r = _mm512_mask_blend_ps(from1, r, _mm512_permutex2var_ps(v2, idx, v3));
        r = _mm512_mask_blend_ps(from2, r, _mm512_permutex2var_ps(v4, idx, v5));
        _mm512_storeu_ps(out + q * stride, r);
      }
    } else {
      // Pairs of vectors to [phase q | phase q + 1] halves, then halves of two pairs joined.
      const __m512i p01 = _mm512_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28, 1, 5, 9, 13, 17, 21, 25, 29);
      const __m512i p23 = _mm512_setr_epi32(2, 6, 10, 14, 18, 22, 26, 30, 3, 7, 11, 15, 19, 23, 27, 31);
      const __m512i lo = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23);
      const __m512i hi = _mm512_setr_epi32(8, 9, 10, 11, 12, 13, 14, 15, 24, 25, 26, 27, 28, 29, 30, 31);
      const __m512 a = _mm512_loadu_ps(src), b = _mm512_loadu_ps(src + 16);
      const __m512 c = _mm512_loadu_ps(src + 32), d = _mm512_loadu_ps(src + 48);
      const __m512 ab01 = _mm512_permutex2var_ps(a, p01, b), ab23 = _mm512_permutex2var_ps(a, p23, b);
      const __m512 cd01 = _mm512_permutex2var_ps(c, p01, d), cd23 = _mm512_permutex2var_ps(c, p23, d);
      _mm512_storeu_ps(out, _mm512_permutex2var_ps(ab01, lo, cd01));
      _mm512_storeu_ps(out + stride, _mm512_permutex2var_ps(ab01, hi, cd01));
      _mm512_storeu_ps(out + 2 * stride, _mm512_permutex2var_ps(ab23, lo, cd23));
      _mm512_storeu_ps(out + 3 * stride, _mm512_permutex2var_ps(ab23, hi, cd23));
    }
    return;
  }
#endif
  for (int q = 0; q < M; ++q)
    for (int i = 0; i < 16; ++i) out[q * stride + i] = src[i * M + q];
}

// Lanes moved up by one, lane 0 zero: out[i] = v[i - 1] (a row's vector from column 0 gives
// its columns -1 .. n - 2 with the zero padding of column -1).
template <class A>
inline xsimd::batch<float, A> shift_up_zero(const xsimd::batch<float, A>& v) {
  using F = xsimd::batch<float, A>;
#if IRTRACK_X86_INTRINSICS
  if constexpr (std::is_same<A, xsimd::avx512bw>::value) {
    return _mm512_castsi512_ps(_mm512_alignr_epi32(_mm512_castps_si512(v), _mm512_setzero_si512(), 15));
  } else if constexpr (std::is_base_of<xsimd::avx2, A>::value) {
    const __m256 p = _mm256_permutevar8x32_ps(v, _mm256_setr_epi32(0, 0, 1, 2, 3, 4, 5, 6));
    return _mm256_blend_ps(p, _mm256_setzero_ps(), 0x01);
  } else
#endif
#if IRTRACK_NEON64_INTRINSICS
  if constexpr (std::is_same<A, xsimd::neon64>::value) {
    return vextq_f32(vdupq_n_f32(0.0f), v, 3);
  } else
#endif
  {
    alignas(64) float t[2 * F::size] = {};
    v.store_unaligned(t + 1);
    return F::load_unaligned(t);
  }
}

// Lanes moved down by one, the last lane zero: out[i] = v[i + 1] (the last vector of a row
// gives its columns 1 .. n with the zero padding past the row).
template <class A>
inline xsimd::batch<float, A> shift_down_zero(const xsimd::batch<float, A>& v) {
  using F = xsimd::batch<float, A>;
#if IRTRACK_X86_INTRINSICS
  if constexpr (std::is_same<A, xsimd::avx512bw>::value) {
    return _mm512_castsi512_ps(_mm512_alignr_epi32(_mm512_setzero_si512(), _mm512_castps_si512(v), 1));
  } else if constexpr (std::is_base_of<xsimd::avx2, A>::value) {
    const __m256 p = _mm256_permutevar8x32_ps(v, _mm256_setr_epi32(1, 2, 3, 4, 5, 6, 7, 7));
    return _mm256_blend_ps(p, _mm256_setzero_ps(), 0x80);
  } else
#endif
#if IRTRACK_NEON64_INTRINSICS
  if constexpr (std::is_same<A, xsimd::neon64>::value) {
    return vextq_f32(v, vdupq_n_f32(0.0f), 1);
  } else
#endif
  {
    alignas(64) float t[2 * F::size] = {};
    v.store_unaligned(t);
    return F::load_unaligned(t + 1);
  }
}

// Lanes K .. K + n - 1 of the concatenation lo:hi (0 < K < n): out[i] = i + K < n ?
// lo[i + K] : hi[i + K - n] — a row's vector starting K columns after lo's from two aligned
// loads. One valignd on AVX-512; elsewhere through memory (callers use it on AVX-512 only).
template <int K, class A>
inline xsimd::batch<float, A> join_lanes(const xsimd::batch<float, A>& lo, const xsimd::batch<float, A>& hi) {
  using F = xsimd::batch<float, A>;
  static_assert(K > 0 && K < static_cast<int>(F::size), "join_lanes: K within the lanes");
#if IRTRACK_X86_INTRINSICS
  if constexpr (std::is_same<A, xsimd::avx512bw>::value) {
    return _mm512_castsi512_ps(_mm512_alignr_epi32(_mm512_castps_si512(hi), _mm512_castps_si512(lo), K));
  } else
#endif
  {
    alignas(64) float t[2 * F::size];
    lo.store_aligned(t);
    hi.store_aligned(t + F::size);
    return F::load_unaligned(t + K);
  }
}

}  // namespace irtrack::simd

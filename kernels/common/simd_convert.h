// Batch operations xsimd 8.1 lacks or gets inexact: float32 <-> float64 halves, widening
// integer loads, IEEE division, fused multiply-add on AVX-512, rounding to an integer,
// scaling by a power of two, gathers and std::fmax. Per-ISA intrinsics chosen with `if constexpr` on the
// architecture (only the branch of the compiled ISA is instantiated), with a portable
// fallback for any other architecture.
#pragma once

#include <cstdint>
#include <cstring>
#include <type_traits>

#include <xsimd/xsimd.hpp>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define IRTRACK_X86_INTRINSICS 1
#else
#define IRTRACK_X86_INTRINSICS 0
#endif
#if defined(__aarch64__)
#include <arm_neon.h>
#define IRTRACK_NEON64_INTRINSICS 1
#else
#define IRTRACK_NEON64_INTRINSICS 0
#endif

namespace irtrack::simd {

template <class A>
inline void to_double_halves(const xsimd::batch<float, A>& f, xsimd::batch<double, A>* lo,
                             xsimd::batch<double, A>* hi) {
#if IRTRACK_X86_INTRINSICS
  if constexpr (std::is_same<A, xsimd::avx512bw>::value) {
    __m512 v = f;
    *lo = _mm512_cvtps_pd(_mm512_castps512_ps256(v));
    *hi = _mm512_cvtps_pd(_mm512_extractf32x8_ps(v, 1));
  } else if constexpr (std::is_base_of<xsimd::avx, A>::value) {
    __m256 v = f;
    *lo = _mm256_cvtps_pd(_mm256_castps256_ps128(v));
    *hi = _mm256_cvtps_pd(_mm256_extractf128_ps(v, 1));
  } else if constexpr (std::is_base_of<xsimd::sse2, A>::value) {
    __m128 v = f;
    *lo = _mm_cvtps_pd(v);
    *hi = _mm_cvtps_pd(_mm_movehl_ps(v, v));
  } else
#endif
  {
    constexpr size_t n = xsimd::batch<float, A>::size;
    alignas(64) float in[n];
    alignas(64) double out[n];
    f.store_aligned(in);
    for (size_t i = 0; i < n; ++i) out[i] = in[i];
    *lo = xsimd::batch<double, A>::load_aligned(out);
    *hi = xsimd::batch<double, A>::load_aligned(out + n / 2);
  }
}

template <class A>
inline xsimd::batch<float, A> from_double_halves(const xsimd::batch<double, A>& lo,
                                                 const xsimd::batch<double, A>& hi) {
#if IRTRACK_X86_INTRINSICS
  if constexpr (std::is_same<A, xsimd::avx512bw>::value) {
    return _mm512_insertf32x8(_mm512_castps256_ps512(_mm512_cvtpd_ps(lo)), _mm512_cvtpd_ps(hi), 1);
  } else if constexpr (std::is_base_of<xsimd::avx, A>::value) {
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm256_cvtpd_ps(lo)), _mm256_cvtpd_ps(hi), 1);
  } else if constexpr (std::is_base_of<xsimd::sse2, A>::value) {
    return _mm_movelh_ps(_mm_cvtpd_ps(lo), _mm_cvtpd_ps(hi));
  } else
#endif
  {
    constexpr size_t n = xsimd::batch<float, A>::size;
    alignas(64) double in[n];
    alignas(64) float out[n];
    lo.store_aligned(in);
    hi.store_aligned(in + n / 2);
    for (size_t i = 0; i < n; ++i) out[i] = static_cast<float>(in[i]);
    return xsimd::batch<float, A>::load_aligned(out);
  }
}

// The float architecture whose vectors have as many lanes as A's double vectors, where one
// conversion instruction widens the one into the other (AVX-512: AVX2's 8 floats, 8 doubles).
template <class A>
struct HasNarrowFloat : std::false_type {};
#if IRTRACK_X86_INTRINSICS
template <>
struct HasNarrowFloat<xsimd::avx512bw> : std::true_type {
  using arch = xsimd::avx2;
};
#endif

// One float vector of FA widened to a double vector of DA with as many lanes (exact), and back
// (rounded to nearest): only for the pairs HasNarrowFloat names.
template <class FA, class DA>
inline xsimd::batch<double, DA> widen_to_double(const xsimd::batch<float, FA>& f) {
#if IRTRACK_X86_INTRINSICS
  if constexpr (std::is_same<DA, xsimd::avx512bw>::value && std::is_same<FA, xsimd::avx2>::value) {
    return _mm512_cvtps_pd(f);
  } else
#endif
  {
    static_assert(HasNarrowFloat<DA>::value, "widen_to_double: no narrow float vector for this architecture");
    return xsimd::batch<double, DA>(0.0);
  }
}

template <class FA, class DA>
inline xsimd::batch<float, FA> narrow_to_float(const xsimd::batch<double, DA>& d) {
#if IRTRACK_X86_INTRINSICS
  if constexpr (std::is_same<DA, xsimd::avx512bw>::value && std::is_same<FA, xsimd::avx2>::value) {
    return _mm512_cvtpd_ps(d);
  } else
#endif
  {
    static_assert(HasNarrowFloat<DA>::value, "narrow_to_float: no narrow float vector for this architecture");
    return xsimd::batch<float, FA>(0.0f);
  }
}

// Loads batch::size bytes (uint8) or uint16 values and widens them to float32 (exact).
// xsimd 8.1's converting load goes lane by lane through scalar code.
template <class A, class T>
inline xsimd::batch<float, A> load_uint_as_f32(const T* p) {
  static_assert(std::is_same<T, uint8_t>::value || std::is_same<T, uint16_t>::value, "uint8/uint16 only");
  [[maybe_unused]] constexpr bool kU8 = std::is_same<T, uint8_t>::value;
#if IRTRACK_X86_INTRINSICS
  if constexpr (std::is_same<A, xsimd::avx512bw>::value) {
    const __m512i i = kU8 ? _mm512_cvtepu8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)))
                          : _mm512_cvtepu16_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
    return _mm512_cvtepi32_ps(i);
  } else if constexpr (std::is_base_of<xsimd::avx2, A>::value) {
    const __m256i i = kU8 ? _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)))
                          : _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
    return _mm256_cvtepi32_ps(i);
  } else if constexpr (std::is_base_of<xsimd::sse4_1, A>::value) {
    int32_t word;
    int64_t dword;
    __m128i raw;
    if constexpr (kU8) {
      std::memcpy(&word, p, 4);
      raw = _mm_cvtepu8_epi32(_mm_cvtsi32_si128(word));
    } else {
      std::memcpy(&dword, p, 8);
      raw = _mm_cvtepu16_epi32(_mm_cvtsi64_si128(dword));
    }
    return _mm_cvtepi32_ps(raw);
  } else
#endif
  {
    constexpr size_t n = xsimd::batch<float, A>::size;
    alignas(64) float out[n];
    for (size_t i = 0; i < n; ++i) out[i] = static_cast<float>(p[i]);
    return xsimd::batch<float, A>::load_aligned(out);
  }
}

// IEEE float division. xsimd 8.1 divides float32 on AArch64 with a reciprocal estimate and
// two Newton steps (not correctly rounded), which would break bit-equality with the scalar
// reference; AArch64 has a true vector division, used here.
template <class A>
inline xsimd::batch<float, A> div_exact(const xsimd::batch<float, A>& a, const xsimd::batch<float, A>& b) {
#if IRTRACK_NEON64_INTRINSICS
  if constexpr (std::is_same<A, xsimd::neon64>::value) {
    return vdivq_f32(a, b);
  } else
#endif
  {
    return a / b;
  }
}

// a * b + c with one rounding, as std::fma. xsimd 8.1 has no AVX-512 fma kernel and falls
// back to a multiply and an add (two roundings); FMA3 (the avx2 build) and NEON map to the
// fused instruction. SSE4.2 has none: xsimd emulates it — callers needing std::fma's bits
// do not use this on SSE4.2.
template <class A>
inline xsimd::batch<float, A> fma_exact(const xsimd::batch<float, A>& a, const xsimd::batch<float, A>& b,
                                        const xsimd::batch<float, A>& c) {
#if IRTRACK_X86_INTRINSICS && defined(__AVX512F__)
  if constexpr (std::is_base_of<xsimd::avx512f, A>::value) {
    return _mm512_fmadd_ps(a, b, c);
  } else
#endif
  {
    return xsimd::fma(a, b, c);
  }
}

// The integer nearest to v, ties to even (as std::nearbyint in the default rounding mode):
// one round instruction where the ISA has one (SSE4.1 and later, AArch64).
template <class A>
inline xsimd::batch<float, A> round_nearest(const xsimd::batch<float, A>& v) {
#if IRTRACK_NEON64_INTRINSICS
  if constexpr (std::is_same<A, xsimd::neon64>::value) {
    return vrndnq_f32(v);
  } else
#endif
  {
    return xsimd::nearbyint(v);
  }
}

// y * 2^n for integral n in [-126, 127], rounded once: AVX-512's vscalefps in one
// instruction, elsewhere a product with 2^n built from its exponent bits (2^n is a normal
// float in that range, so both are the correctly rounded product).
template <class A>
inline xsimd::batch<float, A> times_pow2(const xsimd::batch<float, A>& y, const xsimd::batch<float, A>& n) {
#if IRTRACK_X86_INTRINSICS && defined(__AVX512F__)
  if constexpr (std::is_base_of<xsimd::avx512f, A>::value) {
    return _mm512_scalef_ps(y, n);
  } else
#endif
  {
    using I = xsimd::batch<int32_t, A>;
    const I bits = (xsimd::batch_cast<int32_t>(n) + I(127)) << 23;
    return y * xsimd::bitwise_cast<xsimd::batch<float, A>>(bits);
  }
}

// base[idx[lane]] per lane. xsimd 8.1 emulates gathers lane by lane; where the ISA has a
// gather instruction it is used directly.
template <class A>
inline xsimd::batch<float, A> gather_f32(const float* base, const xsimd::batch<int32_t, A>& idx) {
#if IRTRACK_X86_INTRINSICS
  if constexpr (std::is_same<A, xsimd::avx512bw>::value) {
    return _mm512_i32gather_ps(idx, base, 4);
  } else if constexpr (std::is_base_of<xsimd::avx2, A>::value) {
    return _mm256_i32gather_ps(base, idx, 4);
  } else
#endif
  {
    return xsimd::batch<float, A>::gather(base, idx);
  }
}

// base[i] and base[j] per lane. On AVX-512, where every index of both lies in [lo, hi] and
// the window is at most 32 floats (resampling taps, mostly), from two masked loads of the
// window and two permutes instead of two gathers — the same values; the loads read only
// base[lo .. hi]. lo and hi are the caller's bounds (e.g. the first and last lane's taps of
// non-decreasing indices); lanes outside them take the gathers.
template <class A>
inline void gather_pair_f32(const float* base, const xsimd::batch<int32_t, A>& i, const xsimd::batch<int32_t, A>& j,
                            int lo, int hi, xsimd::batch<float, A>* a, xsimd::batch<float, A>* b) {
#if IRTRACK_X86_INTRINSICS
  if constexpr (std::is_same<A, xsimd::avx512bw>::value) {
    using I = xsimd::batch<int32_t, A>;
    const I vlo(lo), vhi(hi);
    if (hi - lo <= 31 && xsimd::all(i >= vlo && i <= vhi && j >= vlo && j <= vhi)) {
      const unsigned count = static_cast<unsigned>(hi + 1 - lo);  // 1 .. 32 floats
      const __mmask16 first = static_cast<__mmask16>(count >= 16 ? 0xFFFFu : (1u << count) - 1u);
      const __mmask16 second = static_cast<__mmask16>(count > 16 ? (1u << (count - 16)) - 1u : 0u);
      const __m512 w0 = _mm512_maskz_loadu_ps(first, base + lo), w1 = _mm512_maskz_loadu_ps(second, base + lo + 16);
      *a = _mm512_permutex2var_ps(w0, _mm512_sub_epi32(i, vlo), w1);
      *b = _mm512_permutex2var_ps(w0, _mm512_sub_epi32(j, vlo), w1);
      return;
    }
  }
#endif
  (void)lo;
  (void)hi;
  *a = gather_f32<A>(base, i);
  *b = gather_f32<A>(base, j);
}

// std::fmax per lane, as the softmax references take the maximum: a NaN operand yields the
// other one.
template <class A>
inline xsimd::batch<float, A> fmax_lanes(const xsimd::batch<float, A>& m, const xsimd::batch<float, A>& x) {
  return xsimd::select(xsimd::isnan(x), m, xsimd::select(xsimd::isnan(m), x, xsimd::max(m, x)));
}

}  // namespace irtrack::simd

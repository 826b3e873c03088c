// e^x in float32, written once for the scalar reference and for every SIMD variant, so both
// give the same bits (DESIGN.md: "write exp/sigmoid once as a polynomial used by both").
//
// Cephes' expf scheme, every step an exactly specified IEEE operation: x clamped to
// [-87.3, 88.3]; n = x * log2 e rounded to the nearest integer, ties to even (one round
// instruction; the 1.5 * 2^23 trick gives the same n but for the sign of a zero, which no
// later step sees); r = x - n ln2 in two fma steps (ln2 split hi/lo); e^r by a degree-7
// minimax polynomial (Horner with fma); times 2^n, one correctly rounded product (AVX-512's
// vscalefps, elsewhere a multiply by 2^n built from its exponent bits). Above 88.72 the
// result is +inf (as expf); NaN propagates.
// Accuracy: within 2 ULP of the true value on the clamped range (tested against float64 exp).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace irtrack {
namespace exp_poly_detail {
constexpr float kLo = -87.3f, kHi = 88.3f, kInfAbove = 88.72f;
constexpr float kLog2e = 1.44269504088896341f;
constexpr float kLn2Hi = 0.693359375f, kLn2Lo = -2.12194440e-4f;
constexpr float kP0 = 1.9875691500e-4f, kP1 = 1.3981999507e-3f, kP2 = 8.3334519073e-3f, kP3 = 4.1665795894e-2f,
                kP4 = 1.6666665459e-1f, kP5 = 5.0000001201e-1f;
}  // namespace exp_poly_detail

// e^xc for xc already in [kLo, kHi] (no clamp, no special values): the steps after
// exp_poly's clamp, shared with SiLU's reference (activation_reference.h), which keeps its
// argument inside that range itself.
inline float exp_poly_core(float xc) {
  using namespace exp_poly_detail;
  const float n = std::nearbyint(xc * kLog2e);
  float r = std::fma(n, -kLn2Hi, xc);
  r = std::fma(n, -kLn2Lo, r);
  const float r2 = r * r;
  float p = kP0;
  p = std::fma(p, r, kP1);
  p = std::fma(p, r, kP2);
  p = std::fma(p, r, kP3);
  p = std::fma(p, r, kP4);
  p = std::fma(p, r, kP5);
  const float y = std::fma(p, r2, r) + 1.0f;
  const int32_t bits = (static_cast<int32_t>(n) + 127) << 23;
  float scale;
  std::memcpy(&scale, &bits, 4);
  return y * scale;
}

inline float exp_poly(float x) {
  using namespace exp_poly_detail;
  float out = exp_poly_core(std::fmin(std::fmax(x, kLo), kHi));
  if (x > kInfAbove) out = std::numeric_limits<float>::infinity();
  if (x != x) out = x;
  return out;
}

}  // namespace irtrack

// The same steps on an xsimd batch (include <xsimd/xsimd.hpp> before this in SIMD files).
#ifdef XSIMD_HPP
#include "kernels/common/simd_convert.h"

namespace irtrack {

// exp_poly_core and exp_poly on a vector (the same operations lane by lane).
template <class A>
[[gnu::always_inline]] inline xsimd::batch<float, A> exp_poly_core(const xsimd::batch<float, A>& xc) {
  using namespace exp_poly_detail;
  using F = xsimd::batch<float, A>;
  const F n = simd::round_nearest<A>(xc * F(kLog2e));
  F r = simd::fma_exact<A>(n, F(-kLn2Hi), xc);
  r = simd::fma_exact<A>(n, F(-kLn2Lo), r);
  const F r2 = r * r;
  F p(kP0);
  p = simd::fma_exact<A>(p, r, F(kP1));
  p = simd::fma_exact<A>(p, r, F(kP2));
  p = simd::fma_exact<A>(p, r, F(kP3));
  p = simd::fma_exact<A>(p, r, F(kP4));
  p = simd::fma_exact<A>(p, r, F(kP5));
  const F y = simd::fma_exact<A>(p, r2, r) + F(1.0f);
  return simd::times_pow2<A>(y, n);
}

template <class A>
[[gnu::always_inline]] inline xsimd::batch<float, A> exp_poly(const xsimd::batch<float, A>& x) {
  using namespace exp_poly_detail;
  using F = xsimd::batch<float, A>;
  F out = exp_poly_core<A>(xsimd::min(xsimd::max(x, F(kLo)), F(kHi)));
  out = xsimd::select(x > F(kInfAbove), F(std::numeric_limits<float>::infinity()), out);
  return xsimd::select(xsimd::isnan(x), x, out);  // not x != x: xsimd compares NEQ ordered
}

}  // namespace irtrack
#endif

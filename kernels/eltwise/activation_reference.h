// Activations, scalar reference, float32: sigmoid(x) = 1 / (1 + e^-x) and
// SiLU(x) = x / (1 + e^-x) (PyTorch's formula: one division, not x * sigmoid(x)), with e^x
// from exp_poly.h — the polynomial the SIMD kernels use too, so they give the same bits.
//
// SiLU runs on nearly every convolution's output (30-56 M values per frame in the three
// bench models, from `irtrack layers`), so its special cases are folded into clamps instead
// of exp_poly's selects: x is first raised to at least -88.3 (exp_poly's top clamp, negated;
// a NaN stays a NaN, the comparison being false), so e^-x needs only the bottom clamp and
// never overflows, and the division carries a NaN through. Four vector operations fewer per
// value (22 -> 18; 2.5-6.5 ms of a ~118 ms one-thread run: docs/performance-log.md,
// seventeenth session). The bits are
// x / (1 + exp_poly(-x))'s for every x >= -88.3; below it the result is the constant
// -88.3 / (1 + e^88.3), about -4.2e-37 (where the exp_poly form gave values of that size,
// then -0 below -88.72 and NaN at -inf; the true SiLU is between).
#pragma once

#include <cstddef>

#include "kernels/eltwise/exp_poly.h"

namespace irtrack {

inline float sigmoid_ref(float x) { return 1.0f / (1.0f + exp_poly(-x)); }
inline float silu_ref(float x) {
  using namespace exp_poly_detail;
  const float xs = -kHi > x ? -kHi : x;  // as x86's max(-kHi, x): a NaN x is kept
  return xs / (1.0f + exp_poly_core(std::fmax(-xs, kLo)));
}

enum class Activation { kNone, kSilu, kSigmoid };

inline float activate_ref(Activation a, float x) {
  switch (a) {
    case Activation::kNone: return x;
    case Activation::kSilu: return silu_ref(x);
    case Activation::kSigmoid: return sigmoid_ref(x);
  }
  return x;
}

// dst[i] = act(src[i]); dst may alias src.
void activation_reference(Activation a, const float* src, float* dst, size_t n);

}  // namespace irtrack

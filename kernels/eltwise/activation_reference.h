// Activations, scalar reference, float32: sigmoid(x) = 1 / (1 + e^-x) and
// SiLU(x) = x / (1 + e^-x) (PyTorch's formula: one division, not x * sigmoid(x)), with e^x
// from exp_poly.h — the polynomial the SIMD kernels use too, so they give the same bits.
#pragma once

#include <cstddef>

#include "kernels/eltwise/exp_poly.h"

namespace irtrack {

inline float sigmoid_ref(float x) { return 1.0f / (1.0f + exp_poly(-x)); }
inline float silu_ref(float x) { return x / (1.0f + exp_poly(-x)); }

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

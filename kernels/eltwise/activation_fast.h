// Standalone activations (a Sigmoid or SiLU node no convolution absorbed; the detector's
// class-score Sigmoid) with xsimd, compiled per ISA: activate_simd over vectors, the scalar
// reference for the tail, so the bits are activation_reference's on every ISA (a NaN stays a
// NaN, its sign not kept, as in the convolution epilogues). SSE4.2 has no
// table (no FMA: exp_poly's fused steps would run lane by lane), nor has the scalar ISA.
#pragma once

#include <cstddef>

#include "kernels/common/isa.h"
#include "kernels/eltwise/activation_reference.h"

namespace irtrack {

struct ActivationFastTable {
  const char* isa;
  // activation_reference's contract: dst[i] = act(src[i]) for i < n; dst may alias src.
  void (*rows)(Activation act, const float* src, float* dst, size_t n);
};

// Null when `isa` has none (scalar, SSE4.2): the caller runs activation_reference.
const ActivationFastTable* activation_fast_table(Isa isa);

}  // namespace irtrack

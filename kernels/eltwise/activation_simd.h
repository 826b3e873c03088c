// The activations on an xsimd batch, the same operations as activation_reference.h (e^x from
// exp_poly, IEEE division), so SIMD epilogues give the reference's bits. Include from
// per-ISA sources only.
#pragma once

#include <xsimd/xsimd.hpp>

#include "kernels/common/simd_convert.h"
#include "kernels/eltwise/activation_reference.h"
#include "kernels/eltwise/exp_poly.h"

namespace irtrack {

template <class A>
inline xsimd::batch<float, A> activate_simd(Activation act, const xsimd::batch<float, A>& v) {
  using F = xsimd::batch<float, A>;
  switch (act) {
    case Activation::kNone: return v;
    case Activation::kSilu: return simd::div_exact<A>(v, F(1.0f) + exp_poly(-v));
    case Activation::kSigmoid: return simd::div_exact<A>(F(1.0f), F(1.0f) + exp_poly(-v));
  }
  return v;
}

}  // namespace irtrack

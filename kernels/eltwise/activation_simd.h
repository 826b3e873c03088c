// The activations on an xsimd batch, the same operations as activation_reference.h (e^x from
// exp_poly, IEEE division), so SIMD epilogues give the reference's bits. Include from
// per-ISA sources only.
#pragma once

#include <xsimd/xsimd.hpp>

#include "kernels/common/simd_convert.h"
#include "kernels/eltwise/activation_reference.h"
#include "kernels/eltwise/exp_poly.h"

namespace irtrack {

// Always inlined: GCC kept it out of line in the larger kernels, and a call clobbers every
// vector register, so the 1x1's and depthwise's accumulators were spilled around each one
// (the depthwise 3x3 256 at 128x160 ran ~20 % faster inlined, bench_kernels).
template <class A>
[[gnu::always_inline]] inline xsimd::batch<float, A> activate_simd(Activation act, const xsimd::batch<float, A>& v) {
  using F = xsimd::batch<float, A>;
  switch (act) {
    case Activation::kNone: return v;
    case Activation::kSilu: {  // silu_ref's steps (activation_reference.h)
      const F xs = xsimd::max(F(-exp_poly_detail::kHi), v);
      return simd::div_exact<A>(xs, F(1.0f) + exp_poly_core<A>(xsimd::max(-xs, F(exp_poly_detail::kLo))));
    }
    case Activation::kSigmoid: return simd::div_exact<A>(F(1.0f), F(1.0f) + exp_poly(-v));
  }
  return v;
}

}  // namespace irtrack

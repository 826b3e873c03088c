// Standalone activations with xsimd, compiled once per ISA (IRTRACK_ARCH); see activation_fast.h.
#include <type_traits>

#include <xsimd/xsimd.hpp>

#include "kernels/eltwise/activation_fast.h"
#include "kernels/eltwise/activation_simd.h"

namespace irtrack {
namespace {

using Arch = IRTRACK_ARCH;
using F = xsimd::batch<float, Arch>;
constexpr size_t kW = F::size;

template <Activation kAct>
void rows_of(const float* src, float* dst, size_t n) {
  size_t i = 0;
  for (; i + 2 * kW <= n; i += 2 * kW) {  // two vectors per step: two exp chains in flight
    const F a = F::load_unaligned(src + i), b = F::load_unaligned(src + i + kW);
    activate_simd<Arch>(kAct, a).store_unaligned(dst + i);
    activate_simd<Arch>(kAct, b).store_unaligned(dst + i + kW);
  }
  for (; i + kW <= n; i += kW) activate_simd<Arch>(kAct, F::load_unaligned(src + i)).store_unaligned(dst + i);
  for (; i < n; ++i) dst[i] = activate_ref(kAct, src[i]);
}

void rows(Activation act, const float* src, float* dst, size_t n) {
  switch (act) {
    case Activation::kSilu: return rows_of<Activation::kSilu>(src, dst, n);
    case Activation::kSigmoid: return rows_of<Activation::kSigmoid>(src, dst, n);
    case Activation::kNone: return activation_reference(act, src, dst, n);
  }
}

}  // namespace

const ActivationFastTable* IRTRACK_ISA_FN(activation_fast_isa_table)() {
  if constexpr (std::is_same<Arch, xsimd::sse4_2>::value) return nullptr;
  static const ActivationFastTable table{IRTRACK_ISA_NAME, &rows};
  return &table;
}

}  // namespace irtrack

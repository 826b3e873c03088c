// Winograd F(2x2 / 4x4 / 6x6, 3x3) with xsimd, compiled once per ISA (IRTRACK_ARCH): tiles across
// lanes, the algorithm of winograd_impl.h (so the bits of the scalar reference).
#include <xsimd/xsimd.hpp>

#include <type_traits>

#include "kernels/common/simd_convert.h"
#include "kernels/common/simd_transpose.h"
#include "kernels/conv/winograd_impl.h"
#include "kernels/eltwise/activation_simd.h"

namespace irtrack {
namespace {

using Arch = IRTRACK_ARCH;

struct SimdOps {
  using V = xsimd::batch<float, Arch>;
  static constexpr int kWidth = static_cast<int>(V::size);
  static constexpr int kMr = kWidth >= 16 ? 8 : 4;
  static V set(float v) { return V(v); }
  static V load(const float* p) { return V::load_unaligned(p); }
  static void store(float* p, const V& v) { v.store_unaligned(p); }
  static V fma(const V& a, const V& b, const V& c) { return simd::fma_exact<Arch>(a, b, c); }
  static V add(const V& a, const V& b) { return a + b; }
  static V sub(const V& a, const V& b) { return a - b; }
  [[gnu::always_inline]] static V act(Activation a, const V& v) { return activate_simd<Arch>(a, v); }
  static constexpr bool kSplit16 = simd::has_deinterleave16<Arch>();
  template <int M>
  static void split16(const float* src, float* out, int64_t stride) {
    simd::deinterleave16<Arch, M>(src, out, stride);
  }
};

}  // namespace

const WinogradTable* IRTRACK_ISA_FN(winograd_isa_table)() {
  // SSE4.2: no FMA, so no bits equal to the reference's std::fma.
  if constexpr (std::is_same<Arch, xsimd::sse4_2>::value) return nullptr;
  static const WinogradTable t{IRTRACK_ISA_NAME, SimdOps::kMr, SimdOps::kWidth,
                               &winograd_detail::winograd_rows<SimdOps, 2>, &winograd_detail::winograd_rows<SimdOps, 4>,
                               &winograd_detail::winograd_rows<SimdOps, 6>};
  return &t;
}

}  // namespace irtrack

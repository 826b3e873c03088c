// DFL expectation rows with xsimd, compiled once per ISA (IRTRACK_ARCH); see
// dfl_expectation.h. A vector of anchors at a time, every bin's e kept in registers between
// the sum and the expectation; each lane does dfl_reference's operations in its order.
#include <xsimd/xsimd.hpp>

#include <type_traits>

#include "kernels/common/simd_convert.h"
#include "kernels/eltwise/exp_poly.h"
#include "kernels/softmax/dfl_expectation.h"

namespace irtrack {
namespace {

using Arch = IRTRACK_ARCH;
using F = xsimd::batch<float, Arch>;
constexpr int64_t kW = static_cast<int64_t>(F::size);

void rows(const DflArgs& a, int64_t row_begin, int64_t row_end) {
  const int64_t r = a.bins, n = a.anchors;
  for (int64_t row = row_begin; row < row_end; ++row) {
    const float* x = a.x + row * r * n;
    float* o = a.out + row * a.out_row_stride();
    int64_t p = 0;
    for (; p + kW <= n; p += kW) {
      F m = F::load_unaligned(x + p);
      for (int64_t i = 1; i < r; ++i) m = simd::fmax_lanes<Arch>(m, F::load_unaligned(x + i * n + p));
      F e[kMaxDflBins];
      F sum(0.0f);
      for (int64_t i = 0; i < r; ++i) {
        e[i] = exp_poly(F::load_unaligned(x + i * n + p) - m);
        sum = sum + e[i];
      }
      F acc(0.0f);
      for (int64_t i = 0; i < r; ++i) acc = simd::fma_exact<Arch>(simd::div_exact<Arch>(e[i], sum), F(a.w[i]), acc);
      if (a.bias) acc = acc + F(*a.bias);
      acc.store_unaligned(o + p);
    }
    for (; p < n; ++p) o[p] = dfl_reference_anchor(a, row, p);  // the last anchors
  }
}

}  // namespace

const DflTable* IRTRACK_ISA_FN(dfl_isa_table)() {
  // SSE4.2: no FMA, so no bits equal to the reference's std::fma.
  if constexpr (std::is_same<Arch, xsimd::sse4_2>::value) return nullptr;
  static const DflTable t{IRTRACK_ISA_NAME, &rows};
  return &t;
}

}  // namespace irtrack

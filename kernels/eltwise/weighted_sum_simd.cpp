// Weighted-sum rows with xsimd, compiled once per ISA (IRTRACK_ARCH); see weighted_sum.h.
// Each row is read once: all terms of a vector of pixels are summed in registers.
#include <xsimd/xsimd.hpp>

#include "kernels/eltwise/weighted_sum.h"

namespace irtrack {
namespace {

using Arch = IRTRACK_ARCH;
using F = xsimd::batch<float, Arch>;
constexpr int64_t kW = static_cast<int64_t>(F::size);

void rows(const WeightedSumArgs& a, int64_t row_begin, int64_t row_end) {
  for (int64_t row = row_begin; row < row_end; ++row) {
    const int64_t b = row / a.c, off = row * a.p;
    const float* x[kMaxWeightedTerms];
    const float* w[kMaxWeightedTerms];
    for (int t = 0; t < a.terms; ++t) {
      x[t] = a.x[t] + off;
      w[t] = a.w + (b * a.k + a.channel[t]) * a.p;
    }
    float* o = a.out + row * a.p;
    int64_t i = 0;
    for (; i + kW <= a.p; i += kW) {
      F s = F::load_unaligned(x[0] + i) * F::load_unaligned(w[0] + i);
      for (int t = 1; t < a.terms; ++t) s = s + F::load_unaligned(x[t] + i) * F::load_unaligned(w[t] + i);
      s.store_unaligned(o + i);
    }
    for (; i < a.p; ++i) {
      float s = x[0][i] * w[0][i];
      for (int t = 1; t < a.terms; ++t) s = s + x[t][i] * w[t][i];
      o[i] = s;
    }
  }
}

}  // namespace

const WeightedSumTable* IRTRACK_ISA_FN(weighted_sum_isa_table)() {
  static const WeightedSumTable t{IRTRACK_ISA_NAME, &rows};
  return &t;
}

}  // namespace irtrack

// Weighted sum (see weighted_sum.h): scalar reference and ISA dispatch.
#include "kernels/eltwise/weighted_sum.h"

#include "kernels/common/dispatch.h"

namespace irtrack {

void weighted_sum_reference(const WeightedSumArgs& a, int64_t row_begin, int64_t row_end) {
  for (int64_t row = row_begin; row < row_end; ++row) {
    const int64_t b = row / a.c, off = row * a.p;
    float* o = a.out + off;
    const float* w0 = a.w + (b * a.k + a.channel[0]) * a.p;
    for (int64_t i = 0; i < a.p; ++i) o[i] = a.x[0][off + i] * w0[i];
    for (int t = 1; t < a.terms; ++t) {
      const float* wt = a.w + (b * a.k + a.channel[t]) * a.p;
      const float* xt = a.x[t] + off;
      for (int64_t i = 0; i < a.p; ++i) o[i] = o[i] + xt[i] * wt[i];
    }
  }
}

IRTRACK_DEFINE_OPTIONAL_ISA_DISPATCH(WeightedSumTable, weighted_sum_table, weighted_sum_isa_table)

}  // namespace irtrack

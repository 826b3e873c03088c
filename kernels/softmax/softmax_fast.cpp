// Fast softmax / matmul dispatch (see softmax_fast.h).
#include "kernels/softmax/softmax_fast.h"

#include "kernels/common/dispatch.h"

namespace irtrack {

IRTRACK_DECLARE_ISA_TABLES(SoftmaxFastTable, softmax_fast_isa_table)

const SoftmaxFastTable* softmax_fast_table(Isa isa) {
  static const IsaTables<SoftmaxFastTable> tables = [] {
    IsaTables<SoftmaxFastTable> t;
    IRTRACK_ISA_SET_SSE4(t, softmax_fast_isa_table)
    IRTRACK_ISA_SET_AVX2(t, softmax_fast_isa_table)
    IRTRACK_ISA_SET_AVX512(t, softmax_fast_isa_table)
    IRTRACK_ISA_SET_NEON(t, softmax_fast_isa_table)
    return t;
  }();
  return tables.select(isa);
}

int64_t softmax_fast_items(int64_t outer, int64_t inner, int lanes) {
  return inner >= lanes ? outer * ((inner + lanes - 1) / lanes) : outer * inner;
}

}  // namespace irtrack

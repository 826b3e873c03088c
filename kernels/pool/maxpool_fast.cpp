// Fast max-pool dispatch (see maxpool_fast.h).
#include "kernels/pool/maxpool_fast.h"

#include "kernels/common/dispatch.h"

namespace irtrack {

IRTRACK_DECLARE_ISA_TABLES(MaxPoolFastTable, maxpool_fast_isa_table)

const MaxPoolFastTable* maxpool_fast_table(Isa isa) {
  static const IsaTables<MaxPoolFastTable> tables = [] {
    IsaTables<MaxPoolFastTable> t;
    IRTRACK_ISA_SET_SSE4(t, maxpool_fast_isa_table)
    IRTRACK_ISA_SET_AVX2(t, maxpool_fast_isa_table)
    IRTRACK_ISA_SET_AVX512(t, maxpool_fast_isa_table)
    IRTRACK_ISA_SET_NEON(t, maxpool_fast_isa_table)
    return t;
  }();
  return tables.select(isa);
}

}  // namespace irtrack

// Fast max-pool dispatch (see maxpool_fast.h).
#include "kernels/pool/maxpool_fast.h"

#include "kernels/common/dispatch.h"

namespace irtrack {

IRTRACK_DEFINE_OPTIONAL_ISA_DISPATCH(MaxPoolFastTable, maxpool_fast_table, maxpool_fast_isa_table)

}  // namespace irtrack

// Fast resize dispatch (see resize_fast.h).
#include "kernels/resize/resize_fast.h"

#include "kernels/common/dispatch.h"

namespace irtrack {

IRTRACK_DEFINE_OPTIONAL_ISA_DISPATCH(ResizeFastTable, resize_fast_table, resize_fast_isa_table)

}  // namespace irtrack

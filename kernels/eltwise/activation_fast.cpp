// Standalone activations: dispatch (see activation_fast.h).
#include "kernels/eltwise/activation_fast.h"

#include "kernels/common/dispatch.h"

namespace irtrack {

IRTRACK_DEFINE_OPTIONAL_ISA_DISPATCH(ActivationFastTable, activation_fast_table, activation_fast_isa_table)

}  // namespace irtrack

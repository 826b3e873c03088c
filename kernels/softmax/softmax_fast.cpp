// Fast softmax / matmul dispatch (see softmax_fast.h).
#include "kernels/softmax/softmax_fast.h"

#include "kernels/common/dispatch.h"

namespace irtrack {

IRTRACK_DEFINE_OPTIONAL_ISA_DISPATCH(SoftmaxFastTable, softmax_fast_table, softmax_fast_isa_table)

int64_t softmax_fast_items(int64_t outer, int64_t inner, int lanes) {
  return inner >= lanes ? outer * ((inner + lanes - 1) / lanes) : outer * inner;
}

}  // namespace irtrack

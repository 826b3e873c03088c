// DFL expectation (see dfl_expectation.h): scalar reference and ISA dispatch.
#include "kernels/softmax/dfl_expectation.h"

#include "kernels/common/dispatch.h"

namespace irtrack {

void dfl_reference(const DflArgs& a, int64_t row_begin, int64_t row_end) {
  for (int64_t row = row_begin; row < row_end; ++row)
    for (int64_t p = 0; p < a.anchors; ++p) a.out[row * a.out_row_stride() + p] = dfl_reference_anchor(a, row, p);
}

IRTRACK_DEFINE_OPTIONAL_ISA_DISPATCH(DflTable, dfl_table, dfl_isa_table)

}  // namespace irtrack

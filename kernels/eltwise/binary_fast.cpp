// Fast binary ops: dispatch and the row walk (see binary_fast.h).
#include "kernels/eltwise/binary_fast.h"

#include "kernels/common/dispatch.h"

namespace irtrack {

IRTRACK_DEFINE_OPTIONAL_ISA_DISPATCH(BinaryFastTable, binary_fast_table, binary_fast_isa_table)

void binary_fast_f32(const BinaryFastTable& t, BinaryOp op, const NdShape& out, const float* a,
                     const int64_t* a_strides, const float* b, const int64_t* b_strides, float* dst, int64_t row_begin,
                     int64_t row_end) {
  const int r = out.rank;
  const int64_t inner = r ? out.d[r - 1] : 1;
  const int64_t ia = r ? a_strides[r - 1] : 0, ib = r ? b_strides[r - 1] : 0;
  for (int64_t row = row_begin; row < row_end; ++row) {
    int64_t oa, ob;
    binary_row_offsets(out, a_strides, b_strides, row, &oa, &ob);
    if (!t.row_f32(op, inner, a + oa, ia, b + ob, ib, dst + row * inner))
      binary_reference<float>(op, out, a, a_strides, b, b_strides, dst, row, row + 1);
  }
}

}  // namespace irtrack

// Fast binary ops: dispatch and the row walk (see binary_fast.h).
#include "kernels/eltwise/binary_fast.h"

#include "kernels/common/dispatch.h"

namespace irtrack {

IRTRACK_DEFINE_OPTIONAL_ISA_DISPATCH(BinaryFastTable, binary_fast_table, binary_fast_isa_table)

void binary_fast_f32(const BinaryFastTable& t, BinaryOp op, const NdShape& out, const float* a,
                     const int64_t* a_strides, const float* b, const int64_t* b_strides, float* dst, int64_t row_begin,
                     int64_t row_end) {
  for_each_binary_row(out, a_strides, b_strides, row_begin, row_end,
                      [&](int64_t row, int64_t n, int64_t oa, int64_t ia, int64_t ob, int64_t ib) {
                        if (!t.row_f32(op, n, a + oa, ia, b + ob, ib, dst + row * n))
                          binary_reference<float>(op, out, a, a_strides, b, b_strides, dst, row, row + 1);
                      });
}

}  // namespace irtrack

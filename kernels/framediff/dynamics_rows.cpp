// Frame-dynamics row kernels: the scalar reference table and the ISA dispatch.
#include "kernels/framediff/dynamics_rows.h"

#include "kernels/common/dispatch.h"

namespace irtrack {

const DynamicsRowTable& dynamics_rows_reference() {
  static const DynamicsRowTable table{
      &dynamics_scalar::gray_from_bgr8, &dynamics_scalar::gray_from_u16,
      &dynamics_scalar::abs_diff2, &dynamics_scalar::normalize_u8,
      &dynamics_scalar::fd_normalize3};
  return table;
}

IRTRACK_DEFINE_ISA_DISPATCH(DynamicsRowTable, dynamics_rows_for, dynamics_rows_reference, dynamics_rows_table)

}  // namespace irtrack

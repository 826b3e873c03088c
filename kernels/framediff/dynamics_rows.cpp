// Frame-dynamics row kernels: the scalar reference table and the ISA dispatch.
#include "kernels/framediff/dynamics_rows.h"

#include "kernels/common/dispatch.h"

namespace irtrack {

IRTRACK_DECLARE_ISA_TABLES(DynamicsRowTable, dynamics_rows_table)

const DynamicsRowTable& dynamics_rows_reference() {
  static const DynamicsRowTable table{
      &dynamics_scalar::gray_from_bgr8, &dynamics_scalar::gray_from_u16,
      &dynamics_scalar::abs_diff2, &dynamics_scalar::normalize_u8,
      &dynamics_scalar::fd_normalize3};
  return table;
}

const DynamicsRowTable& dynamics_rows_for(Isa isa) {
  static const IsaTables<DynamicsRowTable> tables = [] {
    IsaTables<DynamicsRowTable> t;
    t.scalar = &dynamics_rows_reference();
    IRTRACK_FILL_ISA_TABLES(t, dynamics_rows_table)
    return t;
  }();
  return *tables.select(isa);
}

}  // namespace irtrack

// score_scan: scalar reference and dispatch (SIMD variants in score_scan_simd.cpp).
#include "kernels/boxes/score_scan.h"

#include "kernels/boxes/score_scan_scalar_inl.h"
#include "kernels/common/dispatch.h"

namespace irtrack {

IRTRACK_DECLARE_ISA_TABLES(ScoreScanTable, score_scan_table)

const ScoreScanTable& score_scan_reference() {
  static const ScoreScanTable table{&score_scan_scalar_range};
  return table;
}

const ScoreScanTable& score_scan_for(Isa isa) {
  static const IsaTables<ScoreScanTable> tables = [] {
    IsaTables<ScoreScanTable> t;
    t.scalar = &score_scan_reference();
    IRTRACK_FILL_ISA_TABLES(t, score_scan_table)
    return t;
  }();
  return *tables.select(isa);
}

}  // namespace irtrack

// score_scan: scalar reference and dispatch (SIMD variants in score_scan_simd.cpp).
#include "kernels/boxes/score_scan.h"

#include "kernels/boxes/score_scan_scalar_inl.h"
#include "kernels/common/dispatch.h"

namespace irtrack {

const ScoreScanTable& score_scan_reference() {
  static const ScoreScanTable table{&score_scan_scalar_range};
  return table;
}

IRTRACK_DEFINE_ISA_DISPATCH(ScoreScanTable, score_scan_for, score_scan_reference, score_scan_table)

}  // namespace irtrack

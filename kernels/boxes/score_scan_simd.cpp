// score_scan SIMD variant, compiled once per ISA (IRTRACK_ARCH) by irtrack_add_isa_variants.
// Candidates are rare (most anchors score far below the threshold), so a block of lanes is
// tested with one vector compare and only blocks holding a hit are resolved by the scalar
// code, which keeps the hits' order and values identical to the reference.
#include <xsimd/xsimd.hpp>

#include "kernels/boxes/score_scan.h"
#include "kernels/boxes/score_scan_scalar_inl.h"

namespace irtrack {
namespace {

size_t scan(const float* scores, size_t nc, size_t n, size_t stride, float thr, uint32_t* index,
            float* best, int32_t* cls, size_t capacity) {
  using batch = xsimd::batch<float, IRTRACK_ARCH>;
  constexpr size_t kLanes = batch::size;
  const batch vthr(thr);
  size_t found = 0;
  size_t a = 0;
  for (; a + kLanes <= n; a += kLanes) {
    // "Some class score > thr" is a superset of "best score > thr" even with NaNs present,
    // which a vector max would not guarantee (its NaN operand order varies by ISA).
    auto hit = batch::load_unaligned(scores + a) > vthr;
    for (size_t k = 1; k < nc; ++k) hit = hit || (batch::load_unaligned(scores + k * stride + a) > vthr);
    if (xsimd::any(hit))
      found = score_scan_scalar_block(scores, nc, a, a + kLanes, stride, thr, index, best, cls,
                                      capacity, found);
  }
  return score_scan_scalar_block(scores, nc, a, n, stride, thr, index, best, cls, capacity,
                                 found);
}

}  // namespace

const ScoreScanTable* IRTRACK_ISA_FN(score_scan_table)() {
  static const ScoreScanTable table{&scan};
  return &table;
}

}  // namespace irtrack

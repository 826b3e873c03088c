// score_scan: the hot loop of detector decode. For N anchors with nc class-score rows
// (row-major [nc, N], row stride `stride` floats), finds every anchor whose best class score
// is > thr, in anchor order, with that score and its class (the first class holding the max).
// Exact in every variant: only comparisons, no arithmetic.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/common/isa.h"

namespace irtrack {

struct ScoreScanTable {
  // Writes up to `capacity` hits; returns the number of hits (which may exceed capacity, in
  // which case only the first `capacity` are written).
  size_t (*scan)(const float* scores, size_t nc, size_t n, size_t stride, float thr,
                 uint32_t* index, float* best, int32_t* cls, size_t capacity);
};

const ScoreScanTable& score_scan_reference();
const ScoreScanTable& score_scan_for(Isa isa);
inline const ScoreScanTable& score_scan() { return score_scan_for(active_isa()); }

}  // namespace irtrack

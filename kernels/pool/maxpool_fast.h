// Fast 2-D max pooling with xsimd, compiled per ISA, bit-identical to maxpool2d_reference:
// vectors over output columns where the whole window row lies inside the image, the
// reference's per-output rule (maxpool2d_at) at the borders. Max is exact, and the NaN rule
// (the first NaN in tap order wins) is kept lane by lane; a small (padded-copy) plane with no
// NaN at all takes a compare and a select per tap instead. Stride 1 along x only (SPPF's
// 5x5); other shapes run the reference.
#pragma once

#include <cstdint>

#include "kernels/common/isa.h"
#include "kernels/pool/maxpool_reference.h"

namespace irtrack {

struct MaxPoolFastTable {
  const char* isa;
  // Same arguments as maxpool2d_reference; requires s.stride_w == 1.
  void (*maxpool)(const Pool2dShape& s, const float* x, float* y, int64_t plane_begin, int64_t plane_end);
};

// Null for the scalar ISA (the reference is the scalar kernel).
const MaxPoolFastTable* maxpool_fast_table(Isa isa);

}  // namespace irtrack

// Element-wise comparison of two tensors, the validation report of `irtrack compare`:
// maximum absolute and relative difference, maximum distance in units in the last place,
// and the share of bit-identical elements.
#pragma once

#include <cstddef>
#include <cstdint>

#include "engine/formats/npy.h"

namespace irtrack {

struct TensorDiff {
  size_t count = 0;
  size_t identical = 0;        // elements with identical bits
  double max_abs = 0;          // max |a - b| (inf if one side is NaN and the other is not)
  double max_rel = 0;          // max |a - b| / max(|a|, |b|) (0 where both are 0)
  uint64_t max_ulp = 0;        // floats: steps between the two values; ints: |a - b|
  size_t worst_index = 0;      // flat index of max_abs
};

// Shapes and dtypes must match.
Status compare_tensors(const NpyArray& a, const NpyArray& b, TensorDiff* out);

}  // namespace irtrack

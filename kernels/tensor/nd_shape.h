// NdShape: a fixed-capacity tensor shape (rank <= 8, no allocation) and row-major strides, the
// shape type every tensor kernel takes.
#pragma once

#include <cstdint>

namespace irtrack {

constexpr int kMaxRank = 8;

struct NdShape {
  int rank = 0;
  int64_t d[kMaxRank] = {};

  int64_t count() const {
    int64_t n = 1;
    for (int i = 0; i < rank; ++i) n *= d[i];
    return n;
  }
  // Row-major element strides.
  void strides(int64_t* s) const {
    int64_t acc = 1;
    for (int i = rank - 1; i >= 0; --i) {
      s[i] = acc;
      acc *= d[i];
    }
  }
};

}  // namespace irtrack

// The scalar score scan, shared by the reference table and the SIMD variants' tails.
#pragma once

#include <cstddef>
#include <cstdint>

namespace irtrack {

// Scans anchors [0, n) of a [nc, stride] score block; `base` is added to written indices and
// `found` is the number of hits already written (so tails can append).
inline size_t score_scan_scalar_block(const float* scores, size_t nc, size_t begin, size_t end,
                                      size_t stride, float thr, uint32_t* index, float* best,
                                      int32_t* cls, size_t capacity, size_t found) {
  for (size_t a = begin; a < end; ++a) {
    float m = scores[a];
    int32_t c = 0;
    for (size_t k = 1; k < nc; ++k) {
      const float v = scores[k * stride + a];
      if (v > m) {
        m = v;
        c = static_cast<int32_t>(k);
      }
    }
    if (m > thr) {
      if (found < capacity) {
        index[found] = static_cast<uint32_t>(a);
        best[found] = m;
        cls[found] = c;
      }
      ++found;
    }
  }
  return found;
}

inline size_t score_scan_scalar_range(const float* scores, size_t nc, size_t n, size_t stride,
                                      float thr, uint32_t* index, float* best, int32_t* cls,
                                      size_t capacity) {
  return score_scan_scalar_block(scores, nc, 0, n, stride, thr, index, best, cls, capacity, 0);
}

}  // namespace irtrack

// Software prefetch of a span of floats: every 64-byte cache line overlapping [begin, end),
// for reading. The convolution kernels use it where they read many short rows a plane apart,
// more streams than the hardware prefetcher follows. kLocality is __builtin_prefetch's
// (3: into L1, 2: into L2). A hint only: no effect on any result.
#pragma once

#include <cstdint>

namespace irtrack {

template <int kLocality = 3>
inline void prefetch_span(const float* begin, const float* end) {
  if (begin >= end) return;
  const uintptr_t last = reinterpret_cast<uintptr_t>(end - 1);
  for (uintptr_t line = reinterpret_cast<uintptr_t>(begin) & ~uintptr_t{63}; line <= last; line += 64)
    __builtin_prefetch(reinterpret_cast<const void*>(line), 0, kLocality);
}

}  // namespace irtrack

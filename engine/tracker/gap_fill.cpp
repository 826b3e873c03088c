// Offline gap filler (see gap_fill.h).
#include "engine/tracker/gap_fill.h"

#include <cstddef>

namespace irtrack {

void fill_track_gaps(std::vector<OptionalXywh>* track) {
  std::vector<OptionalXywh>& t = *track;
  const ptrdiff_t n = static_cast<ptrdiff_t>(t.size());
  ptrdiff_t prev = -1;
  for (ptrdiff_t i = 0; i < n; ++i) {
    if (!t[i].present) continue;
    if (prev >= 0 && i - prev > 1) {
      const XywhBox& a = t[prev].box;
      const XywhBox& b = t[i].box;
      for (ptrdiff_t k = prev + 1; k < i; ++k) {
        const double alpha = static_cast<double>(k - prev) / static_cast<double>(i - prev);
        t[k].present = true;
        t[k].box = {a.x * (1 - alpha) + b.x * alpha, a.y * (1 - alpha) + b.y * alpha,
                    a.w * (1 - alpha) + b.w * alpha, a.h * (1 - alpha) + b.h * alpha};
      }
    }
    prev = i;
  }
  if (prev >= 0)
    for (ptrdiff_t k = prev + 1; k < n; ++k) t[k] = t[prev];
}

}  // namespace irtrack

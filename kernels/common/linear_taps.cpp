// INTER_LINEAR taps (see linear_taps.h).
#include "kernels/common/linear_taps.h"

#include <cmath>

namespace irtrack {

LinearTaps linear_taps(int src_size, int dst_size) {
  LinearTaps t;
  t.index.resize(static_cast<size_t>(dst_size));
  t.frac.resize(static_cast<size_t>(dst_size));
  const double scale = static_cast<double>(src_size) / dst_size;
  for (int d = 0; d < dst_size; ++d) {
    float f = static_cast<float>((d + 0.5) * scale - 0.5);
    int i = static_cast<int>(std::floor(f));
    f -= static_cast<float>(i);
    if (i < 0) {
      i = 0;
      f = 0;
    }
    if (i >= src_size - 1) {
      i = src_size - 1;
      f = 0;
    }
    t.index[static_cast<size_t>(d)] = i;
    t.frac[static_cast<size_t>(d)] = f;
  }
  return t;
}

}  // namespace irtrack

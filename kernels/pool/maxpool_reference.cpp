// Max pooling reference (see maxpool_reference.h).
#include "kernels/pool/maxpool_reference.h"

namespace irtrack {

void maxpool2d_reference(const Pool2dShape& s, const float* x, float* y, int64_t plane_begin, int64_t plane_end) {
  for (int64_t p = plane_begin; p < plane_end; ++p) {
    const float* xp = x + p * s.ih * s.iw;
    float* yp = y + p * s.oh * s.ow;
    for (int64_t oy = 0; oy < s.oh; ++oy)
      for (int64_t ox = 0; ox < s.ow; ++ox) yp[oy * s.ow + ox] = maxpool2d_at(s, xp, oy, ox);
  }
}

}  // namespace irtrack

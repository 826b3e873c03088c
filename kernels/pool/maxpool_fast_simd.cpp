// Fast max pooling with xsimd, compiled once per ISA (IRTRACK_ARCH); contract in maxpool_fast.h.
#include <xsimd/xsimd.hpp>

#include <algorithm>
#include <limits>

#include "kernels/pool/maxpool_fast.h"

namespace irtrack {
namespace {

using Arch = IRTRACK_ARCH;
using F = xsimd::batch<float, Arch>;
constexpr int64_t kW = static_cast<int64_t>(F::size);

// m after one more tap v, per lane: a NaN already in m stays; a NaN in v replaces m; else max.
inline F max_tap(const F& m, const F& v) {
  return xsimd::select(xsimd::isnan(m), m, xsimd::select(xsimd::isnan(v), v, xsimd::max(m, v)));
}

void maxpool(const Pool2dShape& s, const float* x, float* y, int64_t plane_begin, int64_t plane_end) {
  // Output columns whose window row is inside [0, iw): ox - pad_left >= 0 and
  // ox - pad_left + (kw - 1) * dil_w < iw (stride 1 along x).
  const int64_t lo = s.pad_left, hi = s.iw + s.pad_left - (s.kw - 1) * s.dil_w;  // [lo, hi)
  for (int64_t p = plane_begin; p < plane_end; ++p) {
    const float* xp = x + p * s.ih * s.iw;
    float* yp = y + p * s.oh * s.ow;
    for (int64_t oy = 0; oy < s.oh; ++oy) {
      float* yr = yp + oy * s.ow;
      int64_t ox = 0;
      for (; ox < std::min(lo, s.ow); ++ox) yr[ox] = maxpool2d_at(s, xp, oy, ox);
      for (; ox + kW <= std::min(hi, s.ow); ox += kW) {
        F m(-std::numeric_limits<float>::infinity());
        for (int64_t ky = 0; ky < s.kh; ++ky) {
          const int64_t iy = oy * s.stride_h - s.pad_top + ky * s.dil_h;
          if (iy < 0 || iy >= s.ih) continue;
          const float* row = xp + iy * s.iw + ox - s.pad_left;
          for (int64_t kx = 0; kx < s.kw; ++kx) m = max_tap(m, F::load_unaligned(row + kx * s.dil_w));
        }
        m.store_unaligned(yr + ox);
      }
      for (; ox < s.ow; ++ox) yr[ox] = maxpool2d_at(s, xp, oy, ox);
    }
  }
}

}  // namespace

const MaxPoolFastTable* IRTRACK_ISA_FN(maxpool_fast_isa_table)() {
  static const MaxPoolFastTable table{IRTRACK_ISA_NAME, &maxpool};
  return &table;
}

}  // namespace irtrack

// Fast max pooling with xsimd, compiled once per ISA (IRTRACK_ARCH); contract in maxpool_fast.h.
#include <xsimd/xsimd.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "kernels/pool/maxpool_fast.h"

namespace irtrack {
namespace {

using Arch = IRTRACK_ARCH;
using F = xsimd::batch<float, Arch>;
constexpr int64_t kW = static_cast<int64_t>(F::size);

// m after one more tap v, per lane: a NaN already in m stays; a NaN in v replaces m; else
// v where v > m, the reference's `if (v > m) m = v`: of +0 and -0 the first met stays. Not a
// max instruction: on a tie of zeros x86's returns its second operand and NEON's +0.
inline F max_tap(const F& m, const F& v) {
  return xsimd::select(xsimd::isnan(m), m, xsimd::select(xsimd::isnan(v) || v > m, v, m));
}

// max_tap where no tap is NaN: the same value, one compare and one select on the chain
// instead of four operations.
inline F max_tap_no_nan(const F& m, const F& v) { return xsimd::select(v > m, v, m); }

// True when some float of [p, p + n) is NaN.
inline bool has_nan(const float* p, int64_t n) {
  auto any = xsimd::batch_bool<float, Arch>(false);
  int64_t i = 0;
  for (; i + kW <= n; i += kW) {
    const F v = F::load_unaligned(p + i);
    any = any || xsimd::isnan(v);
  }
  bool nan = xsimd::any(any);
  for (; i < n; ++i) nan = nan || std::isnan(p[i]);
  return nan;
}

// Planes small enough for a stack copy padded with -inf (SPPF's, at the models' P5): every
// output then takes the vector loop, where the border outputs would each take the reference's
// scalar per-tap loop (most of the time on a 20-wide plane). A -inf tap is what the
// reference's skipped padding tap is: it never changes m, NaN or not.
constexpr int64_t kPaddedFloats = 4096;

// The padded plane's geometry: rows from -pad_top, columns from -pad_left, wide enough for a
// whole vector of outputs from any column.
struct PaddedPlane {
  int64_t h = 0, w = 0;
  explicit PaddedPlane(const Pool2dShape& s) {
    const int64_t last_row = (s.oh - 1) * s.stride_h - s.pad_top + (s.kh - 1) * s.dil_h;
    const int64_t last_col = std::max<int64_t>(s.ow, kW) - 1 - s.pad_left + (s.kw - 1) * s.dil_w;
    h = std::max<int64_t>(s.ih, last_row + 1) + s.pad_top;
    w = std::max<int64_t>(s.iw, last_col + 1) + s.pad_left;
  }
  bool fits() const { return h * w <= kPaddedFloats; }
};

// Whole vectors of a row's outputs from column 0: the last one overlapping the one before
// (the same values again) or, on a row narrower than a vector, one partial vector.
inline int64_t vector_column(int64_t ox0, int64_t ow) { return ow >= kW ? std::min(ox0, ow - kW) : 0; }

// Separable: each padded row's maximum over its kw taps first (`rows`), then the kh rows'
// maxima — 2.5x fewer taps for 5x5. The reference's fold (max_tap from -inf, row by row, tap
// by tap) keeps the first NaN met, else the first of the largest values met; folding each row
// from -inf and then the rows in order gives that same value (a -inf start never changes what
// follows), so the bits are the reference's.
// kNoNan: the plane holds no NaN (has_nan), so every tap takes max_tap_no_nan.
template <bool kNoNan>
void maxpool_padded(const Pool2dShape& s, const PaddedPlane& g, const float* xp, float* yp) {
  const auto tap = [](const F& m, const F& v) { return kNoNan ? max_tap_no_nan(m, v) : max_tap(m, v); };
  alignas(64) float buf[kPaddedFloats];
  alignas(64) float rows[kPaddedFloats];  // rows[r * g.w + ox]: padded row r's maximum for output column ox
  std::fill(buf, buf + g.h * g.w, -std::numeric_limits<float>::infinity());
  for (int64_t iy = 0; iy < s.ih; ++iy) std::copy(xp + iy * s.iw, xp + (iy + 1) * s.iw, buf + (iy + s.pad_top) * g.w + s.pad_left);
  const int64_t used_rows = (s.oh - 1) * s.stride_h + (s.kh - 1) * s.dil_h + 1;
  for (int64_t r = 0; r < used_rows; ++r)
    for (int64_t ox0 = 0; ox0 < s.ow; ox0 += kW) {
      const int64_t ox = vector_column(ox0, s.ow);
      const float* row = buf + r * g.w + ox;
      F m(-std::numeric_limits<float>::infinity());
      for (int64_t kx = 0; kx < s.kw; ++kx) m = tap(m, F::load_unaligned(row + kx * s.dil_w));
      m.store_unaligned(rows + r * g.w + ox);
    }
  for (int64_t oy = 0; oy < s.oh; ++oy) {
    float* yr = yp + oy * s.ow;
    for (int64_t ox0 = 0; ox0 < s.ow; ox0 += kW) {
      const int64_t ox = vector_column(ox0, s.ow);
      F m(-std::numeric_limits<float>::infinity());
      for (int64_t ky = 0; ky < s.kh; ++ky)
        m = tap(m, F::load_unaligned(rows + (oy * s.stride_h + ky * s.dil_h) * g.w + ox));
      if (s.ow >= kW) {
        m.store_unaligned(yr + ox);
      } else {
        alignas(64) float lanes[kW];
        m.store_aligned(lanes);
        std::copy(lanes, lanes + s.ow, yr);
      }
    }
  }
}

void maxpool(const Pool2dShape& s, const float* x, float* y, int64_t plane_begin, int64_t plane_end) {
  // Output columns whose window row is inside [0, iw): ox - pad_left >= 0 and
  // ox - pad_left + (kw - 1) * dil_w < iw (stride 1 along x).
  const int64_t lo = s.pad_left, hi = s.iw + s.pad_left - (s.kw - 1) * s.dil_w;  // [lo, hi)
  const PaddedPlane padded(s);
  for (int64_t p = plane_begin; p < plane_end; ++p) {
    const float* xp = x + p * s.ih * s.iw;
    float* yp = y + p * s.oh * s.ow;
    if (padded.fits()) {
      if (has_nan(xp, s.ih * s.iw)) maxpool_padded<false>(s, padded, xp, yp);
      else maxpool_padded<true>(s, padded, xp, yp);
      continue;
    }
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

// Fast resize with xsimd, compiled once per ISA (IRTRACK_ARCH); contract in resize_fast.h.
#include <xsimd/xsimd.hpp>

#include <cstring>
#include <type_traits>

#include "kernels/common/simd_convert.h"
#include "kernels/resize/resize_fast.h"

namespace irtrack {
namespace {

using Arch = IRTRACK_ARCH;
using F = xsimd::batch<float, Arch>;
constexpr int64_t kW = static_cast<int64_t>(F::size);

// H[ox] = w0[ox] * r[i0[ox]] + w1[ox] * r[i1[ox]]: the reference's inner expression, a vector
// of outputs at a time where the ISA gathers in one instruction (AVX2, AVX-512).
void horizontal(const ResizeAxisTaps& tw, const float* r, float* h, int64_t ow) {
  using I = xsimd::batch<int32_t, Arch>;
  int64_t ox = 0;
  if constexpr (std::is_base_of<xsimd::avx2, Arch>::value || std::is_same<Arch, xsimd::avx512bw>::value)
    for (; ox + kW <= ow; ox += kW) {
      const I i0 = I::load_unaligned(tw.i0.data() + ox), i1 = I::load_unaligned(tw.i1.data() + ox);
      // Taps non-decreasing along the row (resize_axis_taps), so the vector's first i0 and
      // last i1 bound its window (upsampling by 2, 4, 8: 9 to 17 floats).
      F v0, v1;
      simd::gather_pair_f32<Arch>(r, i0, i1, tw.i0[static_cast<size_t>(ox)], tw.i1[static_cast<size_t>(ox + kW - 1)], &v0, &v1);
      (F::load_unaligned(tw.w0.data() + ox) * v0 + F::load_unaligned(tw.w1.data() + ox) * v1).store_unaligned(h + ox);
    }
  for (; ox < ow; ++ox) {
    const size_t k = static_cast<size_t>(ox);
    h[ox] = tw.w0[k] * r[tw.i0[k]] + tw.w1[k] * r[tw.i1[k]];
  }
}

void resize2d(bool linear, const ResizeAxisTaps& th, const ResizeAxisTaps& tw, const float* x, int64_t ih, int64_t iw,
              float* y, int64_t plane_begin, int64_t plane_end, float* scratch) {
  const int64_t oh = static_cast<int64_t>(th.i0.size()), ow = static_cast<int64_t>(tw.i0.size());
  for (int64_t p = plane_begin; p < plane_end; ++p) {
    const float* xp = x + p * ih * iw;
    float* yp = y + p * oh * ow;
    if (!linear) {
      for (int64_t oy = 0; oy < oh; ++oy) {
        float* yr = yp + oy * ow;
        const int32_t r = th.i0[static_cast<size_t>(oy)];
        if (oy > 0 && th.i0[static_cast<size_t>(oy - 1)] == r) {
          std::memcpy(yr, yr - ow, static_cast<size_t>(ow) * sizeof(float));
          continue;
        }
        const float* src = xp + static_cast<int64_t>(r) * iw;
        for (int64_t ox = 0; ox < ow; ++ox) yr[ox] = src[tw.i0[static_cast<size_t>(ox)]];
      }
      continue;
    }
    // Two row slots of horizontal interpolations, tagged with their input row.
    float* slot[2] = {scratch, scratch + ow};
    int32_t tag[2] = {-1, -1};
    // The slot holding input row r, made if needed in the slot other than `keep`.
    const auto row_slot = [&](int32_t r, int keep) {
      for (int k = 0; k < 2; ++k)
        if (tag[k] == r) return k;
      const int k = keep == 0 ? 1 : 0;
      horizontal(tw, xp + static_cast<int64_t>(r) * iw, slot[k], ow);
      tag[k] = r;
      return k;
    };
    for (int64_t oy = 0; oy < oh; ++oy) {
      const size_t ky = static_cast<size_t>(oy);
      const int32_t r0 = th.i0[ky], r1 = th.i1[ky];
      const int have1 = tag[0] == r1 ? 0 : (tag[1] == r1 ? 1 : -1);
      const int s0 = row_slot(r0, have1);
      const int s1 = r1 == r0 ? s0 : row_slot(r1, s0);
      const float* a = slot[s0];
      const float* b = slot[s1];
      const float h0 = th.w0[ky], h1 = th.w1[ky];
      float* yr = yp + oy * ow;
      int64_t ox = 0;
      const F vh0(h0), vh1(h1);
      for (; ox + kW <= ow; ox += kW)
        (vh0 * F::load_unaligned(a + ox) + vh1 * F::load_unaligned(b + ox)).store_unaligned(yr + ox);
      for (; ox < ow; ++ox) yr[ox] = h0 * a[ox] + h1 * b[ox];
    }
  }
}

}  // namespace

const ResizeFastTable* IRTRACK_ISA_FN(resize_fast_isa_table)() {
  static const ResizeFastTable t{IRTRACK_ISA_NAME, &resize2d};
  return &t;
}

}  // namespace irtrack

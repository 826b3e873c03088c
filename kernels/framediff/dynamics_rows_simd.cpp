// Frame-dynamics row kernels with xsimd, compiled once per ISA (IRTRACK_ARCH).
// Vectorised across pixels; tails fall back to the scalar definitions, which compute the
// same values, so results are bit-identical to the reference on every ISA.
#include <xsimd/xsimd.hpp>

#include "kernels/common/simd_convert.h"
#include "kernels/framediff/dynamics_rows.h"

namespace irtrack {
namespace {

using Arch = IRTRACK_ARCH;
using u8v = xsimd::batch<uint8_t, Arch>;
using f32v = xsimd::batch<float, Arch>;
constexpr size_t kU8 = u8v::size;
constexpr size_t kF32 = f32v::size;

// |a - b| on unsigned bytes without widening.
inline u8v abs_diff(const u8v& a, const u8v& b) { return xsimd::max(a, b) - xsimd::min(a, b); }

// xsimd 8.1 has no deinterleaving load; the per-ISA build of the plain loop is vectorised
// by the compiler with this file's ISA flags (integer-only, so exact by construction).
void gray_from_bgr8(const uint8_t* bgr, uint8_t* gray, size_t n) {
  dynamics_scalar::gray_from_bgr8(bgr, gray, n);
}

void gray_from_u16(const uint16_t* src, uint8_t* gray, size_t n, uint16_t lo, float scale) {
  // Converted lane by lane through float32 exactly as the scalar code does.
  const f32v vlo(static_cast<float>(lo)), vscale(scale), zero(0.0f), top(255.0f);
  size_t i = 0;
  alignas(64) float tmp[kF32];
  for (; i + kF32 <= n; i += kF32) {
    f32v v = simd::load_uint_as_f32<Arch>(src + i);
    // (v - lo) is exact in float32 for 16-bit operands, as the scalar int subtraction is.
    v = xsimd::min(xsimd::max((v - vlo) * vscale, zero), top);
    v.store_aligned(tmp);
    for (size_t k = 0; k < kF32; ++k) gray[i + k] = static_cast<uint8_t>(static_cast<int32_t>(tmp[k]));
  }
  dynamics_scalar::gray_from_u16(src + i, gray + i, n - i, lo, scale);
}

void abs_diff2(const uint8_t* cur, const uint8_t* prev, const uint8_t* prev2, uint8_t* d1,
               uint8_t* d2, size_t n) {
  size_t i = 0;
  for (; i + kU8 <= n; i += kU8) {
    const u8v c = u8v::load_unaligned(cur + i);
    abs_diff(c, u8v::load_unaligned(prev + i)).store_unaligned(d1 + i);
    abs_diff(c, u8v::load_unaligned(prev2 + i)).store_unaligned(d2 + i);
  }
  dynamics_scalar::abs_diff2(cur + i, prev + i, prev2 + i, d1 + i, d2 + i, n - i);
}

void normalize_u8(const uint8_t* src, float* dst, size_t n, float mean, float std) {
  const f32v vmean(mean), vstd(std);
  size_t i = 0;
  for (; i + kF32 <= n; i += kF32)
    simd::div_exact<Arch>(simd::load_uint_as_f32<Arch>(src + i) - vmean, vstd).store_unaligned(dst + i);
  dynamics_scalar::normalize_u8(src + i, dst + i, n - i, mean, std);
}

void fd_normalize3(const uint8_t* cur, const uint8_t* prev, const uint8_t* prev2,
                   float* const out[3], size_t n, const float mean[3], const float std[3]) {
  const f32v m0(mean[0]), m1(mean[1]), m2(mean[2]), s0(std[0]), s1(std[1]), s2(std[2]);
  alignas(64) uint8_t d1[kU8], d2[kU8];
  size_t i = 0;
  for (; i + kU8 <= n; i += kU8) {
    const u8v c = u8v::load_unaligned(cur + i);
    abs_diff(c, u8v::load_unaligned(prev + i)).store_aligned(d1);
    abs_diff(c, u8v::load_unaligned(prev2 + i)).store_aligned(d2);
    for (size_t k = 0; k < kU8; k += kF32) {
      simd::div_exact<Arch>(simd::load_uint_as_f32<Arch>(cur + i + k) - m0, s0).store_unaligned(out[0] + i + k);
      simd::div_exact<Arch>(simd::load_uint_as_f32<Arch>(d1 + k) - m1, s1).store_unaligned(out[1] + i + k);
      simd::div_exact<Arch>(simd::load_uint_as_f32<Arch>(d2 + k) - m2, s2).store_unaligned(out[2] + i + k);
    }
  }
  float* const tail[3] = {out[0] + i, out[1] + i, out[2] + i};
  dynamics_scalar::fd_normalize3(cur + i, prev + i, prev2 + i, tail, n - i, mean, std);
}

}  // namespace

const DynamicsRowTable* IRTRACK_ISA_FN(dynamics_rows_table)() {
  static const DynamicsRowTable table{&gray_from_bgr8, &gray_from_u16, &abs_diff2, &normalize_u8,
                                      &fd_normalize3};
  return &table;
}

}  // namespace irtrack

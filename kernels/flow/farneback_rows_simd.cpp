// Farneback row kernels with xsimd, compiled once per ISA (IRTRACK_ARCH). Each vector lane is
// one pixel and runs the scalar reference's operations in the same order (plain mul/add,
// IEEE division), so every ISA reproduces the reference bit for bit; tails call the scalar
// definitions directly.
#include <algorithm>
#include <cstdint>
#include <type_traits>

#include <xsimd/xsimd.hpp>

#include "kernels/common/simd_convert.h"
#include "kernels/common/simd_transpose.h"
#include "kernels/flow/farneback_rows.h"

namespace irtrack {
namespace {

namespace fs = farneback_scalar;
using Arch = IRTRACK_ARCH;
using fv = xsimd::batch<float, Arch>;
using iv = xsimd::batch<int32_t, Arch>;
constexpr int kL = static_cast<int>(fv::size);

inline fv ld(const float* p) { return fv::load_unaligned(p); }

void sym_vertical(const float* const* rows, const float* k, int r, float* out, int n) {
  int x = 0;
  for (; x + kL <= n; x += kL) {
    fv s = ld(rows[r] + x) * fv(k[0]);
    for (int i = 1; i <= r; ++i) s = s + (ld(rows[r - i] + x) + ld(rows[r + i] + x)) * fv(k[i]);
    s.store_unaligned(out + x);
  }
  fs::sym_vertical(rows, k, r, out, x, n);
}

void sym_horizontal(const float* e, const float* k, int r, float* out, int n) {
  int x = 0;
  for (; x + kL <= n; x += kL) {
    fv s = ld(e + x) * fv(k[0]);
    for (int i = 1; i <= r; ++i) s = s + (ld(e + x - i) + ld(e + x + i)) * fv(k[i]);
    s.store_unaligned(out + x);
  }
  fs::sym_horizontal(e, k, r, out, x, n);
}

// PN > 0 is pn known at compile time (the flow's poly_n 5 and 7): the taps unrolled with their
// row pointers and coefficient vectors made once per call. PN = 0: any pn.
template <int PN>
void poly_vertical_taps(const float* const* rows, const float* g, const float* xg, const float* xxg, int pn,
                        float* t0, float* t1, float* t2, int n) {
  constexpr int kSlots = PN > 0 ? PN + 1 : 1;
  fv g_v[kSlots], xg_v[kSlots], xxg_v[kSlots];
  const float* up_rows[kSlots];
  const float* down_rows[kSlots];
  for (int k = 1; k < kSlots; ++k) {
    g_v[k] = fv(g[k]);
    xg_v[k] = fv(xg[k]);
    xxg_v[k] = fv(xxg[k]);
    up_rows[k] = rows[pn - k];
    down_rows[k] = rows[pn + k];
  }
  const int taps = PN > 0 ? PN : pn;
  int x = 0;
  for (; x + kL <= n; x += kL) {
    fv a = ld(rows[pn] + x) * fv(g[0]), b(0.0f), c(0.0f);
#pragma GCC unroll 8
    for (int k = 1; k <= (PN > 0 ? PN : taps); ++k) {
      const fv up = ld((PN > 0 ? up_rows[k] : rows[pn - k]) + x), down = ld((PN > 0 ? down_rows[k] : rows[pn + k]) + x);
      const fv p = up + down;
      a = a + (PN > 0 ? g_v[k] : fv(g[k])) * p;
      b = b + (PN > 0 ? xg_v[k] : fv(xg[k])) * (down - up);
      c = c + (PN > 0 ? xxg_v[k] : fv(xxg[k])) * p;
    }
    a.store_unaligned(t0 + x);
    b.store_unaligned(t1 + x);
    c.store_unaligned(t2 + x);
  }
  fs::poly_vertical(rows, g, xg, xxg, pn, t0, t1, t2, x, n);
}

void poly_vertical(const float* const* rows, const float* g, const float* xg, const float* xxg, int pn,
                   float* t0, float* t1, float* t2, int n) {
  if (pn == 5) poly_vertical_taps<5>(rows, g, xg, xxg, pn, t0, t1, t2, n);
  else if (pn == 7) poly_vertical_taps<7>(rows, g, xg, xxg, pn, t0, t1, t2, n);
  else poly_vertical_taps<0>(rows, g, xg, xxg, pn, t0, t1, t2, n);
}

// poly_horizontal's vector loop for one vector of doubles (kD pixels), the float work done on
// kD-lane float vectors F and widened with one conversion each: on AVX-512 (F = AVX2's
// 8 floats, D = 8 doubles) this saves the extract of every high half and the insert of every
// result, where the 16-lane split needed them. b1 and b4 accumulate products of two floats
// widened to double, which are exact (24 + 24 significant bits <= 53), so a fused
// multiply-add rounds them once, as the reference's multiply then add does: the same bits.
// PN > 0 is pn known at compile time (the flow's poly_n 5 and 7): the taps unrolled and their
// coefficient vectors made once per call, not once per vector (their broadcasts and
// float-to-double conversions were about 6 of each tap's 35 instructions, perf annotate).
// PN = 0: any pn.
template <class FA, class DA, int PN>
int poly_horizontal_narrow(const float* t0, const float* t1, const float* t2, const float* g, const float* xg,
                           const float* xxg, int pn, const double ig[4], float* const out[5], int n) {
  using F = xsimd::batch<float, FA>;
  using D = xsimd::batch<double, DA>;
  constexpr int kD = static_cast<int>(D::size);
  static_assert(static_cast<int>(F::size) == kD, "one float lane per double lane");
  const auto wide = [](const F& f) -> D { return simd::widen_to_double<FA, DA>(f); };
  const F g0(g[0]);
  const D ig11(ig[0]), ig03(ig[1]), ig33(ig[2]), ig55(ig[3]);
  // Tap k's coefficients: made here for PN > 0, else at each use.
  constexpr int kSlots = PN > 0 ? PN + 1 : 1;
  F gk_v[kSlots], xgk_v[kSlots];
  D gkd_v[kSlots], xxgkd_v[kSlots];
  for (int k = 1; k < kSlots; ++k) {
    gk_v[k] = F(g[k]);
    xgk_v[k] = F(xg[k]);
    gkd_v[k] = D(static_cast<double>(g[k]));
    xxgkd_v[k] = D(static_cast<double>(xxg[k]));
  }
  const int taps = PN > 0 ? PN : pn;
  int x = 0;
  for (; x + kD <= n; x += kD) {
    D b1 = wide(F::load_unaligned(t0 + x) * g0), b3 = wide(F::load_unaligned(t1 + x) * g0);
    D b5 = wide(F::load_unaligned(t2 + x) * g0);
    D b2(0.0), b4(0.0), b6(0.0);
#pragma GCC unroll 8
    for (int k = 1; k <= (PN > 0 ? PN : taps); ++k) {
      const F gk = PN > 0 ? gk_v[k] : F(g[k]), xgk = PN > 0 ? xgk_v[k] : F(xg[k]);
      const D gkd = PN > 0 ? gkd_v[k] : D(static_cast<double>(g[k]));
      const D xxgkd = PN > 0 ? xxgkd_v[k] : D(static_cast<double>(xxg[k]));
      const F a0p = F::load_unaligned(t0 + x + k), a0m = F::load_unaligned(t0 + x - k);
      const D tg = wide(a0p + a0m);
      b1 = xsimd::fma(tg, gkd, b1);
      b4 = xsimd::fma(tg, xxgkd, b4);
      b2 = b2 + wide((a0p - a0m) * xgk);
      const F a1p = F::load_unaligned(t1 + x + k), a1m = F::load_unaligned(t1 + x - k);
      b3 = b3 + wide((a1p + a1m) * gk);
      b6 = b6 + wide((a1p - a1m) * xgk);
      b5 = b5 + wide((F::load_unaligned(t2 + x + k) + F::load_unaligned(t2 + x - k)) * gk);
    }
    simd::narrow_to_float<FA, DA>(b3 * ig11).store_unaligned(out[0] + x);
    simd::narrow_to_float<FA, DA>(b2 * ig11).store_unaligned(out[1] + x);
    simd::narrow_to_float<FA, DA>(b1 * ig03 + b5 * ig33).store_unaligned(out[2] + x);
    simd::narrow_to_float<FA, DA>(b1 * ig03 + b4 * ig33).store_unaligned(out[3] + x);
    simd::narrow_to_float<FA, DA>(b6 * ig55).store_unaligned(out[4] + x);
  }
  return x;
}

// A = Arch (a template so that only the narrow variant of an architecture that has one is made).
template <class A>
void poly_horizontal_for(const float* t0, const float* t1, const float* t2, const float* g, const float* xg,
                         const float* xxg, int pn, const double ig[4], float* const out[5], int n) {
  if constexpr (simd::HasNarrowFloat<A>::value) {
    using FA = typename simd::HasNarrowFloat<A>::arch;
    const int x = pn == 5   ? poly_horizontal_narrow<FA, A, 5>(t0, t1, t2, g, xg, xxg, pn, ig, out, n)
                  : pn == 7 ? poly_horizontal_narrow<FA, A, 7>(t0, t1, t2, g, xg, xxg, pn, ig, out, n)
                            : poly_horizontal_narrow<FA, A, 0>(t0, t1, t2, g, xg, xxg, pn, ig, out, n);
    fs::poly_horizontal(t0, t1, t2, g, xg, xxg, pn, ig, out, x, n);
    return;
  }
  using dv = xsimd::batch<double, Arch>;
  int x = 0;
  const fv g0(g[0]);
  // Float work as in the reference, widened to two double halves before each accumulation
  // (b1 and b4 with a fused multiply-add: see poly_horizontal_narrow).
  auto split = [](const fv& f, dv* lo, dv* hi) { simd::to_double_halves<Arch>(f, lo, hi); };
  for (; x + kL <= n; x += kL) {
    dv b1l, b1h, b3l, b3h, b5l, b5h, lo, hi;
    split(ld(t0 + x) * g0, &b1l, &b1h);
    split(ld(t1 + x) * g0, &b3l, &b3h);
    split(ld(t2 + x) * g0, &b5l, &b5h);
    dv b2l(0.0), b2h(0.0), b4l(0.0), b4h(0.0), b6l(0.0), b6h(0.0);
    for (int k = 1; k <= pn; ++k) {
      const fv gk(g[k]), xgk(xg[k]);
      const dv gkd(static_cast<double>(g[k])), xxgkd(static_cast<double>(xxg[k]));
      const fv a0p = ld(t0 + x + k), a0m = ld(t0 + x - k);
      dv tgl, tgh;
      split(a0p + a0m, &tgl, &tgh);
      b1l = xsimd::fma(tgl, gkd, b1l);
      b1h = xsimd::fma(tgh, gkd, b1h);
      b4l = xsimd::fma(tgl, xxgkd, b4l);
      b4h = xsimd::fma(tgh, xxgkd, b4h);
      split((a0p - a0m) * xgk, &lo, &hi);
      b2l = b2l + lo;
      b2h = b2h + hi;
      const fv a1p = ld(t1 + x + k), a1m = ld(t1 + x - k);
      split((a1p + a1m) * gk, &lo, &hi);
      b3l = b3l + lo;
      b3h = b3h + hi;
      split((a1p - a1m) * xgk, &lo, &hi);
      b6l = b6l + lo;
      b6h = b6h + hi;
      split((ld(t2 + x + k) + ld(t2 + x - k)) * gk, &lo, &hi);
      b5l = b5l + lo;
      b5h = b5h + hi;
    }
    const dv ig11(ig[0]), ig03(ig[1]), ig33(ig[2]), ig55(ig[3]);
    simd::from_double_halves<Arch>(b3l * ig11, b3h * ig11).store_unaligned(out[0] + x);
    simd::from_double_halves<Arch>(b2l * ig11, b2h * ig11).store_unaligned(out[1] + x);
    simd::from_double_halves<Arch>(b1l * ig03 + b5l * ig33, b1h * ig03 + b5h * ig33).store_unaligned(out[2] + x);
    simd::from_double_halves<Arch>(b1l * ig03 + b4l * ig33, b1h * ig03 + b4h * ig33).store_unaligned(out[3] + x);
    simd::from_double_halves<Arch>(b6l * ig55, b6h * ig55).store_unaligned(out[4] + x);
  }
  fs::poly_horizontal(t0, t1, t2, g, xg, xxg, pn, ig, out, x, n);
}

void poly_horizontal(const float* t0, const float* t1, const float* t2, const float* g, const float* xg,
                     const float* xxg, int pn, const double ig[4], float* const out[5], int n) {
  poly_horizontal_for<Arch>(t0, t1, t2, g, xg, xxg, pn, ig, out, n);
}

// True when every lane of the integer offsets `o` lies in {c-1, c} or in {c, c+1}.
inline bool spans_at_most_one(const fv& o, float c) {
  const bool below = xsimd::any(o < fv(c)), above = xsimd::any(o > fv(c));
  return !(below && above) && xsimd::all(xsimd::abs(o - fv(c)) <= fv(1.0f));
}

// Bilinear weights of one vector of samples (a00 a01 / a10 a11 of the scalar code).
struct TapWeights {
  fv a00, a01, a10, a11;
};

// One plane's sample from the 2x2 taps at ra (row) and ra + stride, the same for every lane.
inline fv taps_2x2(const float* ra, ptrdiff_t stride, const TapWeights& t) {
  const float* rb = ra + stride;
  return t.a00 * ld(ra) + t.a01 * ld(ra + 1) + t.a10 * ld(rb) + t.a11 * ld(rb + 1);
}

// One plane's sample from a 3x3 block of columns c[row][col]: each lane's 2x2 taps start one
// column right where sx is set and one row down where sy is set.
inline fv pick_taps(const fv (&c)[3][3], const xsimd::batch_bool<float, Arch>& sx,
                    const xsimd::batch_bool<float, Arch>& sy, const TapWeights& t) {
  const fv ta0 = xsimd::select(sx, c[0][1], c[0][0]), ta1 = xsimd::select(sx, c[0][2], c[0][1]);
  const fv tb0 = xsimd::select(sx, c[1][1], c[1][0]), tb1 = xsimd::select(sx, c[1][2], c[1][1]);
  const fv tc0 = xsimd::select(sx, c[2][1], c[2][0]), tc1 = xsimd::select(sx, c[2][2], c[2][1]);
  const fv v00 = xsimd::select(sy, tb0, ta0), v01 = xsimd::select(sy, tb1, ta1);
  const fv v10 = xsimd::select(sy, tc0, tb0), v11 = xsimd::select(sy, tc1, tb1);
  return t.a00 * v00 + t.a01 * v01 + t.a10 * v10 + t.a11 * v11;
}

// The 3x3 block at ra (rows ra, +stride and, with three_rows, +2 stride; with two rows no lane
// has sy set and the third row is never picked).
inline fv taps_3x3(const float* ra, ptrdiff_t stride, const xsimd::batch_bool<float, Arch>& sx,
                   const xsimd::batch_bool<float, Arch>& sy, bool three_rows, const TapWeights& t) {
  fv c[3][3];
  for (int k = 0; k < (three_rows ? 3 : 2); ++k) {
    const float* row = ra + k * stride;
    c[k][0] = ld(row);
    c[k][1] = ld(row + 1);
    c[k][2] = ld(row + 2);
  }
  if (!three_rows)
    for (int i = 0; i < 3; ++i) c[2][i] = c[1][i];
  return pick_taps(c, sx, sy, t);
}

// taps_3x3 (all three rows) for ra one float before a 64-byte boundary, on AVX-512: each
// row's columns -1, 0, +1 from three aligned loads and two lane joins instead of two loads
// split across cache lines (9 % faster on real frames' flow in a throwaway harness). Same values.
inline fv taps_3x3_aligned(const float* ra, ptrdiff_t stride, const xsimd::batch_bool<float, Arch>& sx,
                           const xsimd::batch_bool<float, Arch>& sy, const TapWeights& t) {
  // pick_taps' selects on named values: with the 3x3 block in an array GCC kept it on the
  // stack here and selected from the spills (3-6 % slower in bench_farneback_rows'
  // update_matrices/small/avx512, alternating rounds on both CPUs). taps_3x3 keeps the array:
  // the same rewrite there made SSE4.2 7 % slower and AVX2 no faster.
  const auto row_taps = [&](int k, fv* left, fv* right) {
    const float* row = ra + 1 + k * stride;
    const fv before = fv::load_aligned(row - kL), here = fv::load_aligned(row), after = fv::load_aligned(row + kL);
    *left = xsimd::select(sx, here, simd::join_lanes<kL - 1, Arch>(before, here));
    *right = xsimd::select(sx, simd::join_lanes<1, Arch>(here, after), here);
  };
  fv l0, r0, l1, r1, l2, r2;
  row_taps(0, &l0, &r0);
  row_taps(1, &l1, &r1);
  row_taps(2, &l2, &r2);
  const fv v00 = xsimd::select(sy, l1, l0), v01 = xsimd::select(sy, r1, r0);
  const fv v10 = xsimd::select(sy, l2, l1), v11 = xsimd::select(sy, r2, r1);
  return t.a00 * v00 + t.a01 * v01 + t.a10 * v10 + t.a11 * v11;
}

void update_matrices(const FlowMatricesRow& a) {
  const int w = a.width;
  // Attenuation: one value per row away from the side borders; per lane (from the scalar
  // border_scale) in the vectors that overlap the 5-pixel side borders.
  const float row_scale = fs::border_scale(std::min(fs::kBorder, w - 1), a.y, w, a.height);
  alignas(64) float lane_scale[kL];
  alignas(64) int32_t lane_idx[kL];
  for (int i = 0; i < kL; ++i) lane_idx[i] = i;
  const iv lanes = iv::load_aligned(lane_idx);
  const iv wm1(w - 1), hm1(a.height - 1), zero(0), stride(static_cast<int32_t>(a.r1_stride));
  const fv one(1.0f), half(0.5f), quarter(0.25f), fzero(0.0f), fy_row(static_cast<float>(a.y));
  const fv fwm1(static_cast<float>(w - 1)), fhm1(static_cast<float>(a.height - 1));
  const bool rows_inside = a.y >= 1 && a.y + 2 <= a.height;  // rows y-1 .. y+1 exist
  // The planes the contiguous taps read (the thread's own copy of its columns when given) and
  // the columns they may read: one beyond the image on either side (the neighbouring row or
  // the plane's padding, for lanes whose taps are then discarded), inside a copy.
  const bool local = a.r1_local[0] != nullptr;
  const float* const* r1 = local ? a.r1_local : a.r1;
  const ptrdiff_t r1_stride = local ? a.r1_local_stride : a.r1_stride;
  const int tap_min = local && a.local_x0 > 0 ? a.local_x0 : -1;
  const int tap_end = local && a.local_x1 < w ? a.local_x1 : w + 1;
  // Every row of those planes on a 64-byte boundary (widths a multiple of 16) and the vectors'
  // columns too: AVX-512's aligned taps.
  bool aligned_rows = std::is_same<Arch, xsimd::avx512bw>::value && r1_stride % kL == 0 && a.x_begin % kL == 0 &&
                      (!local || a.local_x0 % kL == 0);
  for (int p = 0; p < 5; ++p) aligned_rows = aligned_rows && reinterpret_cast<uintptr_t>(r1[p] + (local ? a.local_x0 : 0)) % 64 == 0;
  constexpr int kAhead = 8 * kL;
  const float* r1_next[5] = {nullptr, nullptr, nullptr, nullptr, nullptr};  // R1's row y + 1
  if (a.y + 1 < a.height)
    for (int p = 0; p < 5; ++p) r1_next[p] = r1[p] + (static_cast<ptrdiff_t>(a.y) + 1) * r1_stride;
  int x = a.x_begin;
  for (; x + kL <= a.x_end; x += kL) {
    fv scale(row_scale);
    if (x < fs::kBorder || x + kL > w - fs::kBorder) {
      for (int i = 0; i < kL; ++i) lane_scale[i] = fs::border_scale(x + i, a.y, w, a.height);
      scale = fv::load_aligned(lane_scale);
    }
    const fv dx = ld(a.u + x), dy = ld(a.v + x);
    fv fx = xsimd::batch_cast<float>(lanes + iv(x)) + dx, fy = fy_row + dy;
    const fv flx = xsimd::floor(fx), fly = xsimd::floor(fy);
    const iv x1 = xsimd::batch_cast<int32_t>(flx), y1 = xsimd::batch_cast<int32_t>(fly);
    fx = fx - xsimd::batch_cast<float>(x1);
    fy = fy - xsimd::batch_cast<float>(y1);
    const auto inside = (flx >= fzero) && (flx < fwm1) && (fly >= fzero) && (fly < fhm1);
    const TapWeights wt{(one - fx) * (one - fy), fx * (one - fy), (one - fx) * fy, fx * fy};
    fv r[5];
    // Integer displacements of the lanes' taps from their own pixel, (floor(x + dx) - x,
    // floor(y + dy) - y):
    //  * all in {-1, 0} on both axes (flow within a pixel, as on real frames once it is small:
    //    most vectors) — the taps lie in rows y-1 .. y+1 and columns x-1 .. x+kL, known without
    //    any scalar work: the 3x3 block picked per lane by selects (from aligned loads where
    //    R1's rows are aligned, on AVX-512), else four contiguous loads per plane when every
    //    lane has the same displacement;
    //  * otherwise relative to lane 0's (c): all equal (smooth flow) — four contiguous loads;
    //    spanning at most 1 px per axis (every lane in {c-1, c} or {c, c+1}) — the 3x3 block
    //    around c; else gathered.
    // The first case is tested first and without branches on lane 0's side of the floor: with
    // flow near 0 that side is a coin flip, and each branch on it was mispredicted half the
    // time (2.6 -> 1.9 ns per pixel on one real frame pair's flow in a throwaway harness).
    // Every path reads the same four values per lane as the scalar code. Lanes outside the
    // image discard their taps (the selects below), so the contiguous paths only need their
    // block of loads to stay within rows [0, h) and columns [-1, w] (a column past a row's end
    // is the neighbouring row or the plane's padding). Tested in float: the offsets may be huge.
    const fv ox = flx - xsimd::batch_cast<float>(lanes + iv(x)), oy = fly - fy_row;
    const auto near = (ox >= fv(-1.0f)) && (ox <= fzero) && (oy >= fv(-1.0f)) && (oy <= fzero);
    // The block's taps use columns x - 1 .. x + kL (its loads may reach further, into memory
    // that is readable and then discarded). Always true on the whole plane.
    const bool near_fits = x - 1 >= tap_min && x + kL + 1 <= tap_end;
    if (rows_inside && near_fits && xsimd::all(near)) {
      const auto sx = ox == fzero, sy = oy == fzero;  // lane takes column x / row y (not x-1 / y-1)
      const ptrdiff_t base = (static_cast<ptrdiff_t>(a.y) - 1) * r1_stride + x - 1;
      // With aligned rows every such vector takes the 3x3 block: the test for vectors whose
      // lanes share one displacement (four loads per plane) was mispredicted on real frames'
      // mix more often than the loads it saved cost (12 % slower on one real frame pair's flow in
      // a throwaway harness; within the noise in bench_frame_dynamics).
      if (aligned_rows) {
        for (int p = 0; p < 5; ++p) r[p] = taps_3x3_aligned(r1[p] + base, r1_stride, sx, sy, wt);
      } else if ((xsimd::all(sx) | xsimd::none(sx)) & (xsimd::all(sy) | xsimd::none(sy))) {  // one test
        const ptrdiff_t o = base + (xsimd::any(sy) ? r1_stride : 0) + (xsimd::any(sx) ? 1 : 0);
        for (int p = 0; p < 5; ++p) r[p] = taps_2x2(r1[p] + o, r1_stride, wt);
      } else {
        // Three rows even where every lane takes the same two: a branch on it cost more than
        // the row it saves.
        for (int p = 0; p < 5; ++p) r[p] = taps_3x3(r1[p] + base, r1_stride, sx, sy, true, wt);
      }
    } else if (xsimd::none(inside)) {
      for (int p = 0; p < 5; ++p) r[p] = fzero;
    } else {
      const float cx = ox.get(0), cy = oy.get(0);
      const auto block_fits = [&](float top, int rows, float left, int cols) {
        const float t = static_cast<float>(a.y) + top, l = static_cast<float>(x) + left;
        return t >= 0.0f && t + static_cast<float>(rows) <= static_cast<float>(a.height) &&
               l >= static_cast<float>(tap_min) && l + static_cast<float>(cols) <= static_cast<float>(tap_end);
      };
      if (xsimd::all((ox == fv(cx)) && (oy == fv(cy))) && block_fits(cy, 2, cx, kL + 1)) {
        const ptrdiff_t base = (static_cast<ptrdiff_t>(a.y) + static_cast<ptrdiff_t>(cy)) * r1_stride + x +
                               static_cast<ptrdiff_t>(cx);
        for (int p = 0; p < 5; ++p) r[p] = taps_2x2(r1[p] + base, r1_stride, wt);
      } else if (spans_at_most_one(ox, cx) && spans_at_most_one(oy, cy) &&
                 block_fits(xsimd::any(oy < fv(cy)) ? cy - 1.0f : cy, xsimd::any(oy != fv(cy)) ? 3 : 2,
                            xsimd::any(ox < fv(cx)) ? cx - 1.0f : cx, kL + 2)) {
        const float min_x = xsimd::any(ox < fv(cx)) ? cx - 1.0f : cx;
        const float min_y = xsimd::any(oy < fv(cy)) ? cy - 1.0f : cy;
        const auto sx = ox > fv(min_x);          // lane takes column +1
        const auto sy = oy > fv(min_y);          // lane takes row +1
        const bool three_rows = xsimd::any(sy);  // some lane at min_y (lane 0 or below it), some at +1
        const ptrdiff_t base = (static_cast<ptrdiff_t>(a.y) + static_cast<ptrdiff_t>(min_y)) * r1_stride + x +
                               static_cast<ptrdiff_t>(min_x);
        for (int p = 0; p < 5; ++p) r[p] = taps_3x3(r1[p] + base, r1_stride, sx, sy, three_rows, wt);
      } else {
        // The inside test on the ints picks a safe gather index; out-of-range floors saturate
        // to INT_MIN in the conversion, so it agrees with the test on the floats.
        const auto inside_i = (x1 >= zero) && (x1 < wm1) && (y1 >= zero) && (y1 < hm1);
        const iv o = xsimd::select(inside_i, y1 * stride + x1, zero);
        for (int p = 0; p < 5; ++p) {
          const float* b = a.r1[p];
          const fv v00 = simd::gather_f32<Arch>(b, o), v01 = simd::gather_f32<Arch>(b + 1, o);
          const fv v10 = simd::gather_f32<Arch>(b + a.r1_stride, o);
          const fv v11 = simd::gather_f32<Arch>(b + a.r1_stride + 1, o);
          r[p] = wt.a00 * v00 + wt.a01 * v01 + wt.a10 * v10 + wt.a11 * v11;
        }
      }
    }
    // R0's row and R1's next row 8 vectors ahead: with the flow, the ring and the other planes
    // these are a dozen streams, more than the hardware prefetcher keeps up with (the 1-thread
    // pair ~2-3 % faster over alternating rounds of the two builds, tools/scripts/ab_bench.sh;
    // 16 vectors ahead, or this row's flow too, measured no better). The next row's flow a
    // whole row ahead did, in some minutes (FlowMatricesRow::u_next; docs/performance-log.md,
    // twentieth session).
    if (a.u_next != nullptr) {
      __builtin_prefetch(a.u_next + x, 0, 2);
      __builtin_prefetch(a.v_next + x, 0, 2);
    }
    if (x + kAhead < a.x_end)
      for (int p = 0; p < 5; ++p) {
        __builtin_prefetch(a.r0[p] + x + kAhead);
        if (r1_next[p] != nullptr) __builtin_prefetch(r1_next[p] + x + kAhead);
      }
    const fv q2 = ld(a.r0[2] + x), q3 = ld(a.r0[3] + x), q4 = ld(a.r0[4] + x);
    fv r2 = xsimd::select(inside, r[0], fzero);
    fv r3 = xsimd::select(inside, r[1], fzero);
    fv r4 = xsimd::select(inside, (q2 + r[2]) * half, q2);
    fv r5 = xsimd::select(inside, (q3 + r[3]) * half, q3);
    fv r6 = xsimd::select(inside, (q4 + r[4]) * quarter, q4 * half);
    r2 = (ld(a.r0[0] + x) - r2) * half;
    r3 = (ld(a.r0[1] + x) - r3) * half;
    r2 = r2 + (r4 * dy + r6 * dx);
    r3 = r3 + (r6 * dy + r5 * dx);
    r2 = r2 * scale;
    r3 = r3 * scale;
    r4 = r4 * scale;
    r5 = r5 * scale;
    r6 = r6 * scale;
    (r4 * r4 + r6 * r6).store_unaligned(a.m[0] + x);
    ((r4 + r5) * r6).store_unaligned(a.m[1] + x);
    (r5 * r5 + r6 * r6).store_unaligned(a.m[2] + x);
    (r4 * r2 + r6 * r3).store_unaligned(a.m[3] + x);
    (r6 * r2 + r5 * r3).store_unaligned(a.m[4] + x);
  }
  fs::update_matrices(a, x, a.x_end);
}

void box_vertical(const float* const* rows, int m, float* const out[5], int n) {
  const int taps = 2 * m + 1;
  int x = 0;
  for (; x + kL <= n; x += kL)
    for (int p = 0; p < 5; ++p) {
      const float* const* r = rows + p * taps;
      fv s = ld(r[0] + x);
      for (int j = 1; j < taps; ++j) s = s + ld(r[j] + x);
      s.store_unaligned(out[p] + x);
    }
  fs::box_vertical(rows, m, out, x, n);
}

void box_slide(float* const vsum[5], const float* const add[5], const float* const sub[5], int n) {
  int x = 0;
  for (; x + kL <= n; x += kL)
    for (int p = 0; p < 5; ++p)
      (ld(vsum[p] + x) + (ld(add[p] + x) - ld(sub[p] + x))).store_unaligned(vsum[p] + x);
  fs::box_slide(vsum, add, sub, x, n);
}

inline fv window_sum(const float* e, const float* k, int m, int x) {
  if (k == nullptr) {
    fv s = ld(e + x - m);
    for (int j = -m + 1; j <= m; ++j) s = s + ld(e + x + j);
    return s;
  }
  fv s = ld(e + x) * fv(k[0]);
  for (int i = 1; i <= m; ++i) s = s + (ld(e + x - i) + ld(e + x + i)) * fv(k[i]);
  return s;
}

void window_solve(const float* const e[5], const float* k, int m, float scale, float* u, float* v, int n) {
  const fv vs(scale), reg(1e-3f), one(1.0f);
  int x = 0;
  for (; x + kL <= n; x += kL) {
    const fv g11 = window_sum(e[0], k, m, x) * vs, g12 = window_sum(e[1], k, m, x) * vs,
             g22 = window_sum(e[2], k, m, x) * vs, h1 = window_sum(e[3], k, m, x) * vs,
             h2 = window_sum(e[4], k, m, x) * vs;
    const fv idet = simd::div_exact<Arch>(one, g11 * g22 - g12 * g12 + reg);
    ((g11 * h2 - g12 * h1) * idet).store_unaligned(u + x);
    ((g22 * h1 - g12 * h2) * idet).store_unaligned(v + x);
  }
  fs::window_solve(e, k, m, scale, u, v, x, n);
}

void vsum_init_f64(double* const vsum[5], const float* const* rows, int m, int n) {
  using dv = xsimd::batch<double, Arch>;
  const fv k(static_cast<float>(m + 2));
  int x = 0;
  for (; x + kL <= n; x += kL)
    for (int p = 0; p < 5; ++p) {
      const float* const* r = rows + p * m;
      dv lo, hi, a, b;
      simd::to_double_halves<Arch>(ld(r[0] + x) * k, &lo, &hi);
      for (int j = 1; j < m; ++j) {
        simd::to_double_halves<Arch>(ld(r[j] + x), &a, &b);
        lo = lo + a;
        hi = hi + b;
      }
      lo.store_unaligned(vsum[p] + x);
      hi.store_unaligned(vsum[p] + x + kL / 2);
    }
  fs::vsum_init_f64(vsum, rows, m, x, n);
}

// box_rows_f64 for one group of kD rows, one row per float64 lane. Columns are made kL at a
// time: each plane's vertical sums slide down the kD rows (vectors along x, as
// vsum_slide_f64), and the kD x kD tiles of the kD rows' sums are transposed into columns (one
// vector per column, lane j = row j) in a ring of box_ring_columns(m) columns, a few KB that
// stay in L1. The running sums and the solve follow one column behind another on those
// vectors, each lane doing box_hsum_f64 / solve_f64's operations in their order, and every kL
// solved columns are transposed back into the rows.
void box_rows_lanes(double* const vsum[5], const float* const* add, const float* const* sub, int rows, int first,
                    int m, double scale, float* const* u, float* const* v, int n, const BoxSpan& span,
                    double* scratch) {
  using dv = xsimd::batch<double, Arch>;
  constexpr int kD = static_cast<int>(dv::size);
  const int ring = box_ring_columns(m), wrap = ring - 1;
  double* col[5];
  for (int p = 0; p < 5; ++p) col[p] = scratch + static_cast<ptrdiff_t>(p) * ring * kD;
  double* ucol = scratch + static_cast<ptrdiff_t>(5) * ring * kD;  // kL solved columns
  double* vcol = ucol + static_cast<ptrdiff_t>(kL) * kD;
  const auto slot = [&](int p, int x) { return col[p] + static_cast<ptrdiff_t>(x & wrap) * kD; };
  int lo, hi;
  box_slid_columns(n, m, span.x0, span.x1, &lo, &hi);
  int made = lo;  // columns [lo, made) are in the ring (the newest `ring` of them)
  const auto make_columns = [&]() {
    const int x0 = made;
    if (x0 + kL <= hi) {
      for (int p = 0; p < 5; ++p) {
        const float* const* ap = add + p * rows + first;
        const float* const* sp = sub + p * rows + first;
        dv lo_sum = dv::load_unaligned(vsum[p] + x0), hi_sum = dv::load_unaligned(vsum[p] + x0 + kD);
        dv tl[kD], th[kD];
        for (int j = 0; j < kD; ++j) {
          // 2 kD rows per plane advance together here: too many streams for the hardware
          // prefetcher.
          __builtin_prefetch(ap[j] + x0 + 4 * kL);
          __builtin_prefetch(sp[j] + x0 + 4 * kL);
          dv a, b;
          simd::to_double_halves<Arch>(ld(ap[j] + x0) - ld(sp[j] + x0), &a, &b);
          lo_sum = lo_sum + a;
          hi_sum = hi_sum + b;
          tl[j] = lo_sum;
          th[j] = hi_sum;
        }
        lo_sum.store_unaligned(vsum[p] + x0);
        hi_sum.store_unaligned(vsum[p] + x0 + kD);
        simd::transpose_square<Arch>(tl);
        simd::transpose_square<Arch>(th);
        for (int i = 0; i < kD; ++i) {
          tl[i].store_unaligned(slot(p, x0 + i));
          th[i].store_unaligned(slot(p, x0 + kD + i));
        }
      }
      made = x0 + kL;
      return;
    }
    for (int p = 0; p < 5; ++p)  // the last columns of a row, one at a time
      for (int x = x0; x < hi; ++x) {
        double s = vsum[p][x];
        for (int j = 0; j < kD; ++j) {
          s = s + static_cast<double>(add[p * rows + first + j][x] - sub[p * rows + first + j][x]);
          slot(p, x)[j] = s;
        }
        vsum[p][x] = s;
      }
    made = hi;
  };
  // Column x of plane p, x in [x0 - (m + 1), x1 + m): replicated beyond the row's ends.
  const auto at = [&](int p, int x) {
    const int c = std::min(std::max(x, 0), n - 1);
    while (made <= c) make_columns();
    return dv::load_unaligned(slot(p, c));
  };
  const auto flush = [&](int x0, int count) {  // solved columns [x0, x0 + count) into the rows
    for (int pl = 0; pl < 2; ++pl) {
      const double* fc = pl == 0 ? ucol : vcol;
      float* const* out = pl == 0 ? u + first : v + first;
      if (count == kL) {
        dv lo_half[kD], hi_half[kD];
        for (int i = 0; i < kD; ++i) {
          lo_half[i] = dv::load_unaligned(fc + static_cast<ptrdiff_t>(i) * kD);
          hi_half[i] = dv::load_unaligned(fc + static_cast<ptrdiff_t>(kD + i) * kD);
        }
        simd::transpose_square<Arch>(lo_half);
        simd::transpose_square<Arch>(hi_half);
        for (int j = 0; j < kD; ++j)
          simd::from_double_halves<Arch>(lo_half[j], hi_half[j]).store_unaligned(out[j] + x0);
        continue;
      }
      for (int i = 0; i < count; ++i)
        for (int j = 0; j < kD; ++j) out[j][x0 + i] = static_cast<float>(fc[static_cast<ptrdiff_t>(i) * kD + j]);
    }
  };
  dv run[5];
  if (span.x0 == 0) {
    const dv taps0(static_cast<double>(m + 2));
    for (int p = 0; p < 5; ++p) {
      run[p] = at(p, 0) * taps0;
      for (int x = 1; x < m; ++x) run[p] = run[p] + at(p, x);
    }
  } else {
    for (int p = 0; p < 5; ++p) run[p] = dv::load_unaligned(span.run + p * kBoxSolveRows + first);
  }
  const dv s(scale), reg(1e-3), one(1.0);
  const auto solve = [&](int i) {  // the running sums' flow into solved column i
    const dv g11 = run[0] * s, g12 = run[1] * s, g22 = run[2] * s, h1 = run[3] * s, h2 = run[4] * s;
    const dv idet = one / (g11 * g22 - g12 * g12 + reg);
    ((g11 * h2 - g12 * h1) * idet).store_unaligned(ucol + static_cast<ptrdiff_t>(i) * kD);
    ((g22 * h1 - g12 * h2) * idet).store_unaligned(vcol + static_cast<ptrdiff_t>(i) * kD);
  };
  // Blocks of kL columns; the columns a block reads are made first, so blocks away from the
  // row's ends read the ring directly (no clamping, no check per load: 17 % faster).
  for (int xb = span.x0; xb < span.x1; xb += kL) {
    const int xe = std::min(span.x1, xb + kL);
    while (made < std::min(hi, xe + m)) make_columns();
    if (xb >= m + 1 && xe + m <= n) {
      for (int x = xb; x < xe; ++x) {
        for (int p = 0; p < 5; ++p)
          run[p] = run[p] + (dv::load_unaligned(slot(p, x + m)) - dv::load_unaligned(slot(p, x - m - 1)));
        solve(x - xb);
      }
    } else {
      for (int x = xb; x < xe; ++x) {
        for (int p = 0; p < 5; ++p) run[p] = run[p] + (at(p, x + m) - at(p, x - m - 1));
        solve(x - xb);
      }
    }
    flush(xb, xe - xb);
  }
  while (made < hi) make_columns();  // every slid column (narrower vectors stop short of it)
  if (span.run != nullptr)
    for (int p = 0; p < 5; ++p) run[p].store_unaligned(span.run + p * kBoxSolveRows + first);
}

void box_rows_f64(double* const vsum[5], const float* const* add, const float* const* sub, int rows, int m,
                  double scale, float* const* u, float* const* v, int n, const BoxSpan& span, double* scratch) {
  constexpr int kD = static_cast<int>(xsimd::batch<double, Arch>::size);
  int first = 0;
  if constexpr (kD > 1) {
    for (; first + kD <= rows; first += kD)
      box_rows_lanes(vsum, add, sub, rows, first, m, scale, u, v, n, span, scratch);
  }
  if (first == rows) return;
  // Leftover rows, one at a time as the reference does them.
  const float* ra[5 * kBoxSolveRows];
  const float* rs[5 * kBoxSolveRows];
  const int left = rows - first;
  for (int p = 0; p < 5; ++p)
    for (int j = 0; j < left; ++j) {
      ra[p * left + j] = add[p * rows + first + j];
      rs[p * left + j] = sub[p * rows + first + j];
    }
  const BoxSpan rest{span.x0, span.x1, span.run == nullptr ? nullptr : span.run + first};
  fs::box_rows_f64(vsum, ra, rs, left, m, scale, u + first, v + first, n, rest, scratch);
}

void resample_row(const float* src, const int32_t* index, const float* frac, float* out, int n) {
  const fv one(1.0f), zero(0.0f);
  int x = 0;
  for (; x + kL <= n; x += kL) {
    const iv i = iv::load_unaligned(index + x);
    const fv f = ld(frac + x);
    // The taps are non-decreasing (linear_taps): the first and last lanes bound the window
    // (gather_pair_f32 checks every lane against it all the same).
    fv a, b;
    simd::gather_pair_f32<Arch>(src, i, i + iv(1), index[x], index[x + kL - 1] + 1, &a, &b);
    // The f == 0 lanes keep src[i] itself (a * 1 + b * 0 would turn -0 into +0).
    xsimd::select(f == zero, a, a * (one - f) + b * f).store_unaligned(out + x);
  }
  fs::resample_row(src, index, frac, out, x, n);
}

void blend_rows(const float* a, const float* b, float f, float s, float* out, int n) {
  const fv wa(1.0f - f), wb(f), vs(s);
  int x = 0;
  for (; x + kL <= n; x += kL) ((ld(a + x) * wa + ld(b + x) * wb) * vs).store_unaligned(out + x);
  fs::blend_rows(a, b, f, s, out, x, n);
}

void minmax(const float* src, int n, float* lo, float* hi) {
  int x = 0;
  if (n >= kL) {
    fv vlo = ld(src), vhi = vlo;
    for (x = kL; x + kL <= n; x += kL) {
      const fv v = ld(src + x);
      vlo = xsimd::min(vlo, v);
      vhi = xsimd::max(vhi, v);
    }
    alignas(64) float a[kL], b[kL];
    vlo.store_aligned(a);
    vhi.store_aligned(b);
    for (int i = 0; i < kL; ++i) {  // min/max are exact: any order gives the same result
      *lo = std::fmin(*lo, a[i]);
      *hi = std::fmax(*hi, b[i]);
    }
  }
  fs::minmax(src, x, n, lo, hi);
}

void scale_to_u8(const float* src, uint8_t* dst, int n, float a, float b) {
  const fv va(a), vb(b), zero(0.0f), top(255.0f);
  alignas(64) int32_t tmp[kL];
  int x = 0;
  for (; x + kL <= n; x += kL) {
    const fv f = xsimd::min(xsimd::max(ld(src + x) * va + vb, zero), top);
    xsimd::batch_cast<int32_t>(f).store_aligned(tmp);
    for (int i = 0; i < kL; ++i) dst[x + i] = static_cast<uint8_t>(tmp[i]);
  }
  fs::scale_to_u8(src, dst, x, n, a, b);
}

}  // namespace

const FarnebackRowTable* IRTRACK_ISA_FN(farneback_rows_table)() {
  static const FarnebackRowTable table{&sym_vertical,    &sym_horizontal, &poly_vertical, &poly_horizontal,
                                       &update_matrices, &box_vertical,   &box_slide,
                                       &window_solve,    &vsum_init_f64,
                                       &box_rows_f64, &resample_row,
                                       &blend_rows,      &minmax,
                                       &scale_to_u8};
  return &table;
}

}  // namespace irtrack

// Row kernels of the Farneback flow (kernels/flow/farneback.h holds the algorithm and its
// provenance). Planes are float32, planar; each entry processes one output row of n pixels.
// Every SIMD variant vectorises across pixels and keeps, per pixel, the scalar reference's
// order of operations (plain multiply and add, no contraction), so all ISAs give the same bits.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "kernels/common/isa.h"

namespace irtrack {

// Inputs of one FarnebackUpdateMatrices row.
struct FlowMatricesRow {
  const float* r0[5];     // R of the first image, this row, 5 coefficient planes
  const float* r1[5];     // R of the second image, plane bases (row 0); SIMD variants read up
                          // to 64 floats before row 0 and after the last row (then discarded)
  ptrdiff_t r1_stride;    // elements between R1 rows
  const float* u;         // flow of this row (x and y components)
  const float* v;
  // The flow of the next row (null: none), which SIMD variants prefetch a row ahead: the
  // flow rows were written a whole sweep earlier and come from beyond L2.
  const float* u_next = nullptr;
  const float* v_next = nullptr;
  float* m[5];            // output: G11, G12, G22, h1, h2 of this row
  int width, height, y;
  // Columns made, [x_begin, x_end) within [0, width): a thread's share of the row (the
  // OpenCV-compatible box splits columns over threads). SIMD variants take their aligned
  // loads where x_begin is a multiple of 16.
  int x_begin = 0, x_end = 0;
  // Optionally a copy of R1's columns [local_x0, local_x1) stored apart (the thread's own block;
  // column x of row y at r1_local[p][y * r1_local_stride + x]): SIMD variants read their
  // contiguous taps there when they lie inside it, else R1 itself (gathers always do). Null:
  // no copy. Same values, so the same bits either way.
  const float* r1_local[5] = {nullptr, nullptr, nullptr, nullptr, nullptr};
  ptrdiff_t r1_local_stride = 0;
  int local_x0 = 0, local_x1 = 0;
};

// The columns one box_rows_f64 call solves, [x0, x1) of rows of n pixels, and its running
// sums' hand-over: when x0 > 0, run[p * kBoxSolveRows + j] holds plane p's horizontal running
// sum of row j after column x0 - 1 (from the call solving the columns to the left); when run is
// not null the call leaves there the sums after column x1 - 1. Chained calls over adjacent
// spans give the bits of one call over the whole row.
struct BoxSpan {
  int x0, x1;
  double* run;
};

struct FarnebackRowTable {
  // out[x] = k[0]*c[x] + sum_{i=1..r} k[i]*(rows[r-i][x] + rows[r+i][x]), c = rows[r].
  void (*sym_vertical)(const float* const* rows, const float* k, int r, float* out, int n);
  // The same along the row on an extended input (e[-r .. n+r) readable).
  void (*sym_horizontal)(const float* e, const float* k, int r, float* out, int n);
  // Polynomial expansion, vertical part: rows[0..2pn] around the centre rows[pn];
  // t0 = sum g*(up+down), t1 = sum xg*(down-up), t2 = sum xxg*(up+down) (OpenCV's order).
  void (*poly_vertical)(const float* const* rows, const float* g, const float* xg, const float* xxg,
                        int pn, float* t0, float* t1, float* t2, int n);
  // Polynomial expansion, horizontal part on extended t rows; writes the 5 coefficient
  // planes in OpenCV's order (r3, r2, x^2+, y^2+, xy) scaled by the inverse Gram terms
  // (float32 sums, float64 accumulation, as OpenCV).
  void (*poly_horizontal)(const float* t0, const float* t1, const float* t2, const float* g,
                          const float* xg, const float* xxg, int pn, const double ig[4],
                          float* const out[5], int n);
  // FarnebackUpdateMatrices for one row (border attenuation included).
  void (*update_matrices)(const FlowMatricesRow& row);
  // Vertical window sum of 5 planes: out[p][x] = sum_j rows[p*(2m+1) + j][x], j = 0..2m in
  // order (rows holds 5 x (2m+1) row pointers).
  void (*box_vertical)(const float* const* rows, int m, float* const out[5], int n);
  // Slides a vertical box sum down one row: vsum[p][x] = vsum[p][x] + (add[p][x] - sub[p][x]).
  void (*box_slide)(float* const vsum[5], const float* const add[5], const float* const sub[5], int n);
  // Horizontal window (box when k is null, else symmetric weights k) over 5 extended rows,
  // then the 2x2 solve: u = (g11*h2 - g12*h1)*idet, v = (g22*h1 - g12*h2)*idet with
  // idet = 1 / (g11*g22 - g12^2 + 1e-3), after scaling the sums by `scale`.
  void (*window_solve)(const float* const e[5], const float* k, int m, float scale, float* u,
                       float* v, int n);
  // OpenCV-compatible box window (FarnebackUpdateFlow_Blur's running float64 sums):
  // vsum[p][x] = float64(rows[p][0][x] * float(m + 2)) + rows[p][1..m-1][x]
  // (rows holds 5 x m row pointers), the vertical sums before row 0.
  void (*vsum_init_f64)(double* const vsum[5], const float* const* rows, int m, int n);
  // Then `rows` image rows at once (1..kBoxSolveRows): vsum[p] holds the vertical sums of the
  // row before the first and ends holding the last row's, on the columns box_slid_columns
  // gives for the span (only those are read or written). Row j slides them,
  // vsum[p][x] += float64(add[p * rows + j][x] - sub[p * rows + j][x]) (the difference in
  // float32, as OpenCV: farneback_scalar::vsum_slide_f64), then takes the horizontal running
  // sums (replicated values beyond both ends of the row) and the float64 2x2 solve into
  // u[j], v[j] on the span's columns: row by row OpenCV's operations in their order
  // (farneback_scalar::box_rows_f64). SIMD variants run rows in vector lanes through
  // transposed tiles, since a running sum is sequential along x, and keep the sums of a few
  // columns at a time in an L1-sized ring. `scratch` holds box_rows_scratch(m) doubles.
  void (*box_rows_f64)(double* const vsum[5], const float* const* add, const float* const* sub, int rows, int m,
                       double scale, float* const* u, float* const* v, int n, const BoxSpan& span,
                       double* scratch);
  // Bilinear resampling along a row (cv::resize's INTER_LINEAR taps, kernels/common/linear_taps.h):
  // out[x] = src[i] where frac[x] == 0, else src[i] * (1 - f) + src[i + 1] * f, i = index[x].
  // SIMD variants read src[i + 1] even where f == 0 (then discarded): src[i + 1] must be readable.
  void (*resample_row)(const float* src, const int32_t* index, const float* frac, float* out, int n);
  // Vertical blend of two resampled rows, then a scale: out[x] = (a[x] * (1 - f) + b[x] * f) * s
  // (f != 0; callers copy or scale a single row where f == 0).
  void (*blend_rows)(const float* a, const float* b, float f, float s, float* out, int n);
  // Running min and max over a row (updates *lo, *hi).
  void (*minmax)(const float* src, int n, float* lo, float* hi);
  // dst = trunc(clamp(src * a + b, 0, 255)) in float32 (no contraction): the uint8 map of a
  // min-max normalised flow component.
  void (*scale_to_u8)(const float* src, uint8_t* dst, int n, float a, float b);
};

constexpr int kBoxSolveRows = 8;  // most rows one box_rows_f64 call takes
// Columns of box_rows_f64's SIMD ring (a power of two holding the 2m + 2 columns of a window
// plus two tiles of 16 being made).
inline int box_ring_columns(int m) {
  int c = 16;
  while (c < 2 * m + 2 + 32) c *= 2;
  return c;
}
inline size_t box_rows_scratch(int m) {
  return static_cast<size_t>(5 * box_ring_columns(m) + 2 * 16) * kBoxSolveRows;
}
// The columns of the vertical sums (and so of the matrix rows) a box_rows_f64 call over
// [x0, x1) reads: the window's m + 1 columns beyond each end, widened to multiples of 16
// (the SIMD variants make columns 16 at a time from aligned loads), within [0, n).
inline void box_slid_columns(int n, int m, int x0, int x1, int* lo, int* hi) {
  *lo = x0 == 0 ? 0 : std::max(0, (x0 - m - 1) / 16 * 16);
  *hi = x1 == n ? n : std::min(n, (x1 + m + 15) / 16 * 16);
}

const FarnebackRowTable& farneback_rows_reference();
const FarnebackRowTable& farneback_rows_for(Isa isa);
inline const FarnebackRowTable& farneback_rows() { return farneback_rows_for(active_isa()); }

// ---- Scalar definitions (the reference; SIMD tails call them too). ----
namespace farneback_scalar {

// Border attenuation of FarnebackUpdateMatrices (the 5 outermost pixels).
constexpr int kBorder = 5;
constexpr float kBorderWeight[kBorder] = {0.14f, 0.14f, 0.4472f, 0.4472f, 0.4472f};

inline void sym_vertical(const float* const* rows, const float* k, int r, float* out, int begin, int end) {
  for (int x = begin; x < end; ++x) {
    float s = rows[r][x] * k[0];
    for (int i = 1; i <= r; ++i) s = s + (rows[r - i][x] + rows[r + i][x]) * k[i];
    out[x] = s;
  }
}

inline void sym_horizontal(const float* e, const float* k, int r, float* out, int begin, int end) {
  for (int x = begin; x < end; ++x) {
    float s = e[x] * k[0];
    for (int i = 1; i <= r; ++i) s = s + (e[x - i] + e[x + i]) * k[i];
    out[x] = s;
  }
}

inline void poly_vertical(const float* const* rows, const float* g, const float* xg, const float* xxg,
                          int pn, float* t0, float* t1, float* t2, int begin, int end) {
  for (int x = begin; x < end; ++x) {
    float a = rows[pn][x] * g[0], b = 0.0f, c = 0.0f;
    for (int k = 1; k <= pn; ++k) {
      const float up = rows[pn - k][x], down = rows[pn + k][x];
      const float p = up + down;
      a = a + g[k] * p;
      b = b + xg[k] * (down - up);
      c = c + xxg[k] * p;
    }
    t0[x] = a;
    t1[x] = b;
    t2[x] = c;
  }
}

// OpenCV's FarnebackPolyExp horizontal pass, including its mix of precisions: sums,
// differences and their products with the weights in float32, the six accumulators and the
// final scaling by the inverse Gram terms in float64. The mix matters: along image structure
// that is constant in one direction, coefficients that are 0 in exact arithmetic come out as
// rounding residue (~1e-7), which the flow solve then amplifies, so the residue must be the
// same residue OpenCV produces for flows to agree there.
inline void poly_horizontal(const float* t0, const float* t1, const float* t2, const float* g,
                            const float* xg, const float* xxg, int pn, const double ig[4],
                            float* const out[5], int begin, int end) {
  for (int x = begin; x < end; ++x) {
    double b1 = t0[x] * g[0], b2 = 0, b3 = t1[x] * g[0], b4 = 0, b5 = t2[x] * g[0], b6 = 0;
    for (int k = 1; k <= pn; ++k) {
      const double tg = t0[x + k] + t0[x - k];
      b1 = b1 + tg * static_cast<double>(g[k]);
      b4 = b4 + tg * static_cast<double>(xxg[k]);
      b2 = b2 + static_cast<double>((t0[x + k] - t0[x - k]) * xg[k]);
      b3 = b3 + static_cast<double>((t1[x + k] + t1[x - k]) * g[k]);
      b6 = b6 + static_cast<double>((t1[x + k] - t1[x - k]) * xg[k]);
      b5 = b5 + static_cast<double>((t2[x + k] + t2[x - k]) * g[k]);
    }
    // ig = {ig11, ig03, ig33, ig55}
    out[0][x] = static_cast<float>(b3 * ig[0]);
    out[1][x] = static_cast<float>(b2 * ig[0]);
    out[2][x] = static_cast<float>(b1 * ig[1] + b5 * ig[2]);
    out[3][x] = static_cast<float>(b1 * ig[1] + b4 * ig[2]);
    out[4][x] = static_cast<float>(b6 * ig[3]);
  }
}

// One pixel of FarnebackUpdateMatrices; `scale` is the border attenuation (1 inside).
inline void update_matrices_pixel(const FlowMatricesRow& a, int x, float scale) {
  const float dx = a.u[x], dy = a.v[x];
  float fx = static_cast<float>(x) + dx, fy = static_cast<float>(a.y) + dy;
  const int x1 = static_cast<int>(std::floor(fx)), y1 = static_cast<int>(std::floor(fy));
  fx -= static_cast<float>(x1);
  fy -= static_cast<float>(y1);
  float r2, r3, r4, r5, r6;
  if (static_cast<unsigned>(x1) < static_cast<unsigned>(a.width - 1) &&
      static_cast<unsigned>(y1) < static_cast<unsigned>(a.height - 1)) {
    const float a00 = (1.0f - fx) * (1.0f - fy), a01 = fx * (1.0f - fy), a10 = (1.0f - fx) * fy,
                a11 = fx * fy;
    const ptrdiff_t o = static_cast<ptrdiff_t>(y1) * a.r1_stride + x1, os = a.r1_stride;
    float r[5];
    for (int p = 0; p < 5; ++p) {
      const float* b = a.r1[p] + o;
      r[p] = a00 * b[0] + a01 * b[1] + a10 * b[os] + a11 * b[os + 1];
    }
    r2 = r[0];
    r3 = r[1];
    r4 = (a.r0[2][x] + r[2]) * 0.5f;
    r5 = (a.r0[3][x] + r[3]) * 0.5f;
    r6 = (a.r0[4][x] + r[4]) * 0.25f;
  } else {
    r2 = r3 = 0.0f;
    r4 = a.r0[2][x];
    r5 = a.r0[3][x];
    r6 = a.r0[4][x] * 0.5f;
  }
  r2 = (a.r0[0][x] - r2) * 0.5f;
  r3 = (a.r0[1][x] - r3) * 0.5f;
  r2 = r2 + (r4 * dy + r6 * dx);
  r3 = r3 + (r6 * dy + r5 * dx);
  r2 = r2 * scale;
  r3 = r3 * scale;
  r4 = r4 * scale;
  r5 = r5 * scale;
  r6 = r6 * scale;
  a.m[0][x] = r4 * r4 + r6 * r6;
  a.m[1][x] = (r4 + r5) * r6;
  a.m[2][x] = r5 * r5 + r6 * r6;
  a.m[3][x] = r4 * r2 + r6 * r3;
  a.m[4][x] = r6 * r2 + r5 * r3;
}

// Attenuation of pixel (x, y): product of the per-axis border weights (1 inside).
inline float border_scale(int x, int y, int width, int height) {
  float s = 1.0f;
  if (x < kBorder) s = s * kBorderWeight[x];
  if (x >= width - kBorder) s = s * kBorderWeight[width - x - 1];
  if (y < kBorder) s = s * kBorderWeight[y];
  if (y >= height - kBorder) s = s * kBorderWeight[height - y - 1];
  return s;
}

inline void update_matrices(const FlowMatricesRow& a, int begin, int end) {
  for (int x = begin; x < end; ++x) update_matrices_pixel(a, x, border_scale(x, a.y, a.width, a.height));
}

inline void box_vertical(const float* const* rows, int m, float* const out[5], int begin, int end) {
  const int taps = 2 * m + 1;
  for (int p = 0; p < 5; ++p) {
    const float* const* r = rows + p * taps;
    float* o = out[p];
    for (int x = begin; x < end; ++x) {
      float s = r[0][x];
      for (int j = 1; j < taps; ++j) s = s + r[j][x];
      o[x] = s;
    }
  }
}

inline void box_slide(float* const vsum[5], const float* const add[5], const float* const sub[5],
                      int begin, int end) {
  for (int p = 0; p < 5; ++p)
    for (int x = begin; x < end; ++x) vsum[p][x] = vsum[p][x] + (add[p][x] - sub[p][x]);
}

inline float window_sum(const float* e, const float* k, int m, int x) {
  if (k == nullptr) {
    float s = e[x - m];
    for (int j = -m + 1; j <= m; ++j) s = s + e[x + j];
    return s;
  }
  float s = e[x] * k[0];
  for (int i = 1; i <= m; ++i) s = s + (e[x - i] + e[x + i]) * k[i];
  return s;
}

inline void solve_pixel(float g11, float g12, float g22, float h1, float h2, float* u, float* v) {
  const float idet = 1.0f / (g11 * g22 - g12 * g12 + 1e-3f);
  *u = (g11 * h2 - g12 * h1) * idet;
  *v = (g22 * h1 - g12 * h2) * idet;
}

inline void window_solve(const float* const e[5], const float* k, int m, float scale, float* u,
                         float* v, int begin, int end) {
  for (int x = begin; x < end; ++x) {
    const float g11 = window_sum(e[0], k, m, x) * scale, g12 = window_sum(e[1], k, m, x) * scale,
                g22 = window_sum(e[2], k, m, x) * scale, h1 = window_sum(e[3], k, m, x) * scale,
                h2 = window_sum(e[4], k, m, x) * scale;
    solve_pixel(g11, g12, g22, h1, h2, u + x, v + x);
  }
}

inline void vsum_init_f64(double* const vsum[5], const float* const* rows, int m, int begin, int end) {
  for (int p = 0; p < 5; ++p) {
    const float* const* r = rows + p * m;
    for (int x = begin; x < end; ++x) {
      double s = static_cast<double>(r[0][x] * static_cast<float>(m + 2));
      for (int k = 1; k < m; ++k) s += static_cast<double>(r[k][x]);
      vsum[p][x] = s;
    }
  }
}

inline void vsum_slide_f64(double* const dst[5], const double* const src[5], const float* const add[5],
                           const float* const sub[5], int begin, int end) {
  for (int p = 0; p < 5; ++p)
    for (int x = begin; x < end; ++x) dst[p][x] = src[p][x] + static_cast<double>(add[p][x] - sub[p][x]);
}

// The horizontal running sums of one row's 5 vertical sums vs (replicated beyond [0, n): OpenCV
// extends the row by m + 1 copies of its end values) into run after column x1 - 1, from run
// after column x0 - 1 (or, with x0 == 0, the sums before column 0): OpenCV's order,
// sequential along x. Column x's sums go to solve(x, run).
template <class Solve>
inline void box_hsum_f64(const double* const vs[5], int m, int n, int x0, int x1, double run[5], const Solve& solve) {
  const auto at = [&](int p, int x) { return vs[p][std::min(std::max(x, 0), n - 1)]; };
  if (x0 == 0)
    for (int p = 0; p < 5; ++p) {
      run[p] = at(p, 0) * (m + 2);
      for (int x = 1; x < m; ++x) run[p] += at(p, x);
    }
  for (int x = x0; x < x1; ++x) {
    for (int p = 0; p < 5; ++p) run[p] += at(p, x + m) - at(p, x - m - 1);
    solve(x, run);
  }
}

// OpenCV's float64 2x2 solve of one pixel's box sums g (scaled by `scale`).
inline void solve_f64(const double g[5], double scale, float* u, float* v) {
  const double g11 = g[0] * scale, g12 = g[1] * scale, g22 = g[2] * scale, h1 = g[3] * scale, h2 = g[4] * scale;
  const double idet = 1.0 / (g11 * g22 - g12 * g12 + 1e-3);
  *u = static_cast<float>((g11 * h2 - g12 * h1) * idet);
  *v = static_cast<float>((g22 * h1 - g12 * h2) * idet);
}

inline void box_rows_f64(double* const vsum[5], const float* const* add, const float* const* sub, int rows, int m,
                         double scale, float* const* u, float* const* v, int n, const BoxSpan& span, double*) {
  int lo, hi;
  box_slid_columns(n, m, span.x0, span.x1, &lo, &hi);
  for (int j = 0; j < rows; ++j) {
    const float* const a[5] = {add[j], add[rows + j], add[2 * rows + j], add[3 * rows + j], add[4 * rows + j]};
    const float* const b[5] = {sub[j], sub[rows + j], sub[2 * rows + j], sub[3 * rows + j], sub[4 * rows + j]};
    const double* const src[5] = {vsum[0], vsum[1], vsum[2], vsum[3], vsum[4]};
    vsum_slide_f64(vsum, src, a, b, lo, hi);
    double run[5] = {0, 0, 0, 0, 0};
    if (span.x0 > 0)
      for (int p = 0; p < 5; ++p) run[p] = span.run[p * kBoxSolveRows + j];
    float* const uj = u[j];
    float* const vj = v[j];
    box_hsum_f64(src, m, n, span.x0, span.x1, run,
                 [&](int x, const double* g) { solve_f64(g, scale, uj + x, vj + x); });
    if (span.run != nullptr)
      for (int p = 0; p < 5; ++p) span.run[p * kBoxSolveRows + j] = run[p];
  }
}

inline float resample_at(const float* src, int32_t i, float f) {
  return f == 0.0f ? src[i] : src[i] * (1.0f - f) + src[i + 1] * f;
}

inline void resample_row(const float* src, const int32_t* index, const float* frac, float* out, int begin, int end) {
  for (int x = begin; x < end; ++x) out[x] = resample_at(src, index[x], frac[x]);
}

inline void blend_rows(const float* a, const float* b, float f, float s, float* out, int begin, int end) {
  for (int x = begin; x < end; ++x) out[x] = (a[x] * (1.0f - f) + b[x] * f) * s;
}

inline void minmax(const float* src, int begin, int end, float* lo, float* hi) {
  for (int x = begin; x < end; ++x) {
    *lo = std::fmin(*lo, src[x]);
    *hi = std::fmax(*hi, src[x]);
  }
}

inline uint8_t scale_to_u8_pixel(float v, float a, float b) {
  float f = v * a + b;
  f = f < 0.0f ? 0.0f : (f > 255.0f ? 255.0f : f);
  return static_cast<uint8_t>(static_cast<int32_t>(f));
}

inline void scale_to_u8(const float* src, uint8_t* dst, int begin, int end, float a, float b) {
  for (int x = begin; x < end; ++x) dst[x] = scale_to_u8_pixel(src[x], a, b);
}

}  // namespace farneback_scalar
}  // namespace irtrack

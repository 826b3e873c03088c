// Winograd F(m x m, 3 x 3) convolution, written once over a vector-operations policy `Ops`
// and instantiated twice: with ScalarOps (one tile per "vector") as the scalar reference in
// winograd_reference.cpp, and with xsimd batches (tiles across lanes) per ISA in
// winograd_simd.cpp. Every lane performs the same operations in the same order as the scalar
// instantiation, so the two give the same bits.
//
// Per output tile row and block of tiles: input patches d (a x a, a = m + 2, zero outside the
// image) -> V = B^T d B; for each Winograd point xi: M[xi] = sum over ic (in order, fma) of
// U[xi][oc][ic] V[xi][ic]; Y = A^T M A; + bias; activation. U = G g G^T is prepared at load.
// The transforms are factored sums (input_transform_1d, output_transform_1d).
#pragma once

#include <algorithm>
#include <cstdint>

#include "kernels/common/prefetch.h"
#include "kernels/conv/winograd.h"

namespace irtrack {
namespace winograd_detail {

// The 1-D transforms of F(2x2, 3x3), F(4x4, 3x3) and F(6x6, 3x3) (Lavin & Gray; F6 with the
// points 0, +-1, +-2, +-1/2), factored so shared partial sums are formed once (the F(4x4)
// input transform takes 13 operations instead of the 22 of its matrix's non-zero entries, the
// output transform 10 instead of 18). Products by constants are fmas (every constant of B^T
// and A^T is exact in float32); x2 is an addition (exact).
//   B^T (F4): 4 0 -5 0 1 0 / 0 -4 -4 1 1 0 / 0 4 -4 -1 1 0 / 0 -2 -1 2 1 0 / 0 2 -1 -2 1 0 / 0 4 0 -5 0 1
//   A^T (F4): 1 1 1 1 1 0 / 0 1 -1 2 -2 0 / 0 1 1 4 4 0 / 0 1 -1 8 -8 1
//   B^T (F2): 1 0 -1 0 / 0 1 1 0 / 0 -1 1 0 / 0 1 0 -1;  A^T (F2): 1 1 1 0 / 0 1 -1 -1
//   B^T (F6): 1 0 -21/4 0 21/4 0 -1 0 / 0 1 1 -17/4 -17/4 1 1 0 / 0 -1 1 17/4 -17/4 -1 1 0 /
//             0 1/2 1/4 -5/2 -5/4 2 1 0 / 0 -1/2 1/4 5/2 -5/4 -2 1 0 / 0 2 4 -5/2 -5 1/2 1 0 /
//             0 -2 4 5/2 -5 -1/2 1 0 / 0 -1 0 21/4 0 -21/4 0 1
//   A^T (F6): 1 1 1 1 1 1 1 0 / 0 1 -1 2 -2 1/2 -1/2 0 / 0 1 1 4 4 1/4 1/4 0 /
//             0 1 -1 8 -8 1/8 -1/8 0 / 0 1 1 16 16 1/16 1/16 0 / 0 1 -1 32 -32 1/32 -1/32 1
// out[i * os] = (B^T in)[i] for in[j * is], j < m + 2.
template <class Ops, int M>
inline void input_transform_1d(const typename Ops::V* in, int is, typename Ops::V* out, int os) {
  static_assert(M == 2 || M == 4 || M == 6, "F(2x2), F(4x4) or F(6x6)");
  using V = typename Ops::V;
  const V d0 = in[0], d1 = in[is], d2 = in[2 * is], d3 = in[3 * is];
  if constexpr (M == 2) {
    out[0] = Ops::sub(d0, d2);
    out[os] = Ops::add(d1, d2);
    out[2 * os] = Ops::sub(d2, d1);
    out[3 * os] = Ops::sub(d1, d3);
  } else if constexpr (M == 6) {
    const V d4 = in[4 * is], d5 = in[5 * is], d6 = in[6 * is], d7 = in[7 * is];
    const V t1 = Ops::fma(Ops::set(-4.25f), d4, Ops::add(d2, d6)), t2 = Ops::fma(Ops::set(-4.25f), d3, Ops::add(d1, d5));
    const V t3 = Ops::fma(Ops::set(-1.25f), d4, Ops::fma(Ops::set(0.25f), d2, d6));       // d6 + d2/4 - 5/4 d4
    const V t4 = Ops::fma(Ops::set(0.5f), d1, Ops::fma(Ops::set(-2.5f), d3, Ops::add(d5, d5)));  // d1/2 - 5/2 d3 + 2 d5
    const V t5 = Ops::fma(Ops::set(4.0f), Ops::fma(Ops::set(-1.25f), d4, d2), d6);        // d6 + 4 d2 - 5 d4
    const V t6 = Ops::fma(Ops::set(0.5f), d5, Ops::fma(Ops::set(-2.5f), d3, Ops::add(d1, d1)));  // 2 d1 - 5/2 d3 + d5/2
    out[0] = Ops::fma(Ops::set(5.25f), Ops::sub(d4, d2), Ops::sub(d0, d6));
    out[os] = Ops::add(t1, t2);
    out[2 * os] = Ops::sub(t1, t2);
    out[3 * os] = Ops::add(t3, t4);
    out[4 * os] = Ops::sub(t3, t4);
    out[5 * os] = Ops::add(t5, t6);
    out[6 * os] = Ops::sub(t5, t6);
    out[7 * os] = Ops::fma(Ops::set(5.25f), Ops::sub(d3, d5), Ops::sub(d7, d1));
  } else {
    const V d4 = in[4 * is], d5 = in[5 * is];
    const V t1 = Ops::fma(Ops::set(-4.0f), d2, d4), t2 = Ops::fma(Ops::set(-4.0f), d1, d3);  // d4 - 4 d2, d3 - 4 d1
    const V t3 = Ops::sub(d4, d2), h = Ops::sub(d3, d1), t4 = Ops::add(h, h);              // d4 - d2, 2 (d3 - d1)
    out[0] = Ops::fma(Ops::set(4.0f), d0, Ops::fma(Ops::set(-5.0f), d2, d4));
    out[os] = Ops::add(t1, t2);
    out[2 * os] = Ops::sub(t1, t2);
    out[3 * os] = Ops::add(t3, t4);
    out[4 * os] = Ops::sub(t3, t4);
    out[5 * os] = Ops::fma(Ops::set(4.0f), d1, Ops::fma(Ops::set(-5.0f), d3, d5));
  }
}

// out[i * os] = (A^T in)[i] for in[j * is], j < m + 2, i < m.
template <class Ops, int M>
inline void output_transform_1d(const typename Ops::V* in, int is, typename Ops::V* out, int os) {
  using V = typename Ops::V;
  const V m0 = in[0], m1 = in[is], m2 = in[2 * is], m3 = in[3 * is];
  if constexpr (M == 2) {
    out[0] = Ops::add(Ops::add(m0, m1), m2);
    out[os] = Ops::sub(Ops::sub(m1, m2), m3);
  } else if constexpr (M == 6) {
    const V m4 = in[4 * is], m5 = in[5 * is], m6 = in[6 * is], m7 = in[7 * is];
    const V s12 = Ops::add(m1, m2), d12 = Ops::sub(m1, m2), s34 = Ops::add(m3, m4), d34 = Ops::sub(m3, m4);
    const V s56 = Ops::add(m5, m6), d56 = Ops::sub(m5, m6);
    out[0] = Ops::add(Ops::add(Ops::add(m0, s12), s34), s56);
    out[os] = Ops::fma(Ops::set(0.5f), d56, Ops::fma(Ops::set(2.0f), d34, d12));
    out[2 * os] = Ops::fma(Ops::set(0.25f), s56, Ops::fma(Ops::set(4.0f), s34, s12));
    out[3 * os] = Ops::fma(Ops::set(0.125f), d56, Ops::fma(Ops::set(8.0f), d34, d12));
    out[4 * os] = Ops::fma(Ops::set(0.0625f), s56, Ops::fma(Ops::set(16.0f), s34, s12));
    out[5 * os] = Ops::add(Ops::fma(Ops::set(0.03125f), d56, Ops::fma(Ops::set(32.0f), d34, d12)), m7);
  } else {
    const V m4 = in[4 * is], m5 = in[5 * is];
    const V s12 = Ops::add(m1, m2), d12 = Ops::sub(m1, m2), s34 = Ops::add(m3, m4), d34 = Ops::sub(m3, m4);
    out[0] = Ops::add(Ops::add(m0, s12), s34);
    out[os] = Ops::fma(Ops::set(2.0f), d34, d12);
    out[2 * os] = Ops::fma(Ops::set(4.0f), s34, s12);
    out[3 * os] = Ops::add(Ops::fma(Ops::set(8.0f), d34, d12), m5);
  }
}

// Splits count * M consecutive floats into M phase rows kPhase apart, from entry `at`:
// ph[q * kPhase + at + l] = src[l * M + q] for l < count; in groups of 16 entries through
// Ops::split16 where the ISA has a shuffle for it (Ops::kSplit16) and there are 16. Fewer
// than 16 take one group too where `wide` says 16 * M floats from src are readable (entries
// at + count .. at + 15 then get other values: the caller's next run, or lanes whose results
// are never stored, overwrite or ignore them; phase rows hold at least at + 16 entries). A
// block's runs are often that short where a tile row ends inside it (F(6x6) on 160 columns:
// runs of 8 and 12 lanes), and their strided scalar copies took 8.7 % of that layer's perf
// samples (docs/performance-log.md, nineteenth session).
template <class Ops, int M, int kPhase>
inline void split_phases(const float* __restrict src, int64_t count, int64_t at, float* __restrict ph,
                         bool wide = false) {
  int64_t l = 0;
  if constexpr (Ops::kSplit16) {
    if (count < 16 && wide) {
      Ops::template split16<M>(src, ph + at, kPhase);
      return;
    }
    if (count >= 16) {
      for (; l + 16 <= count; l += 16) Ops::template split16<M>(src + l * M, ph + at + l, kPhase);
      // The rest as one last group that overlaps the one before (rewriting equal values).
      if (l < count) Ops::template split16<M>(src + (count - 16) * M, ph + at + count - 16, kPhase);
      return;
    }
  }
  for (int q = 0; q < M; ++q) {
    float* out = ph + q * kPhase + at;
    const float* in = src + q;
    for (int64_t k = l; k < count; ++k) out[k] = in[k * M];
  }
}

// Zeroes the entries split_phases(src, count, at, ph) wrote whose column j (of count * M)
// lies outside [lo, hi).
template <int M, int kPhase>
inline void zero_outside_phases(int64_t lo, int64_t hi, int64_t count, int64_t at, float* ph) {
  for (int64_t j = 0; j < lo; ++j) ph[(j % M) * kPhase + at + j / M] = 0.0f;
  for (int q = 0; q < M; ++q) {
    // Phase q's entries l with l * M + q >= hi.
    const int64_t first = hi <= q ? 0 : (hi - q + M - 1) / M;
    float* out = ph + q * kPhase + at;
    for (int64_t l = first; l < count; ++l) out[l] = 0.0f;
  }
}

// One register block of the products: MR output channels x NV vectors of tiles, K = ic in
// order (NV a template parameter so the accumulators stay in registers).
template <class Ops, int MR, int NV, int TB>
inline void product_block(const float* u, const float* vk, int64_t ic, float* out, int64_t out_stride) {
  using V = typename Ops::V;
  constexpr int W = Ops::kWidth;
  V acc[MR][NV];
  for (int m = 0; m < MR; ++m)
    for (int v = 0; v < NV; ++v) acc[m][v] = Ops::set(0.0f);
  for (int64_t c = 0; c < ic; ++c, u += MR) {
    V xv[NV];
    for (int v = 0; v < NV; ++v) xv[v] = Ops::load(vk + c * TB + v * W);
    for (int m = 0; m < MR; ++m) {
      const V wv = Ops::set(u[m]);
      for (int v = 0; v < NV; ++v) acc[m][v] = Ops::fma(wv, xv[v], acc[m][v]);
    }
  }
  for (int m = 0; m < MR; ++m)
    for (int v = 0; v < NV; ++v) Ops::store(out + m * out_stride + v * W, acc[m][v]);
}

// The scratch layout of winograd_rows, shared with winograd_scratch_floats. Each point's
// rows of V and M start one cache line after a multiple of the plain size: the transforms
// store (and load) one vector per point, P of them a fixed stride apart, and with a stride of
// a power of two times 4 KB they all fell into one L1 set (F(4x4): 36 lines in a 12-way set).
struct ScratchLayout {
  int64_t vstride, mstride, v_floats, m_floats, line_floats, phase_floats;
  ScratchLayout(const Conv2dShape& s, int m, int tb, int mr) {
    const int64_t a = m + 2, p = a * a, ocp = (s.oc + mr - 1) / mr * mr, phase = tb + 16;
    vstride = s.ic * tb + 16;
    mstride = ocp * tb + 16;
    v_floats = p * vstride;
    m_floats = p * mstride;
    line_floats = phase * m;
    phase_floats = a * m * phase;
  }
  int64_t total() const { return v_floats + m_floats + line_floats + 2 * phase_floats; }
};

// Vectors of tiles per block: 3 where the registers hold MR x 3 accumulators (AVX-512's 32),
// else 2.
constexpr int max_block_vectors(int lanes) { return lanes >= 16 ? 3 : 2; }

// Where blocks of 2 vectors beat 3 on AVX-512 (bench_kernels, the layers of the bench models,
// 3 alternating rounds with the block width forced, mean time 2 / 3 vectors): the wide planes
// with 64 or more input channels — 256 -> 64 at 128x160 0.876, 64 -> 64 0.907, 256 -> 256
// 0.945 — while at 80 columns and fewer they were level or slower (256 -> 64 at 64x80 0.989,
// 256 -> 256 at 32x40 1.144, 64 -> 64 at 16x20 1.080) and with 16 channels slower (16 -> 16
// at 128x160 1.077). Not V's size alone (36 points x ic x lanes: 1.8 MB at 256 channels with
// 3 vectors, past L2, 1.2 MB with 2): 64 -> 64, whose V fits L2 either way, gains too. Same
// bits either way: every lane runs the same operations whatever the block's width.
inline bool prefers_two_vector_blocks(const Conv2dShape& s) { return s.ow >= 160 && s.ic >= 64; }

// Lanes a range of tile rows takes: each row its tiles plus a spare lane, except the last.
template <int M>
inline int64_t range_lanes(const Conv2dShape& s, int64_t ty_begin, int64_t ty_end) {
  return (ty_end - ty_begin) * ((s.ow + M - 1) / M + 1) - 1;
}

// Consecutive lanes [lane, lane + n) of a block holding tiles [tx, tx + n) of tile row ty;
// tx + n may reach the row's spare lane tx == tw (see winograd_rows_nv).
struct TileRun {
  int64_t ty, tx, lane, n;
};

// Loop order, for cache reuse: per block of TB lanes, (1) every channel's patches are split
// into M phase rows (no per-element bounds checks) and transformed into V[xi][ic][TB];
// (2) per Winograd point xi, all output-channel blocks are multiplied with that point's
// V[xi] (a few KB, cache-resident) into M[xi][oc][TB]; (3) each output channel's tiles are
// transformed back and scattered into the output rows.
//
// Lanes run over the tile rows of the range one after another, so a block is full even when
// a tile row is not a multiple of the vector width (640/4/4 = 40 F4 tiles: 41 of every 48
// AVX-512 lanes used per row instead of 40 of 48 per row): each row takes tw + 1 lanes, the
// last (spare) one computing a tile that is never stored, because tile l's patch columns
// j >= M are read from phase entry l + 1, which for the row's last tile must hold the next
// columns of the same row, not the next row's first tile. The range's vectors are shared
// out evenly over its blocks. NVMAX: vectors per block at most.
template <class Ops, int M, int NVMAX>
void winograd_rows_nv(const WinogradArgs& g, int64_t n, int64_t ty_begin, int64_t ty_end, float* scratch) {
  using V = typename Ops::V;
  constexpr int A = M + 2, P = A * A, W = Ops::kWidth, TB = NVMAX * W, MR = Ops::kMr;
  // Entries per phase row: a run's last lane reads one past it, and split_phases may write a
  // group of 16 from any lane.
  constexpr int kPhase = TB + 16;
  const Conv2dShape& s = g.s;
  const int64_t tw = (s.ow + M - 1) / M, nb = (s.oc + MR - 1) / MR;
  const int64_t plane = s.ih * s.iw;
  const float* x_img = g.x + n * s.ic * plane;
  const int64_t image_floats = s.ic * plane;
  const ScratchLayout lay(s, M, TB, MR);
  const int64_t vstride = lay.vstride, mstride = lay.mstride;
  float* vbuf = scratch;                    // [P][vstride]: [ic][TB] per point
  float* mbuf = vbuf + lay.v_floats;        // [P][mstride]: [ocp][TB] per point
  float* line = mbuf + lay.m_floats;        // [kPhase * M]: a zero-padded copy of a run's columns
  float* const phases[2] = {line + lay.line_floats,  // two of [A][M][kPhase]
                            line + lay.line_floats + lay.phase_floats};
  const int64_t row_lanes = tw + 1;
  const int64_t lanes_total = range_lanes<M>(s, ty_begin, ty_end);
  if (lanes_total <= 0) return;
  const int64_t vectors = (lanes_total + W - 1) / W, blocks = (vectors + NVMAX - 1) / NVMAX;
  TileRun runs[TB + 1];
  int64_t s0 = 0;  // the block's first lane in the range's sequence
  for (int64_t blk = 0; blk < blocks; ++blk) {
    const int64_t block_vectors = vectors / blocks + (blk < vectors % blocks ? 1 : 0);
    const int64_t cnt = std::min<int64_t>(block_vectors * W, lanes_total - s0);
    const int nv = static_cast<int>((cnt + W - 1) / W);
    int nruns = 0;
    for (int64_t q = s0; q < s0 + cnt;) {
      const int64_t ty = ty_begin + q / row_lanes, tx = q % row_lanes;
      const int64_t len = std::min<int64_t>(row_lanes - tx, s0 + cnt - q);
      runs[nruns++] = TileRun{ty, tx, q - s0, len};
      q += len;
    }
    // The input columns [lo, hi) of the run's row (entry 0 at column x0) that lie in the image.
    const auto run_columns = [&](const TileRun& run, int64_t* x0, int64_t* cols, int64_t* lo, int64_t* hi) {
      *x0 = run.tx * M - s.pad_left;
      *cols = (run.n + 1) * M;  // the run's lanes read run.n + 1 entries of M columns
      *lo = std::clamp<int64_t>(-*x0, 0, *cols);
      *hi = std::clamp<int64_t>(s.iw - *x0, *lo, *cols);
    };
    // The cache lines channel c's runs will read, prefetched two channels ahead. A run's rows
    // of one channel are short stretches (a few lines each) a plane apart: the split of a
    // cache-cold channel took 2-3x as long as of a hot one (throwaway timers in this loop).
    // Small but consistent over 12 alternating rounds of bench_kernels (min / median):
    // 256 -> 64 at 128x160 -1 / -2 %, at 64x80 -3 / -6 %, 64 -> 64 at 128x160 +1 / -2 %,
    // 16 -> 16 -2 / -1 %. (An earlier session had measured its prefetch of the rows two
    // channels ahead up to 4 % slower.)
    const auto prefetch_channel = [&](int64_t c) {
      const float* xc = x_img + c * plane;
      for (int ri = 0; ri < nruns; ++ri) {
        int64_t x0, cols, lo, hi;
        run_columns(runs[ri], &x0, &cols, &lo, &hi);
        if (lo >= hi) continue;
        for (int r = 0; r < A; ++r) {
          const int64_t iy = runs[ri].ty * M + r - s.pad_top;
          if (iy < 0 || iy >= s.ih) continue;
          prefetch_span(xc + iy * s.iw + x0 + lo, xc + iy * s.iw + x0 + hi);
        }
      }
    };
    constexpr int64_t kPrefetchChannels = 2;
    // (1) Input transform of every channel: its patches split into phase rows, then
    // transformed. Channel c is split before channel c - 1 is transformed, into the other of
    // two phase buffers: the transform loads 16 entries from wherever a tile starts, so each
    // load overlaps two of the split's stores; loaded right after them, while they are still
    // in the store buffer, a load like that waits for them to reach the cache.
    const auto split_channel = [&](int64_t c, float* phase) {
      if (c + kPrefetchChannels < s.ic) prefetch_channel(c + kPrefetchChannels);
      const float* xc = x_img + c * plane;
      for (int ri = 0; ri < nruns; ++ri) {
        const TileRun& run = runs[ri];
        const int64_t count = run.n + 1;  // entries the run's lanes read
        int64_t x0, cols, lo, hi;         // input column of the run's entry 0; its columns in the row
        run_columns(run, &x0, &cols, &lo, &hi);
        for (int r = 0; r < A; ++r) {
          const int64_t iy = run.ty * M + r - s.pad_top;
          float* ph = phase + r * M * kPhase;
          if (iy < 0 || iy >= s.ih) {
            for (int q = 0; q < M; ++q) std::fill(ph + q * kPhase + run.lane, ph + q * kPhase + run.lane + count, 0.0f);
            continue;
          }
          const float* row = xc + iy * s.iw;
          // Phase q holds columns q, q + M, q + 2M, ... of the run (tile l's column j is
          // phase j % M, entry l + j / M); lanes past cnt read zeros or other tiles — their
          // results are never stored. Runs inside the row split it directly (strided
          // copies the compiler vectorises); edge runs too where the columns they read past
          // the row stay inside this image's input (neighbouring rows: finite or not, they
          // are then overwritten with the zero padding); else through a zero-padded copy.
          const int64_t off = (row - x_img) + x0;  // the run's entry 0 in this image's input
          const bool wide = off >= 0 && off + 16 * M <= image_floats;
          if (lo == 0 && hi == cols) {
            split_phases<Ops, M, kPhase>(row + x0, count, run.lane, ph, wide);
          } else if (off >= 0 && off + cols <= image_floats) {
            split_phases<Ops, M, kPhase>(row + x0, count, run.lane, ph, wide);
            zero_outside_phases<M, kPhase>(lo, hi, count, run.lane, ph);
          } else {
            std::fill(line, line + lo, 0.0f);
            std::copy(row + (x0 + lo), row + (x0 + hi), line + lo);
            std::fill(line + hi, line + cols, 0.0f);
            // line holds kPhase * M >= 16 * M floats.
            split_phases<Ops, M, kPhase>(line, count, run.lane, ph, true);
          }
        }
      }
    };
    const auto transform_channel = [&](int64_t c, const float* phase) {
      for (int v = 0; v < nv; ++v) {
        V d[P], t[P], out[P];
        for (int r = 0; r < A; ++r)
          for (int j = 0; j < A; ++j)
            d[r * A + j] = Ops::load(phase + (r * M + j % M) * kPhase + j / M + v * W);
        for (int r = 0; r < A; ++r) input_transform_1d<Ops, M>(d + r * A, 1, t + r * A, 1);  // d B
        for (int col = 0; col < A; ++col) input_transform_1d<Ops, M>(t + col, A, out + col, A);  // B^T .
        for (int k = 0; k < P; ++k) Ops::store(vbuf + k * vstride + c * TB + v * W, out[k]);
      }
    };
    for (int64_t c = 0; c < std::min(kPrefetchChannels, s.ic); ++c) prefetch_channel(c);
    for (int64_t c = 0; c < s.ic; ++c) {
      split_channel(c, phases[c & 1]);
      if (c > 0) transform_channel(c - 1, phases[(c - 1) & 1]);
    }
    transform_channel(s.ic - 1, phases[(s.ic - 1) & 1]);
    // (2) The P products over ic (in order), every output-channel block.
    for (int k = 0; k < P; ++k) {
      const float* vk = vbuf + static_cast<int64_t>(k) * vstride;
      for (int64_t b = 0; b < nb; ++b) {
        const float* u = g.u + ((static_cast<int64_t>(k) * nb + b) * s.ic) * MR;
        float* out = mbuf + k * mstride + b * MR * TB;
        if constexpr (NVMAX >= 3) {
          if (nv == 3) {
            product_block<Ops, MR, 3, TB>(u, vk, s.ic, out, TB);
            continue;
          }
        }
        if constexpr (NVMAX >= 2) {
          if (nv == 2) {
            product_block<Ops, MR, 2, TB>(u, vk, s.ic, out, TB);
            continue;
          }
        }
        product_block<Ops, MR, 1, TB>(u, vk, s.ic, out, TB);
      }
    }
    // (3) Output transform, bias, activation, scatter of each run's stored tiles.
    for (int64_t oc = 0; oc < s.oc; ++oc) {
      float* yo = g.y + (n * s.oc + oc) * s.oh * s.ow;
      for (int v = 0; v < nv; ++v) {
        V mv[P], t[M * A], yv[M * M];
        for (int k = 0; k < P; ++k) mv[k] = Ops::load(mbuf + k * mstride + oc * TB + v * W);
        for (int col = 0; col < A; ++col) output_transform_1d<Ops, M>(mv + col, A, t + col, A);  // A^T .
        for (int r = 0; r < M; ++r) output_transform_1d<Ops, M>(t + r * A, 1, yv + r * M, 1);   // . A
        alignas(64) float lanes[M][M][16];  // [output row i][column j][lane]
        for (int i = 0; i < M; ++i)
          for (int j = 0; j < M; ++j) {
            V r = yv[i * M + j];
            if (g.bias) r = Ops::add(r, Ops::set(g.bias[oc]));
            Ops::store(lanes[i][j], Ops::act(g.act, r));
          }
        const int64_t v_lo = static_cast<int64_t>(v) * W, v_hi = v_lo + W;
        for (int ri = 0; ri < nruns; ++ri) {
          const TileRun& run = runs[ri];
          // This vector's lanes of the run's stored tiles (not the spare lane tx == tw).
          const int64_t stored = std::min<int64_t>(run.n, tw - run.tx);
          const int64_t a = std::max<int64_t>(run.lane, v_lo), b = std::min<int64_t>(run.lane + stored, v_hi);
          if (a >= b) continue;
          const int64_t first_tile = run.tx + (a - run.lane), l0 = a - v_lo, tiles = b - a;
          const int64_t rows_here = std::min<int64_t>(M, s.oh - run.ty * M);
          const int64_t pixels = std::min<int64_t>(tiles * M, s.ow - first_tile * M);
          for (int64_t i = 0; i < rows_here; ++i) {
            float* dst = yo + (run.ty * M + i) * s.ow + first_tile * M;
            if (pixels == W * M) {  // a whole vector of tiles: fixed trip counts, a vectorisable interleave
              for (int l = 0; l < W; ++l)
                for (int j = 0; j < M; ++j) dst[l * M + j] = lanes[i][j][l];
            } else {  // whole tiles, then the columns of a tile cut by the image's right edge
              const int64_t whole = pixels / M;
              for (int64_t l = 0; l < whole; ++l)
                for (int j = 0; j < M; ++j) dst[l * M + j] = lanes[i][j][l0 + l];
              for (int64_t p = whole * M; p < pixels; ++p) dst[p] = lanes[i][p - whole * M][l0 + whole];
            }
          }
        }
      }
    }
    s0 += block_vectors * W;
  }
}

// Output tile rows [ty_begin, ty_end) of image n. Blocks only as wide as the range needs (a
// range of one or two vectors of lanes splits and transforms no columns it never uses). The
// scratch is sized for the widest block (winograd_scratch_floats), which every narrower
// layout fits in.
template <class Ops, int M>
void winograd_rows(const WinogradArgs& g, int64_t n, int64_t ty_begin, int64_t ty_end, float* scratch) {
  constexpr int W = Ops::kWidth, NVMAX = max_block_vectors(W);
  const int64_t vectors = (range_lanes<M>(g.s, ty_begin, ty_end) + W - 1) / W;
  if (vectors <= 1) return winograd_rows_nv<Ops, M, 1>(g, n, ty_begin, ty_end, scratch);
  if (NVMAX == 2 || vectors == 2 || prefers_two_vector_blocks(g.s))
    return winograd_rows_nv<Ops, M, 2>(g, n, ty_begin, ty_end, scratch);
  winograd_rows_nv<Ops, M, NVMAX>(g, n, ty_begin, ty_end, scratch);
}

}  // namespace winograd_detail
}  // namespace irtrack

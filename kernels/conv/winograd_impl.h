// Winograd F(m x m, 3 x 3) convolution, written once over a vector-operations policy `Ops`
// and instantiated twice: with ScalarOps (one tile per "vector") as the scalar reference in
// winograd_reference.cpp, and with xsimd batches (tiles across lanes) per ISA in
// winograd_simd.cpp. Every lane performs the same operations in the same order as the scalar
// instantiation, so the two give the same bits.
//
// Per output tile row and block of tiles: input patches d (a x a, a = m + 2, zero outside the
// image) -> V = B^T d B; for each Winograd point xi: M[xi] = sum over ic (in order, fma) of
// U[xi][oc][ic] V[xi][ic]; Y = A^T M A; + bias; activation. U = G g G^T is prepared at load.
// Each transform entry is a sum over the non-zero coefficients in index order, each an fma.
#pragma once

#include <algorithm>
#include <cstdint>

#include "kernels/conv/winograd.h"

namespace irtrack {
namespace winograd_detail {

// B^T, A^T of F(2x2, 3x3) and F(4x4, 3x3) (Lavin & Gray), row-major.
constexpr float kBT2[4][4] = {{1, 0, -1, 0}, {0, 1, 1, 0}, {0, -1, 1, 0}, {0, 1, 0, -1}};
constexpr float kAT2[2][4] = {{1, 1, 1, 0}, {0, 1, -1, -1}};
constexpr float kBT4[6][6] = {{4, 0, -5, 0, 1, 0},  {0, -4, -4, 1, 1, 0}, {0, 4, -4, -1, 1, 0},
                              {0, -2, -1, 2, 1, 0}, {0, 2, -1, -2, 1, 0}, {0, 4, 0, -5, 0, 1}};
constexpr float kAT4[4][6] = {{1, 1, 1, 1, 1, 0}, {0, 1, -1, 2, -2, 0}, {0, 1, 1, 4, 4, 0}, {0, 1, -1, 8, -8, 1}};

template <int M>
constexpr float bt(int i, int j) {
  if constexpr (M == 2) return kBT2[i][j];
  else return kBT4[i][j];
}
template <int M>
constexpr float at(int i, int j) {
  if constexpr (M == 2) return kAT2[i][j];
  else return kAT4[i][j];
}

// out[i] = sum_j coef(i, j) * in[j * stride] over non-zero coefficients, in j order.
template <class Ops, int M, int Rows, int Cols, bool kOutput>
inline void transform_1d(const typename Ops::V* in, int in_stride, typename Ops::V* out, int out_stride) {
  using V = typename Ops::V;
  for (int i = 0; i < Rows; ++i) {
    V acc = Ops::set(0.0f);
    for (int j = 0; j < Cols; ++j) {
      const float c = kOutput ? at<M>(i, j) : bt<M>(i, j);
      if (c != 0.0f) acc = Ops::fma(Ops::set(c), in[j * in_stride], acc);
    }
    out[i * out_stride] = acc;
  }
}

// Splits kPhase * M consecutive floats into M phase rows: ph[q * kPhase + l] = src[l * M + q].
template <int M, int kPhase>
inline void split_phases(const float* src, float* ph) {
  for (int q = 0; q < M; ++q) {
    float* out = ph + q * kPhase;
    const float* in = src + q;
    for (int l = 0; l < kPhase; ++l) out[l] = in[l * M];
  }
}

// Prefetches the columns [x0, x0 + cols) of the A input rows from iy0 that lie inside the image.
constexpr int64_t kPrefetchAhead = 2;
template <int A, int Cols>
inline void prefetch_rows(const float* plane, const Conv2dShape& s, int64_t iy0, int64_t x0) {
  const int64_t lo = std::max<int64_t>(x0, 0), hi = std::min<int64_t>(x0 + Cols, s.iw);
  for (int r = 0; r < A; ++r) {
    const int64_t iy = iy0 + r;
    if (iy < 0 || iy >= s.ih || lo >= hi) continue;
    const float* row = plane + iy * s.iw;
    for (int64_t x = lo; x < hi; x += 16) __builtin_prefetch(row + x);
    __builtin_prefetch(row + hi - 1);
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

// Output tile rows [ty_begin, ty_end) of image n. Scratch: winograd_scratch_floats.
//
// Loop order, for cache reuse: per block of TB tiles, (1) every channel's patches are split
// into M phase rows (no per-element bounds checks) and transformed into V[xi][ic][TB];
// (2) per Winograd point xi, all output-channel blocks are multiplied with that point's
// V[xi] (a few KB, cache-resident) into M[xi][oc][TB]; (3) each output channel's tiles are
// transformed back and scattered into the output rows.
template <class Ops, int M>
void winograd_rows(const WinogradArgs& g, int64_t n, int64_t ty_begin, int64_t ty_end, float* scratch) {
  using V = typename Ops::V;
  constexpr int A = M + 2, P = A * A, W = Ops::kWidth, NV = 2, TB = NV * W, MR = Ops::kMr;
  constexpr int kPhase = TB + 2;      // floats per phase row (j / M <= 1 past the block)
  constexpr int kLine = kPhase * M;   // input columns split per row (>= TB * M + A read)
  const Conv2dShape& s = g.s;
  const int64_t tw = (s.ow + M - 1) / M, nb = (s.oc + MR - 1) / MR, ocp = nb * MR;
  const float* x_img = g.x + n * s.ic * s.ih * s.iw;
  float* vbuf = scratch;                                       // [P][ic][TB]
  float* mbuf = vbuf + static_cast<int64_t>(P) * s.ic * TB;    // [P][ocp][TB]
  float* line = mbuf + static_cast<int64_t>(P) * ocp * TB;     // [kLine]
  float* phase = line + kLine;                                 // [A][M][kPhase]
  for (int64_t ty = ty_begin; ty < ty_end; ++ty) {
    for (int64_t t0 = 0; t0 < tw; t0 += TB) {
      const int64_t cnt = std::min<int64_t>(TB, tw - t0);
      const int nv = cnt > W ? 2 : 1;
      const int64_t x0 = t0 * M - s.pad_left;  // input column of line[0]
      // Every column the block splits lies inside the row.
      const bool interior = x0 >= 0 && x0 + kLine <= s.iw;
      // (1) Input transform of every channel.
      for (int64_t c = 0; c < s.ic; ++c) {
        const float* xc = x_img + c * s.ih * s.iw;
        // The rows of a channel a few ahead: channels are a plane apart, too far for the
        // hardware prefetcher to follow.
        if (c + kPrefetchAhead < s.ic) prefetch_rows<A, kLine>(xc + kPrefetchAhead * s.ih * s.iw, s, ty * M - s.pad_top, x0);
        for (int r = 0; r < A; ++r) {
          const int64_t iy = ty * M + r - s.pad_top;
          float* ph = phase + r * M * kPhase;
          if (iy < 0 || iy >= s.ih) {
            std::fill(ph, ph + M * kPhase, 0.0f);
            continue;
          }
          const float* row = xc + iy * s.iw;
          // Phase q holds columns q, q + M, q + 2M, ... of the line (tile l's column j is
          // phase j % M, index l + j / M); tiles past cnt read zeros or the next tiles —
          // their results are never stored. Blocks wholly inside the row split it directly
          // (branch-free strided copies the compiler vectorises); edge blocks go through a
          // zero-padded copy of the line.
          const float* src = line;
          if (interior) {
            src = row + x0;
          } else {
            const int64_t lo = std::clamp<int64_t>(-x0, 0, kLine), hi = std::clamp<int64_t>(s.iw - x0, lo, kLine);
            std::fill(line, line + lo, 0.0f);
            std::copy(row + (x0 + lo), row + (x0 + hi), line + lo);
            std::fill(line + hi, line + kLine, 0.0f);
          }
          split_phases<M, kPhase>(src, ph);
        }
        for (int v = 0; v < nv; ++v) {
          V d[P], t[P], out[P];
          for (int r = 0; r < A; ++r)
            for (int j = 0; j < A; ++j)
              d[r * A + j] = Ops::load(phase + (r * M + j % M) * kPhase + j / M + v * W);
          for (int r = 0; r < A; ++r) transform_1d<Ops, M, A, A, false>(d + r * A, 1, t + r * A, 1);  // d B
          for (int col = 0; col < A; ++col) transform_1d<Ops, M, A, A, false>(t + col, A, out + col, A);  // B^T .
          for (int k = 0; k < P; ++k) Ops::store(vbuf + (k * s.ic + c) * TB + v * W, out[k]);
        }
      }
      // (2) The P products over ic (in order), every output-channel block.
      for (int k = 0; k < P; ++k) {
        const float* vk = vbuf + static_cast<int64_t>(k) * s.ic * TB;
        for (int64_t b = 0; b < nb; ++b) {
          const float* u = g.u + ((static_cast<int64_t>(k) * nb + b) * s.ic) * MR;
          float* out = mbuf + (k * ocp + b * MR) * TB;
          if (nv == 2) product_block<Ops, MR, 2, TB>(u, vk, s.ic, out, TB);
          else product_block<Ops, MR, 1, TB>(u, vk, s.ic, out, TB);
        }
      }
      // (3) Output transform, bias, activation, scatter of the valid pixels.
      const int64_t rows_here = std::min<int64_t>(M, s.oh - ty * M);
      for (int64_t oc = 0; oc < s.oc; ++oc) {
        float* yo = g.y + (n * s.oc + oc) * s.oh * s.ow;
        for (int v = 0; v < nv; ++v) {
          V mv[P], t[M * A], yv[M * M];
          for (int k = 0; k < P; ++k) mv[k] = Ops::load(mbuf + (k * ocp + oc) * TB + v * W);
          for (int col = 0; col < A; ++col) transform_1d<Ops, M, M, A, true>(mv + col, A, t + col, A);  // A^T .
          for (int r = 0; r < M; ++r) transform_1d<Ops, M, M, A, true>(t + r * A, 1, yv + r * M, 1);   // . A
          const int64_t first_tile = t0 + v * W;
          const int64_t tiles = std::min<int64_t>(W, t0 + cnt - first_tile);
          alignas(64) float lanes[M][16];
          for (int64_t i = 0; i < rows_here; ++i) {
            for (int j = 0; j < M; ++j) {
              V r = yv[i * M + j];
              if (g.bias) r = Ops::add(r, Ops::set(g.bias[oc]));
              Ops::store(lanes[j], Ops::act(g.act, r));
            }
            float* dst = yo + (ty * M + i) * s.ow + first_tile * M;
            const int64_t pixels = std::min<int64_t>(tiles * M, s.ow - first_tile * M);
            if (pixels == W * M) {  // full block: fixed trip counts, a vectorisable interleave
              for (int l = 0; l < W; ++l)
                for (int j = 0; j < M; ++j) dst[l * M + j] = lanes[j][l];
            } else {
              for (int64_t p = 0; p < pixels; ++p) dst[p] = lanes[p % M][p / M];
            }
          }
        }
      }
    }
  }
}

}  // namespace winograd_detail
}  // namespace irtrack

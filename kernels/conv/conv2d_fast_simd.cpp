// Fast convolution kernels with xsimd, compiled once per ISA (IRTRACK_ARCH); contract and
// order of operations in conv2d_fast.h.
#include <xsimd/xsimd.hpp>

#include <algorithm>
#include <cstring>
#include <type_traits>

#include "kernels/common/prefetch.h"
#include "kernels/common/simd_convert.h"
#include "kernels/common/simd_transpose.h"
#include "kernels/conv/conv2d_fast.h"
#include "kernels/eltwise/activation_simd.h"

namespace irtrack {
namespace {

using Arch = IRTRACK_ARCH;
using F = xsimd::batch<float, Arch>;
constexpr int kW = static_cast<int>(F::size);
// Output channels per register block: 8 x 2 vectors of accumulators fit AVX-512's 32
// registers; 4 x 2 fit the 16 of SSE/AVX2 (and NEON, conservatively).
constexpr int kMr = kW >= 16 ? 8 : 4;

[[gnu::always_inline]] inline F activate(Activation act, const F& v) { return activate_simd<Arch>(act, v); }

// Bias (when there is one, as the reference adds it only then), activation, store of `count`
// pixels (a partial block goes through a stack buffer) for `valid` output channels.
template <int NV>
inline void store_block(F (&acc)[kMr][NV], const float* bias, int64_t oc0, int64_t valid, Activation act, float* y,
                        int64_t plane, int64_t count) {
  alignas(64) float tmp[16];  // one vector at a time
  for (int64_t m = 0; m < valid; ++m) {
    float* dst = y + m * plane;
    for (int j = 0; j < NV; ++j) {
      F v = acc[m][j];
      if (bias) v = v + F(bias[oc0 + m]);
      v = activate(act, v);
      if (count >= static_cast<int64_t>((j + 1) * kW)) {
        v.store_unaligned(dst + j * kW);
      } else {
        v.store_aligned(tmp);
        const int64_t left = count - j * kW;
        for (int64_t i = 0; i < left; ++i) dst[j * kW + i] = tmp[i];
        break;
      }
    }
  }
}

// One register block over a panel: K = icg x kh x kw taps in order; rows whose input row is
// outside the image are skipped (the reference skips them too). Kernel row u of channel c is
// panel row (c * kh + slot[u]) with kSlots, else (c * kh + u) (a template flag: the plain
// layout keeps the compiler's strength-reduced row pointers, measurably faster on big panels).
template <int NV, bool kSlots>
inline void panel_block(const float* w, const float* panel, const int64_t* slot, int64_t icg, int64_t kh, int64_t kw,
                        int64_t phases, int64_t len, const int64_t* tap_off, const bool* row_ok, int64_t ox0,
                        F (&acc)[kMr][NV]) {
  for (int m = 0; m < kMr; ++m)
    for (int j = 0; j < NV; ++j) acc[m][j] = F(0.0f);
  for (int64_t c = 0; c < icg; ++c)
    for (int64_t u = 0; u < kh; ++u) {
      if (!row_ok[u]) {
        w += kw * kMr;
        continue;
      }
      const float* row = panel + (c * kh + (kSlots ? slot[u] : u)) * phases * len + ox0;
      for (int64_t v = 0; v < kw; ++v, w += kMr) {
        F xv[NV];
        for (int j = 0; j < NV; ++j) xv[j] = F::load_unaligned(row + tap_off[v] + j * kW);
        for (int m = 0; m < kMr; ++m) {
          const F wv(w[m]);
          for (int j = 0; j < NV; ++j) acc[m][j] = simd::fma_exact<Arch>(wv, xv[j], acc[m][j]);
        }
      }
    }
}

// dst[j] = from[S * j] for j < n.
template <int S>
inline void copy_every(float* dst, const float* from, int64_t n) {
  for (int64_t j = 0; j < n; ++j) dst[j] = from[S * j];
}

// The zero-padded, stride-deinterleaved copy of one input row `src`: `phases` (stride_w)
// panel rows of len floats; index j of phase p holds input column p + stride * j - pad_left,
// or 0 outside the image.
void build_panel_row(const Conv2dShape& s, const float* src, int64_t len, float* dst_row) {
  const int64_t phases = s.stride_w;
  for (int64_t p = 0; p < phases; ++p) {
    float* dst = dst_row + p * len;
    if (phases == 1) {
      // Contiguous: zeros, the row, zeros.
      const int64_t lead = std::min<int64_t>(s.pad_left, len);
      std::fill(dst, dst + lead, 0.0f);
      const int64_t n = std::min<int64_t>(s.iw, len - lead);
      std::memcpy(dst + lead, src, static_cast<size_t>(std::max<int64_t>(n, 0)) * sizeof(float));
      std::fill(dst + lead + std::max<int64_t>(n, 0), dst + len, 0.0f);
      continue;
    }
    // Strided: index j holds column p + phases * j - pad_left. The in-image range of j is
    // copied branch-free (a loop the compiler vectorises), the rest is zero.
    const int64_t c0 = p - s.pad_left;  // column of j = 0
    const int64_t j_lo = std::min<int64_t>(len, c0 >= 0 ? 0 : (-c0 + phases - 1) / phases);
    const int64_t j_hi = std::max<int64_t>(j_lo, std::min<int64_t>(len, s.iw - c0 > 0 ? (s.iw - c0 + phases - 1) / phases : 0));
    std::fill(dst, dst + j_lo, 0.0f);
    const float* from = src + (c0 + phases * j_lo);
    switch (phases) {  // the strides the models use, as constants the compiler vectorises
      case 2: copy_every<2>(dst + j_lo, from, j_hi - j_lo); break;
      case 4: copy_every<4>(dst + j_lo, from, j_hi - j_lo); break;
      case 8: copy_every<8>(dst + j_lo, from, j_hi - j_lo); break;
      default:
        for (int64_t j = j_lo; j < j_hi; ++j) dst[j] = from[phases * (j - j_lo)];
    }
    std::fill(dst + j_hi, dst + len, 0.0f);
  }
}

// The panel of output row oy: for channels [c_begin, c_begin + channels) and kernel rows u,
// panel row ((c * kh + u) * phases + p) is build_panel_row of input row iy(u) (rows outside
// the image are left as they are: the kernels skip them).
void build_panel(const Conv2dShape& s, const float* x_img, int64_t c_begin, int64_t channels, int64_t oy,
                 int64_t len, float* panel) {
  for (int64_t c = 0; c < channels; ++c)
    for (int64_t u = 0; u < s.kh; ++u) {
      const int64_t iy = oy * s.stride_h - s.pad_top + u * s.dil_h;
      if (iy < 0 || iy >= s.ih) continue;
      build_panel_row(s, x_img + ((c_begin + c) * s.ih + iy) * s.iw, len, panel + (c * s.kh + u) * s.stride_w * len);
    }
}

// The depthwise kernels' panel rows of one channel, by input row: consecutive output rows
// share kernel rows (kh - 1 of them at stride 1), so each input row is de-interleaved once
// per channel and row range instead of once per kernel row that reads it.
class PanelRowCache {
 public:
  PanelRowCache(const Conv2dShape& s, const float* x_img, int64_t len, float* slots)
      : s_(s), x_img_(x_img), len_(len), slots_(slots) {}
  void start_channel(int64_t c) {
    channel_ = c;
    for (int64_t i = 0; i < s_.kh; ++i) row_[i] = -1;
  }
  // rows[u] = the panel row (all phases) of input row iy[u], for the u with ok[u]. The kh
  // slots hold the last output row's rows; a missing row takes a slot no current row uses.
  void fetch(const int64_t* iy, const bool* ok, const float** rows) {
    bool used[16] = {};
    bool found[16] = {};
    for (int64_t u = 0; u < s_.kh; ++u)
      for (int64_t i = 0; ok[u] && i < s_.kh; ++i)
        if (row_[i] == iy[u]) {
          rows[u] = slot(i);
          used[i] = found[u] = true;
        }
    for (int64_t u = 0; u < s_.kh; ++u) {
      if (!ok[u] || found[u]) continue;
      int64_t i = 0;
      while (used[i]) ++i;
      used[i] = true;
      row_[i] = iy[u];
      build_panel_row(s_, x_img_ + (channel_ * s_.ih + iy[u]) * s_.iw, len_, slot(i));
      rows[u] = slot(i);
    }
  }

 private:
  float* slot(int64_t i) { return slots_ + i * s_.stride_w * len_; }
  const Conv2dShape& s_;
  const float* x_img_;
  int64_t len_;
  float* slots_;
  int64_t channel_ = -1;
  int64_t row_[16];
};

// Pixel vectors per register block of the direct kernel: 3 where 32 registers hold 8 x 3
// accumulators, else 2.
constexpr int kDirectNv = kW >= 16 ? 3 : 2;

// One NV-vector block of output pixels from ox0 for output channels [oc0, oc0 + valid).
template <int NV>
inline void direct_block(const Conv2dFastArgs& a, const float* w, const float* panel, const int64_t* slot, int64_t len,
                         const int64_t* tap_off, const bool* row_ok, int64_t ox0, int64_t oc0, int64_t valid, float* y,
                         int64_t plane, int64_t count) {
  const Conv2dShape& s = a.s;
  F acc[kMr][NV];
  if (slot) panel_block<NV, true>(w, panel, slot, s.ic / s.groups, s.kh, s.kw, s.stride_w, len, tap_off, row_ok, ox0, acc);
  else panel_block<NV, false>(w, panel, nullptr, s.ic / s.groups, s.kh, s.kw, s.stride_w, len, tap_off, row_ok, ox0, acc);
  store_block<NV>(acc, a.bias, oc0, valid, a.act, y + ox0, plane, count);
}

void rows(const Conv2dFastArgs& a, int64_t n, int64_t row_begin, int64_t row_end, float* panel) {
  const Conv2dShape& s = a.s;
  const int64_t icg = s.ic / s.groups, ocg = s.oc / s.groups, k = icg * s.kh * s.kw;
  const int64_t nb = (ocg + kMr - 1) / kMr, plane = s.oh * s.ow, len = a.panel_len;
  int64_t tap_off[16];
  for (int64_t v = 0; v < s.kw; ++v) tap_off[v] = ((v * s.dil_w) % s.stride_w) * len + (v * s.dil_w) / s.stride_w;
  const float* x_img = a.x + n * s.ic * s.ih * s.iw;
  // One group, undilated rows: the kh input rows of an output row are consecutive, so input
  // row iy can live in panel slot iy mod kh and stay there for the next output rows that read
  // it — each input row is de-interleaved once instead of once per kernel row. The slot
  // lookup costs a little per kernel row of every register block, so only where the builds
  // saved outweigh it (bench_kernels): up to 128 output channels (16 blocks) and a 256 KB
  // panel — 3x3 s2 64 -> 64 at 128x160 (150 KB) 2.9 -> 2.3 ms; 128 -> 256 at 32x40 and the
  // big 256-channel panels were 7-10 % slower with slots.
  const bool keep_rows = s.groups == 1 && s.dil_h == 1 && ocg <= 128 && icg * s.kh * s.stride_w * len * 4 <= (256 << 10);
  int64_t slot_row[16];  // the input row each slot holds (keep_rows)
  for (int64_t i = 0; i < s.kh; ++i) slot_row[i] = -1;
  for (int64_t oy = row_begin; oy < row_end; ++oy) {
    bool row_ok[16];
    int64_t slot[16];
    for (int64_t u = 0; u < s.kh; ++u) {
      const int64_t iy = oy * s.stride_h - s.pad_top + u * s.dil_h;
      row_ok[u] = iy >= 0 && iy < s.ih;
      slot[u] = u;
      if (keep_rows && row_ok[u]) {
        slot[u] = iy % s.kh;
        if (slot_row[slot[u]] != iy) {
          for (int64_t c = 0; c < icg; ++c)
            build_panel_row(s, x_img + (c * s.ih + iy) * s.iw, len, panel + (c * s.kh + slot[u]) * s.stride_w * len);
          slot_row[slot[u]] = iy;
        }
      }
    }
    // The input rows the next output row will build its panel from, into L2 while this row
    // computes: ic rows a plane apart, each a few lines, which the hardware prefetcher does
    // not follow. perf over the models' three largest stride-2 layers: the panel builds,
    // waiting on those loads, 24 % of the time without, 18 % with (64 -> 64 at 128x160:
    // -6 % min / -7 % median over 10 alternating rounds of bench_kernels).
    if (oy + 1 < row_end)
      for (int64_t u = 0; u < s.kh; ++u) {
        const int64_t iy = (oy + 1) * s.stride_h - s.pad_top + u * s.dil_h;
        if (iy < 0 || iy >= s.ih || (keep_rows && slot_row[iy % s.kh] == iy)) continue;
        for (int64_t c = 0; c < s.ic; ++c) {
          const float* row = x_img + (c * s.ih + iy) * s.iw;
          prefetch_span<2>(row, row + s.iw);
        }
      }
    for (int64_t g = 0; g < s.groups; ++g) {
      if (!keep_rows) build_panel(s, x_img, g * icg, icg, oy, len, panel);
      for (int64_t b = 0; b < nb; ++b) {
        const float* w = a.w + (g * nb + b) * k * kMr;
        const int64_t oc0 = g * ocg + b * kMr, valid = std::min<int64_t>(kMr, ocg - b * kMr);
        float* y = a.y + (n * s.oc + oc0) * plane + oy * s.ow;
        for (int64_t ox0 = 0; ox0 < s.ow;) {
          // Pixel blocks of up to kDirectNv vectors: 3 on 16-lane ISAs (24 accumulators, more
          // fmas per load), except that 4 vectors left go as 2 + 2 rather than 3 + 1.
          const int64_t left = (s.ow - ox0 + kW - 1) / kW;
          const int nv = left >= kDirectNv && !(kDirectNv == 3 && left == 4) ? kDirectNv : (left >= 2 ? 2 : 1);
          const int64_t count = std::min<int64_t>(nv * kW, s.ow - ox0);
          const int64_t* slots = keep_rows ? slot : nullptr;
          if (nv == 3) direct_block<kDirectNv>(a, w, panel, slots, len, tap_off, row_ok, ox0, oc0, valid, y, plane, count);
          else if (nv == 2) direct_block<2>(a, w, panel, slots, len, tap_off, row_ok, ox0, oc0, valid, y, plane, count);
          else direct_block<1>(a, w, panel, slots, len, tap_off, row_ok, ox0, oc0, valid, y, plane, count);
          ox0 += nv * kW;
        }
      }
    }
  }
}

// 1x1: the input plane is the panel; K = ic in order.
template <int NV>
inline void pointwise_block(const float* w, const float* x, int64_t stride, int64_t ic, F (&acc)[kMr][NV]) {
  for (int m = 0; m < kMr; ++m)
    for (int j = 0; j < NV; ++j) acc[m][j] = F(0.0f);
  for (int64_t c = 0; c < ic; ++c, w += kMr) {
    F xv[NV];
    for (int j = 0; j < NV; ++j) xv[j] = F::load_unaligned(x + c * stride + j * kW);
    for (int m = 0; m < kMr; ++m) {
      const F wv(w[m]);
      for (int j = 0; j < NV; ++j) acc[m][j] = simd::fma_exact<Arch>(wv, xv[j], acc[m][j]);
    }
  }
}

// Pixels per 1x1 block: 3 vectors where 8 x 3 accumulators fit the registers (AVX-512's 32),
// else 2 — fewer weight broadcasts per fma. The same per-output order either way.
constexpr int kPwNv = kW >= 16 ? 3 : 2;
// 1x1s with at most this many input channels run one output-channel block at a time over
// chunks of this many pixel blocks (pointwise_range).
constexpr int64_t kPwOcOuterMaxIc = 32;
constexpr int64_t kPwChunkBlocks = 16;

template <int NV>
inline void pointwise_store(const Conv2dFastArgs& a, const float* w, const float* src, int64_t stride, int64_t oc0,
                            int64_t valid, float* y, int64_t plane, int64_t count) {
  F acc[kMr][NV];
  pointwise_block<NV>(w, src, stride, a.s.ic, acc);
  store_block<NV>(acc, a.bias, oc0, valid, a.act, y, plane, count);
}

// Pixels [q, q + count) of every input channel copied into tail ([ic][block], zero-padded),
// so that a partial pixel block's loads never read past the tensor.
inline void copy_partial_block(const float* x_img, int64_t x_stride, int64_t ic, int64_t q, int64_t count,
                               int64_t block, float* tail) {
  for (int64_t c = 0; c < ic; ++c) {
    std::fill(tail + c * block, tail + (c + 1) * block, 0.0f);
    std::memcpy(tail + c * block, x_img + c * x_stride + q, static_cast<size_t>(count) * sizeof(float));
  }
}

// One register block of `count` (1 .. kPwNv * kW) pixels, with as few vectors as cover them.
inline void pointwise_store_count(const Conv2dFastArgs& a, const float* w, const float* src, int64_t stride,
                                  int64_t oc0, int64_t valid, float* y, int64_t plane, int64_t count) {
  if (count > 2 * kW) pointwise_store<kPwNv>(a, w, src, stride, oc0, valid, y, plane, count);
  else if (count > kW) pointwise_store<2>(a, w, src, stride, oc0, valid, y, plane, count);
  else pointwise_store<1>(a, w, src, stride, oc0, valid, y, plane, count);
}

// Pixels [p_begin, p_end) of one image: input channel c at x_img + c * x_stride, output
// channel o at y_img + o * y_stride (the plane, or a row buffer of the fused depthwise pair).
void pointwise_range(const Conv2dFastArgs& a, const float* x_img, int64_t x_stride, float* y_img, int64_t y_stride,
                     int64_t p_begin, int64_t p_end, float* tail) {
  const Conv2dShape& s = a.s;
  constexpr int64_t kBlock = kPwNv * kW;
  const int64_t nb = (s.oc + kMr - 1) / kMr;
  int64_t q = p_begin;
  if (s.oc == 1) {
    // One output channel (a head's class map for one class): a register block of kMr
    // channels would be 1/kMr useful, so whole blocks of kOneNv vectors of pixels run with one
    // accumulator each — the same fma order per pixel. The rest takes the general loop.
    constexpr int kOneNv = 8;
    for (; q + kOneNv * kW <= p_end; q += kOneNv * kW) {
      F acc[kOneNv];
      for (int j = 0; j < kOneNv; ++j) acc[j] = F(0.0f);
      for (int64_t c = 0; c < s.ic; ++c) {
        const F wv(a.w[c * kMr]);  // packed [block 0][c][kMr], channel 0
        const float* x = x_img + c * x_stride + q;
        for (int j = 0; j < kOneNv; ++j) acc[j] = simd::fma_exact<Arch>(wv, F::load_unaligned(x + j * kW), acc[j]);
      }
      for (int j = 0; j < kOneNv; ++j) {
        if (a.bias) acc[j] = acc[j] + F(a.bias[0]);
        activate(a.act, acc[j]).store_unaligned(y_img + q + j * kW);
      }
    }
    // Then whole vectors one at a time (the general loop would compute kMr channels for one).
    for (; q + kW <= p_end; q += kW) {
      F acc(0.0f);
      for (int64_t c = 0; c < s.ic; ++c)
        acc = simd::fma_exact<Arch>(F(a.w[c * kMr]), F::load_unaligned(x_img + c * x_stride + q), acc);
      if (a.bias) acc = acc + F(a.bias[0]);
      activate(a.act, acc).store_unaligned(y_img + q);
    }
  }
  if (s.ic <= kPwOcOuterMaxIc && nb > 1) {
    // Few input channels to many outputs (the AFPN's 16 -> 256 at P2): the output is the
    // traffic. With every output-channel block per pixel block, the stores went to all oc
    // planes at once (256 write streams); here one block of kMr planes at a time runs over a
    // chunk of pixels (whose few input rows stay in L1 / L2 across the blocks). The same
    // operations per output.
    for (; q < p_end; q += kPwChunkBlocks * kBlock) {
      const int64_t q_end = std::min(p_end, q + kPwChunkBlocks * kBlock);
      const int64_t whole_end = q + (q_end - q) / kBlock * kBlock;
      const int64_t rest = q_end - whole_end;  // a partial last block: copied once for every oc block
      if (rest > 0) copy_partial_block(x_img, x_stride, s.ic, whole_end, rest, kBlock, tail);
      for (int64_t b = 0; b < nb; ++b) {
        const int64_t oc0 = b * kMr, valid = std::min<int64_t>(kMr, s.oc - oc0);
        const float* w = a.w + b * s.ic * kMr;
        for (int64_t qq = q; qq < whole_end; qq += kBlock)
          pointwise_store<kPwNv>(a, w, x_img + qq, x_stride, oc0, valid, y_img + oc0 * y_stride + qq, y_stride, kBlock);
        if (rest > 0)
          pointwise_store_count(a, w, tail, kBlock, oc0, valid, y_img + oc0 * y_stride + whole_end, y_stride, rest);
      }
    }
    return;
  }
  for (; q < p_end; q += kBlock) {
    const int64_t count = std::min<int64_t>(kBlock, p_end - q);
    const float* src = x_img + q;
    int64_t stride = x_stride;
    if (count < kBlock) {
      copy_partial_block(x_img, x_stride, s.ic, q, count, kBlock, tail);
      src = tail;
      stride = kBlock;
    }
    // The input two blocks ahead into L2, a slice of its channels before each output-channel
    // block: a block's ic rows of kBlock pixels, a plane apart, are more streams than the
    // hardware prefetcher follows (256 -> 256 on 1 x 6144 planes 145-162 -> 166-169 GFLOP/s
    // in three runs with a throwaway switch, one block ahead or into L1 less; at 128x160
    // -4 % min / -3 % median over 15 alternating rounds of bench_kernels).
    const float* ahead = q + 3 * kBlock <= p_end ? x_img + q + 2 * kBlock : nullptr;
    const int64_t ahead_channels = (s.ic + nb - 1) / nb;
    for (int64_t b = 0; b < nb; ++b) {
      if (ahead)
        for (int64_t c = b * ahead_channels; c < std::min(s.ic, (b + 1) * ahead_channels); ++c)
          prefetch_span<2>(ahead + c * x_stride, ahead + c * x_stride + kBlock);
      const int64_t oc0 = b * kMr, valid = std::min<int64_t>(kMr, s.oc - oc0);
      const float* w = a.w + b * s.ic * kMr;
      pointwise_store_count(a, w, src, stride, oc0, valid, y_img + oc0 * y_stride + q, y_stride, count);
    }
  }
}

void pointwise(const Conv2dFastArgs& a, int64_t n, int64_t p_begin, int64_t p_end, float* tail) {
  const int64_t plane = a.s.oh * a.s.ow;
  pointwise_range(a, a.x + n * a.s.ic * plane, plane, a.y + n * a.s.oc * plane, plane, p_begin, p_end, tail);
}

// The depthwise taps of NV vectors of output pixels from ox0: K = kh x kw in order, rows
// outside the image skipped (as the reference skips them); rows[u] is kernel row u's panel row.
template <int NV>
inline void depthwise_sum(const Conv2dShape& s, const float* const* rows, const float* w, const bool* row_ok,
                          const int64_t* tap_off, int64_t ox0, F (&acc)[NV]) {
  for (int j = 0; j < NV; ++j) acc[j] = F(0.0f);
  for (int64_t u = 0; u < s.kh; ++u) {
    if (!row_ok[u]) continue;
    const float* row = rows[u] + ox0;
    for (int64_t v = 0; v < s.kw; ++v) {
      const F wv(w[u * s.kw + v]);
      for (int j = 0; j < NV; ++j) acc[j] = simd::fma_exact<Arch>(wv, F::load_unaligned(row + tap_off[v] + j * kW), acc[j]);
    }
  }
}

// Depthwise, output row oy of channel c of image n into y_row (ow floats): the channel's
// panel, weights as given [c][kh][kw].
void depthwise_row(const Conv2dFastArgs& a, int64_t c, int64_t oy, const int64_t* tap_off, PanelRowCache* cache,
                   float* y_row) {
  const Conv2dShape& s = a.s;
  const float* w = a.w + c * s.kh * s.kw;
  bool row_ok[16];
  int64_t iy[16];
  const float* rows[16] = {};
  for (int64_t u = 0; u < s.kh; ++u) {
    iy[u] = oy * s.stride_h - s.pad_top + u * s.dil_h;
    row_ok[u] = iy[u] >= 0 && iy[u] < s.ih;
  }
  cache->fetch(iy, row_ok, rows);
  // Four vectors at a time: four independent fma chains (a 9-tap chain alone waits on the
  // fma latency every tap), then their activations side by side; the rest one at a time.
  constexpr int kDwNv = 4;
  int64_t ox0 = 0;
  for (; ox0 + kDwNv * kW <= s.ow; ox0 += kDwNv * kW) {
    F acc[kDwNv];
    depthwise_sum<kDwNv>(s, rows, w, row_ok, tap_off, ox0, acc);
    for (int j = 0; j < kDwNv; ++j) {
      if (a.bias) acc[j] = acc[j] + F(a.bias[c]);
      activate(a.act, acc[j]).store_unaligned(y_row + ox0 + j * kW);
    }
  }
  alignas(64) float tmp[16];
  for (; ox0 < s.ow; ox0 += kW) {
    F acc[1];
    depthwise_sum<1>(s, rows, w, row_ok, tap_off, ox0, acc);
    if (a.bias) acc[0] = acc[0] + F(a.bias[c]);
    const F out = activate(a.act, acc[0]);
    const int64_t count = std::min<int64_t>(kW, s.ow - ox0);
    if (count == kW) {
      out.store_unaligned(y_row + ox0);
    } else {
      out.store_aligned(tmp);
      for (int64_t i = 0; i < count; ++i) y_row[ox0 + i] = tmp[i];
    }
  }
}

// Depthwise 3x3, stride 1, padding 1, undilated, output as wide as the input (every
// depthwise layer of the models' heads): the taps come from the input rows themselves. The
// panel path copies each input row per channel first, and at the models' widths those copies
// and their bookkeeping cost more than the fmas. A row's first vector (from column 0) and a
// whole last vector get the column past the row's end by a lane shift with a zero shifted in
// (simd::shift_up_zero / shift_down_zero); a partial last one loads in place, the lanes past
// the row zeroed, where those loads stay inside the input; any other vector whose taps reach
// past the row (a row narrower than a vector, the input's very last row) reads a
// zero-extended copy of its kW + 2 columns. Same taps in the same order, the same zeros and
// the same skipped rows as depthwise_row, so the same bits. (Moved into a header of templates
// on the architecture, the same code ran 15-20 % slower; kept here.) conv2d_depthwise3x3_same
// says which layers these are.
//
// The 9 taps of NV vectors: rows[u] is kernel row u's input row (null outside the image, its
// taps skipped, unless kAllRows says none is), rows[u][off + v + j * kW + lane] tap (u, v) of
// lane `lane` of vector j; wv the 9 weights, broadcast once per output row.
template <int NV, bool kAllRows>
inline void depthwise3x3_sum(const float* const* rows, int64_t off, const F* wv, F (&acc)[NV]) {
  for (int j = 0; j < NV; ++j) acc[j] = F(0.0f);
  for (int u = 0; u < 3; ++u) {
    if (!kAllRows && !rows[u]) continue;
    const float* r = rows[u] + off;
    for (int v = 0; v < 3; ++v)
      for (int j = 0; j < NV; ++j) acc[j] = simd::fma_exact<Arch>(wv[u * 3 + v], F::load_unaligned(r + v + j * kW), acc[j]);
  }
}

// Bias, activation and store of NV vectors of channel c from y (the last `count` pixels
// of a partial vector through a stack buffer).
template <int NV>
inline void depthwise_store(const Conv2dFastArgs& a, int64_t c, F (&acc)[NV], float* y, int64_t count) {
  for (int j = 0; j < NV; ++j) {
    if (a.bias) acc[j] = acc[j] + F(a.bias[c]);
    const F out = activate(a.act, acc[j]);
    if (count >= (j + 1) * kW) {
      out.store_unaligned(y + j * kW);
    } else {
      alignas(64) float tmp[kW];
      out.store_aligned(tmp);
      for (int64_t i = 0; i < count - j * kW; ++i) y[j * kW + i] = tmp[i];
    }
  }
}

// ext[i] = column ox0 - 1 + i of an input row of width w, for i < kW + 2, 0 outside [0, w).
inline void depthwise3x3_edge_columns(const float* row, int64_t ox0, int64_t w, float* ext) {
  for (int i = 0; i < kW + 2; ++i) ext[i] = 0.0f;
  const int64_t lo = std::max<int64_t>(0, ox0 - 1), hi = std::min<int64_t>(w, ox0 + kW + 1);
  std::memcpy(ext + (lo - (ox0 - 1)), row + lo, static_cast<size_t>(hi - lo) * sizeof(float));
}

// The accumulators of one output vector of a row from its three input rows (rows[u] null
// outside the image, its taps skipped unless kAllRows says none is), tap by tap as
// depthwise3x3_sum: the first vector (from column 0: column -1 from a lane shift of the loaded
// vector), a whole last vector (the column past the row from a lane shift), a partial last
// vector (from ox0 >= 1, count < kW columns, loads inside the input: the right taps' lanes from
// column ow on zeroed — lane count - 1 needs the zero past the row, the lanes from count on
// read the next row's values, never stored), and any other vector whose taps reach past the
// row (a zero-extended copy of its columns ox0 - 1 .. ox0 + kW).
template <bool kAllRows>
inline F depthwise3x3_first(const float* const* rows, const F* wv) {
  F acc(0.0f);
  for (int u = 0; u < 3; ++u) {
    if (!kAllRows && !rows[u]) continue;
    const F mid = F::load_unaligned(rows[u]);
    acc = simd::fma_exact<Arch>(wv[u * 3], simd::shift_up_zero<Arch>(mid), acc);
    acc = simd::fma_exact<Arch>(wv[u * 3 + 1], mid, acc);
    acc = simd::fma_exact<Arch>(wv[u * 3 + 2], F::load_unaligned(rows[u] + 1), acc);
  }
  return acc;
}

template <bool kAllRows>
inline F depthwise3x3_last(const float* const* rows, const F* wv, int64_t ox0) {
  F acc(0.0f);
  for (int u = 0; u < 3; ++u) {
    if (!kAllRows && !rows[u]) continue;
    const F mid = F::load_unaligned(rows[u] + ox0);
    acc = simd::fma_exact<Arch>(wv[u * 3], F::load_unaligned(rows[u] + ox0 - 1), acc);
    acc = simd::fma_exact<Arch>(wv[u * 3 + 1], mid, acc);
    acc = simd::fma_exact<Arch>(wv[u * 3 + 2], simd::shift_down_zero<Arch>(mid), acc);
  }
  return acc;
}

template <bool kAllRows>
inline F depthwise3x3_partial(const float* const* rows, const F* wv, int64_t ox0, int64_t count) {
  alignas(64) static constexpr float kLane[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
  const auto inside = F::load_aligned(kLane) < F(static_cast<float>(count - 1));
  F acc(0.0f);
  for (int u = 0; u < 3; ++u) {
    if (!kAllRows && !rows[u]) continue;
    const float* r = rows[u] + ox0;
    acc = simd::fma_exact<Arch>(wv[u * 3], F::load_unaligned(r - 1), acc);
    acc = simd::fma_exact<Arch>(wv[u * 3 + 1], F::load_unaligned(r), acc);
    acc = simd::fma_exact<Arch>(wv[u * 3 + 2], xsimd::select(inside, F::load_unaligned(r + 1), F(0.0f)), acc);
  }
  return acc;
}

template <bool kAllRows>
inline F depthwise3x3_edge(const float* const* rows, const F* wv, int64_t ox0, int64_t ow) {
  alignas(64) float ext[3][kW + 2];
  const float* er[3];
  for (int u = 0; u < 3; ++u) {
    er[u] = rows[u] ? ext[u] : nullptr;
    if (rows[u]) depthwise3x3_edge_columns(rows[u], ox0, ow, ext[u]);
  }
  F acc[1];
  depthwise3x3_sum<1, kAllRows>(er, 0, wv, acc);
  return acc[0];
}

// The row's last vector, from ox0 (ox0 < ow <= ox0 + kW): whole, partial with its loads inside
// the input (x_end: where the readable input ends), or through the zero-extended copy.
template <bool kAllRows>
inline F depthwise3x3_tail(const float* const* rows, const F* wv, int64_t ox0, int64_t ow, const float* x_end) {
  if (ox0 + kW == ow) return depthwise3x3_last<kAllRows>(rows, wv, ox0);
  bool inside = ox0 >= 1;
  for (int u = 0; u < 3; ++u)
    if (rows[u] && rows[u] + ox0 + 1 + kW > x_end) inside = false;
  if (inside) return depthwise3x3_partial<kAllRows>(rows, wv, ox0, ow - ox0);
  return depthwise3x3_edge<kAllRows>(rows, wv, ox0, ow);
}

// A row of NV vectors (kW < ow <= NV kW, NV <= 4): all NV accumulators first, then their bias,
// activation and stores together. One vector at a time, each vector's SiLU (18 dependent
// instructions ending in a division) waited for the one before: on the rows of 40 and 20 columns of
// P4 and P5 (AVX-512) most of the row's time (docs/performance-log.md, eighteenth session). Five
// vectors (P3's 80 columns) measured no faster this way. Not inlined into depthwise3x3_row_taps:
// with the partial vector inlined there, the wide rows ran 10-20 % slower in one A/B.
template <bool kAllRows, int NV>
[[gnu::noinline]] void depthwise3x3_short_row(const Conv2dFastArgs& a, int64_t c, const float* const* rows,
                                              const F* wv, float* y_row, const float* x_end) {
  const int64_t ow = a.s.ow;
  F acc[NV];
  acc[0] = depthwise3x3_first<kAllRows>(rows, wv);
  if constexpr (NV > 2) {
    F mid[NV - 2];
    depthwise3x3_sum<NV - 2, kAllRows>(rows, kW - 1, wv, mid);
    for (int j = 0; j < NV - 2; ++j) acc[j + 1] = mid[j];
  }
  acc[NV - 1] = depthwise3x3_tail<kAllRows>(rows, wv, (NV - 1) * kW, ow, x_end);
  depthwise_store<NV>(a, c, acc, y_row, ow);
}

// The vectors of one output row of channel c from its three input rows (see depthwise3x3_sum);
// x_end: the end of the readable input (the image's last channel ends there).
template <bool kAllRows>
inline void depthwise3x3_row_taps(const Conv2dFastArgs& a, int64_t c, const float* const* rows, const F* wv,
                                  float* y_row, const float* x_end) {
  const int64_t ow = a.s.ow;
  if (ow <= kW) {
    F acc[1] = {depthwise3x3_edge<kAllRows>(rows, wv, 0, ow)};
    depthwise_store<1>(a, c, acc, y_row, ow);
    return;
  }
  switch ((ow + kW - 1) / kW) {
    case 2: return depthwise3x3_short_row<kAllRows, 2>(a, c, rows, wv, y_row, x_end);
    case 3: return depthwise3x3_short_row<kAllRows, 3>(a, c, rows, wv, y_row, x_end);
    case 4: return depthwise3x3_short_row<kAllRows, 4>(a, c, rows, wv, y_row, x_end);
    default: break;
  }
  {
    F acc[1] = {depthwise3x3_first<kAllRows>(rows, wv)};
    depthwise_store<1>(a, c, acc, y_row, kW);
  }
  // Inside: a vector from ox0 reads columns ox0 - 1 .. ox0 + kW. Four vectors at a time for
  // four independent fma chains, then one at a time.
  constexpr int kDwNv = 4;
  int64_t ox0 = kW;
  for (; ox0 + kDwNv * kW < ow; ox0 += kDwNv * kW) {
    F acc[kDwNv];
    depthwise3x3_sum<kDwNv, kAllRows>(rows, ox0 - 1, wv, acc);
    depthwise_store<kDwNv>(a, c, acc, y_row + ox0, kDwNv * kW);
  }
  for (; ox0 + kW < ow; ox0 += kW) {
    F acc[1];
    depthwise3x3_sum<1, kAllRows>(rows, ox0 - 1, wv, acc);
    depthwise_store<1>(a, c, acc, y_row + ox0, kW);
  }
  F acc[1] = {depthwise3x3_tail<kAllRows>(rows, wv, ox0, ow, x_end)};
  depthwise_store<1>(a, c, acc, y_row + ox0, ow - ox0);
}

// Output row oy of channel c (input plane x_chan) into y_row.
void depthwise3x3_row(const Conv2dFastArgs& a, int64_t c, int64_t oy, const float* x_chan, float* y_row,
                      const float* x_end) {
  const Conv2dShape& s = a.s;
  const float* w = a.w + c * 9;
  const float* rows[3];
  for (int u = 0; u < 3; ++u) {
    const int64_t iy = oy - 1 + u;
    rows[u] = iy >= 0 && iy < s.ih ? x_chan + iy * s.iw : nullptr;
  }
  F wv[9];
  for (int k = 0; k < 9; ++k) wv[k] = F(w[k]);
  if (rows[0] && rows[2]) depthwise3x3_row_taps<true>(a, c, rows, wv, y_row, x_end);
  else depthwise3x3_row_taps<false>(a, c, rows, wv, y_row, x_end);
}

// Column masks of a vector of flat positions in a plane of rows of w: col holds each lane's
// column; advance moves it kW positions on (reps = ceil(kW / w) wraps at most).
struct FlatColumns {
  F col;
  F width;
  int reps;
  void advance() {
    col = col + F(static_cast<float>(kW));
    for (int k = 0; k < reps; ++k) col = xsimd::select(col >= width, col - width, col);
  }
};

// The 9 taps of one vector of flat positions from `at` (lane l at position at + l of a plane of
// rows of w: tap (u, v) at src[at + l + (u - 1) * w + v - 1]), in depthwise3x3_sum's order: the
// left (right) taps of lanes in column 0 (w - 1) are zeros, as there; with kRowMasks, lanes
// before position `first_ok` (from `end_ok` on) keep their sums over kernel row 0 (row 2) — the
// rows beyond the image, skipped.
template <bool kRowMasks>
inline F depthwise3x3_flat_taps(const float* src, int64_t at, int64_t w, const F* wv, const F& col, const F& width,
                                float first_ok = 0.0f, float end_ok = 0.0f) {
  alignas(64) static constexpr float kLane[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
  const auto left_ok = col != F(0.0f), right_ok = col != width - F(1.0f);
  const F zero(0.0f);
  F acc(0.0f);
  for (int u = 0; u < 3; ++u) {
    const float* r = src + at + (u - 1) * w;
    const F t0 = simd::fma_exact<Arch>(wv[u * 3], xsimd::select(left_ok, F::load_unaligned(r - 1), zero), acc);
    const F t1 = simd::fma_exact<Arch>(wv[u * 3 + 1], F::load_unaligned(r), t0);
    const F t2 = simd::fma_exact<Arch>(wv[u * 3 + 2], xsimd::select(right_ok, F::load_unaligned(r + 1), zero), t1);
    if constexpr (kRowMasks) {
      const F pos = F::load_aligned(kLane) + F(static_cast<float>(at));
      if (u == 0) {
        const auto ok = pos >= F(first_ok);
        acc = xsimd::select(ok, t2, acc);
        continue;
      }
      if (u == 2) {
        const auto ok = pos < F(end_ok);
        acc = xsimd::select(ok, t2, acc);
        continue;
      }
    }
    acc = t2;
  }
  return acc;
}

// Rows [oy0, oy1) of channel c (input plane x_chan) into y (row oy at y + (oy - oy0) * ow) for
// rows of at most 2 vectors (conv2d_depthwise3x3_flat): the rows as one flat run of positions
// (input and output share the plane's stride), vectors of positions crossing row ends, four
// at a time, each vector's bias and activation right after its taps — no lane shifts, partial
// vectors or copies per row, and all the run's vectors independent. Column masks zero the
// taps beyond a row's ends; the vectors whose taps would read outside the channel's plane (its
// first and last row and a position either side) read a zero-extended copy instead and skip
// the kernel rows beyond the image. The taps are depthwise3x3_sum's, in its order, with the
// same zeros, and the epilogue is depthwise_store's: the same bits. Row by row, the P5 rows of
// 20 columns (two vectors on AVX-512, each a 9-fma chain then a SiLU chain) were latency-bound.
void depthwise3x3_flat_rows(const Conv2dFastArgs& a, int64_t c, int64_t oy0, int64_t oy1, const float* x_chan,
                            float* y) {
  const int64_t w = a.s.ow, h = a.s.oh, plane = h * w;
  F wv[9];
  for (int k = 0; k < 9; ++k) wv[k] = F(a.w[c * 9 + k]);
  const F bias(a.bias ? a.bias[c] : 0.0f);
  const auto finish = [&](const F& v) { return activate(a.act, a.bias ? v + bias : v); };
  const int64_t begin = oy0 * w, end = oy1 * w;
  // Vectors from `at` read positions [at - w - 1, at + kW + w + 1): inside the plane for at in
  // [inner_lo, inner_hi); those also have no lane in the image's first or last row.
  const int64_t inner_lo = w + 1, inner_hi = plane - kW - w;
  alignas(64) float lanes0[kW];  // begin is a row's start: lane l is in column l mod w
  for (int l = 0, col = 0; l < kW; ++l, col = col + 1 == w ? 0 : col + 1) lanes0[l] = static_cast<float>(col);
  FlatColumns cols{F::load_aligned(lanes0), F(static_cast<float>(w)), static_cast<int>((kW + w - 1) / w)};
  const auto store = [&](const F& v, int64_t at) {
    if (at + kW <= end) return v.store_unaligned(y + (at - begin));
    alignas(64) float tmp[kW];
    v.store_aligned(tmp);
    std::copy(tmp, tmp + (end - at), y + (at - begin));
  };
  const auto edge_vector = [&](int64_t at) {
    // Positions [at - w - 1, at + kW + w + 1) of the plane, zero outside it.
    alignas(64) float ext[kW + 2 * 2 * kW + 2];  // rows of at most 2 vectors
    const int64_t lo = at - w - 1, n = kW + 2 * w + 2;
    for (int64_t i = 0; i < n; ++i) ext[i] = lo + i >= 0 && lo + i < plane ? x_chan[lo + i] : 0.0f;
    // In ext, the vector's positions start at w + 1, and the image's first row ends (last row
    // starts) at w - lo (plane - w - lo).
    const F acc = depthwise3x3_flat_taps<true>(ext, w + 1, w, wv, cols.col, cols.width, static_cast<float>(w - lo),
                                               static_cast<float>(plane - w - lo));
    store(finish(acc), at);
    cols.advance();
  };
  int64_t at = begin;
  for (; at < end && at < inner_lo; at += kW) edge_vector(at);
  for (; at + 4 * kW <= std::min(end, inner_hi); at += 4 * kW) {
    F acc[4];
    for (int j = 0; j < 4; ++j) {
      acc[j] = depthwise3x3_flat_taps<false>(x_chan, at + j * kW, w, wv, cols.col, cols.width);
      cols.advance();
    }
    for (int j = 0; j < 4; ++j) finish(acc[j]).store_unaligned(y + (at + j * kW - begin));
  }
  for (; at < end && at < inner_hi; at += kW) {
    store(finish(depthwise3x3_flat_taps<false>(x_chan, at, w, wv, cols.col, cols.width)), at);
    cols.advance();
  }
  for (; at < end; at += kW) edge_vector(at);
}

// Output rows [oy0, oy1) of channel c (input plane x_chan) into y (row oy at y + (oy - oy0) * ow).
void depthwise3x3_rows(const Conv2dFastArgs& a, int64_t c, int64_t oy0, int64_t oy1, const float* x_chan, float* y,
                       const float* x_end) {
  if (conv2d_depthwise3x3_flat(a.s, kW)) return depthwise3x3_flat_rows(a, c, oy0, oy1, x_chan, y);
  for (int64_t oy = oy0; oy < oy1; ++oy) depthwise3x3_row(a, c, oy, x_chan, y + (oy - oy0) * a.s.ow, x_end);
}

// Offsets of the kw taps of a panel row (phase and index after stride de-interleaving).
void depthwise_taps(const Conv2dFastArgs& a, int64_t* tap_off) {
  const Conv2dShape& s = a.s;
  for (int64_t v = 0; v < s.kw; ++v)
    tap_off[v] = ((v * s.dil_w) % s.stride_w) * a.panel_len + (v * s.dil_w) / s.stride_w;
}

void depthwise_rows(const Conv2dFastArgs& a, int64_t n, int64_t row_begin, int64_t row_end, float* panel) {
  const Conv2dShape& s = a.s;
  const int64_t plane = s.oh * s.ow;
  int64_t tap_off[16];
  depthwise_taps(a, tap_off);
  const float* x_img = a.x + n * s.ic * s.ih * s.iw;
  if (conv2d_depthwise3x3_same(s)) {
    for (int64_t c = 0; c < s.oc; ++c)
      depthwise3x3_rows(a, c, row_begin, row_end, x_img + c * s.ih * s.iw,
                        a.y + (n * s.oc + c) * plane + row_begin * s.ow, x_img + s.ic * s.ih * s.iw);
    return;
  }
  PanelRowCache cache(s, x_img, a.panel_len, panel);
  for (int64_t c = 0; c < s.oc; ++c) {
    cache.start_channel(c);
    for (int64_t oy = row_begin; oy < row_end; ++oy)
      depthwise_row(a, c, oy, tap_off, &cache, a.y + (n * s.oc + c) * plane + oy * s.ow);
  }
}

// ---- Direct convolution vectorised over output channels (rows_oc, conv2d_fast.h) ----
// Output-channel vectors per block: 2 (32 channels on AVX-512), 1 where the layer has at most
// one vector of them. Pixels per block: as many as leave registers for the weights and the
// broadcast (AVX-512: 12 x 2 or 24 x 1 accumulators of 32 registers; 16-register ISAs half).
constexpr int oc_block_pixels(int nb) { return (kW >= 16 ? 24 : 12) / nb; }

// The taps of P consecutive interior output pixels from ox0 (every tap inside the image) for
// one block of NB output-channel vectors: acc[p][j] over K = (ic, kh, kw) in order, rows
// outside the image skipped — the reference's operations per output. SW: the stride as a
// constant (0: s.stride_w at run time). With kLeftEdge, pixel 0 is the row's first, whose
// kernel columns v < first_skip lie left of the image: skipped (not loaded) for it alone.
template <int NB, int P, int SW, bool kLeftEdge = false>
inline void oc_taps(const Conv2dShape& s, const float* x_img, const float* w, const int64_t* row_at, int64_t ox0,
                    F (&acc)[P][NB], int64_t first_skip = 0) {
  const int64_t sw = SW > 0 ? SW : s.stride_w;
  for (int p = 0; p < P; ++p)
    for (int j = 0; j < NB; ++j) acc[p][j] = F(0.0f);
  const int64_t plane = s.ih * s.iw, col0 = ox0 * sw - s.pad_left;
  for (int64_t c = 0; c < s.ic; ++c) {
    const float* xc = x_img + c * plane;
    for (int64_t u = 0; u < s.kh; ++u) {
      if (row_at[u] < 0) {
        w += s.kw * NB * kW;
        continue;
      }
      const float* r = xc + row_at[u] + col0;
      for (int64_t v = 0; v < s.kw; ++v, w += NB * kW) {
        F wv[NB];
        for (int j = 0; j < NB; ++j) wv[j] = F::load_unaligned(w + j * kW);
        const float* b = r + v * s.dil_w;
        for (int p = 0; p < P; ++p) {
          if (kLeftEdge && p == 0 && v < first_skip) continue;
          const F xb(b[p * sw]);
          for (int j = 0; j < NB; ++j) acc[p][j] = simd::fma_exact<Arch>(wv[j], xb, acc[p][j]);
        }
      }
    }
  }
}

// One output pixel whose taps reach outside the image: the taps outside skipped, as the
// reference does.
template <int NB>
inline void oc_taps_edge(const Conv2dShape& s, const float* x_img, const float* w, const int64_t* row_at, int64_t ox,
                         F (&acc)[1][NB]) {
  for (int j = 0; j < NB; ++j) acc[0][j] = F(0.0f);
  const int64_t plane = s.ih * s.iw;
  for (int64_t c = 0; c < s.ic; ++c)
    for (int64_t u = 0; u < s.kh; ++u) {
      if (row_at[u] < 0) {
        w += s.kw * NB * kW;
        continue;
      }
      for (int64_t v = 0; v < s.kw; ++v, w += NB * kW) {
        const int64_t ix = ox * s.stride_w - s.pad_left + v * s.dil_w;
        if (ix < 0 || ix >= s.iw) continue;
        const F xb(x_img[c * plane + row_at[u] + ix]);
        for (int j = 0; j < NB; ++j) acc[0][j] = simd::fma_exact<Arch>(F::load_unaligned(w + j * kW), xb, acc[0][j]);
      }
    }
}

// Bias, activation and the store of P pixels x `valid` channels: through a stack tile, as
// each output channel's P pixels are contiguous in NCHW.
template <int NB, int P>
inline void oc_store(const Conv2dFastArgs& a, const float* bias_block, F (&acc)[P][NB], int64_t oc0, int64_t valid,
                     float* y_row, int64_t plane) {
  alignas(64) float tile[P][NB * kW];
  for (int p = 0; p < P; ++p)
    for (int j = 0; j < NB; ++j) {
      F v = acc[p][j];
      if (a.bias) v = v + F::load_unaligned(bias_block + j * kW);
      activate(a.act, v).store_aligned(&tile[p][j * kW]);
    }
  for (int64_t m = 0; m < valid; ++m) {
    float* dst = y_row + (oc0 + m) * plane;
    for (int p = 0; p < P; ++p) dst[p] = tile[p][m];
  }
}

template <int NB, int P, int SW>
inline void oc_pixels(const Conv2dFastArgs& a, const float* x_img, const float* w, const float* bias_block,
                      const int64_t* row_at, int64_t ox0, int64_t oc0, int64_t valid, float* y_row, int64_t plane) {
  F acc[P][NB];
  oc_taps<NB, P, SW>(a.s, x_img, w, row_at, ox0, acc);
  oc_store<NB, P>(a, bias_block, acc, oc0, valid, y_row + ox0, plane);
}

// The last n (< the block's pixels) interior pixels from ox0, as one block of n.
template <int NB, int SW, int P = oc_block_pixels(NB) - 1>
inline void oc_pixels_rest(const Conv2dFastArgs& a, const float* x_img, const float* w, const float* bias_block,
                           const int64_t* row_at, int64_t ox0, int64_t n, int64_t oc0, int64_t valid, float* y_row,
                           int64_t plane) {
  if constexpr (P > 0) {
    if (n == P) return oc_pixels<NB, P, SW>(a, x_img, w, bias_block, row_at, ox0, oc0, valid, y_row, plane);
    oc_pixels_rest<NB, SW, P - 1>(a, x_img, w, bias_block, row_at, ox0, n, oc0, valid, y_row, plane);
  }
}

template <int NB, int SW>
void rows_oc_nb(const Conv2dFastArgs& a, int64_t n, int64_t row_begin, int64_t row_end) {
  const Conv2dShape& s = a.s;
  constexpr int64_t kBlock = NB * kW;
  constexpr int kP = oc_block_pixels(NB);
  const int64_t k = s.ic * s.kh * s.kw, nb = (s.oc + kBlock - 1) / kBlock, plane = s.oh * s.ow;
  const float* x_img = a.x + n * s.ic * s.ih * s.iw;
  // Output columns whose taps all lie inside the image: [x_lo, x_hi).
  const int64_t reach = (s.kw - 1) * s.dil_w;
  const int64_t x_lo = std::min<int64_t>(s.ow, (s.pad_left + s.stride_w - 1) / s.stride_w);
  const int64_t x_hi = std::max<int64_t>(
      x_lo, std::min<int64_t>(s.ow, s.iw - 1 + s.pad_left - reach < 0 ? 0 : (s.iw - 1 + s.pad_left - reach) / s.stride_w + 1));
  for (int64_t oy = row_begin; oy < row_end; ++oy) {
    int64_t row_at[16];  // input row offset of each kernel row, -1 outside the image
    for (int64_t u = 0; u < s.kh; ++u) {
      const int64_t iy = oy * s.stride_h - s.pad_top + u * s.dil_h;
      row_at[u] = iy >= 0 && iy < s.ih ? iy * s.iw : -1;
    }
    float* y_row = a.y + n * s.oc * plane + oy * s.ow;
    // Output-channel blocks outer: one block's weights stay in L2 over the row (with the pixel
    // blocks outer and the channel blocks inner, every layer of the models' stride-2 3x3s was
    // 15-25 % slower: 5 alternating rounds of bench_kernels).
    for (int64_t b = 0; b < nb; ++b) {
      const float* w = a.w + b * k * kBlock;
      const int64_t oc0 = b * kBlock, valid = std::min<int64_t>(kBlock, s.oc - oc0);
      alignas(64) float bias_block[kBlock] = {};
      if (a.bias) std::copy(a.bias + oc0, a.bias + oc0 + valid, bias_block);
      const auto edge = [&](int64_t ox) {
        F acc[1][NB];
        oc_taps_edge<NB>(s, x_img, w, row_at, ox, acc);
        oc_store<NB, 1>(a, bias_block, acc, oc0, valid, y_row + ox, plane);
      };
      int64_t ox = x_lo;
      if (x_lo == 1 && kP <= x_hi) {
        // The row's first pixel (its left taps outside) leads the first block, those taps
        // skipped for it: one at a time, its two fma chains waited on the fma latency every
        // tap (on the 20-column P5 rows of the 128 -> 256 stride-2 3x3, ~4 pixels' time).
        F acc[kP][NB];
        oc_taps<NB, kP, SW, true>(s, x_img, w, row_at, 0, acc, (s.pad_left + s.dil_w - 1) / s.dil_w);
        oc_store<NB, kP>(a, bias_block, acc, oc0, valid, y_row, plane);
        ox = kP;
      } else {
        for (int64_t e = 0; e < x_lo; ++e) edge(e);
      }
      for (; ox + kP <= x_hi; ox += kP) oc_pixels<NB, kP, SW>(a, x_img, w, bias_block, row_at, ox, oc0, valid, y_row, plane);
      if (ox < x_hi) oc_pixels_rest<NB, SW>(a, x_img, w, bias_block, row_at, ox, x_hi - ox, oc0, valid, y_row, plane);
      for (ox = x_hi; ox < s.ow; ++ox) edge(ox);
    }
  }
}

void rows_oc(const Conv2dFastArgs& a, int64_t n, int64_t row_begin, int64_t row_end, float*) {
  const bool two = conv2d_oc_block(a.s, kW) > kW;
  const int64_t sw = a.s.stride_w;
  if (two) {
    if (sw == 2) return rows_oc_nb<2, 2>(a, n, row_begin, row_end);
    if (sw == 1) return rows_oc_nb<2, 1>(a, n, row_begin, row_end);
    return rows_oc_nb<2, 0>(a, n, row_begin, row_end);
  }
  if (sw == 2) return rows_oc_nb<1, 2>(a, n, row_begin, row_end);
  if (sw == 1) return rows_oc_nb<1, 1>(a, n, row_begin, row_end);
  rows_oc_nb<1, 0>(a, n, row_begin, row_end);
}

// A depthwise convolution and the 1x1 that consumes it, per block of output rows: the
// depthwise rows of every channel into a row buffer (L2-sized), then the 1x1 over the buffer
// straight into the output — the depthwise tensor is never written. Same per-output
// operations as running the two kernels one after the other, so the same bits.
//
// With `after` (a 1x1 reading the 1x1's output, its only reader): the 1x1's output goes, a
// few pixel blocks at a time, into a small buffer that `after` reads at once — only after's
// output is stored (the class branch's 256 -> 1 at the end of the v11 head).
void depthwise_pointwise_rows(const Conv2dFastArgs& dw, const Conv2dFastArgs& pw, const Conv2dFastArgs* after,
                              int64_t n, int64_t row_begin, int64_t row_end, float* scratch) {
  const Conv2dShape& s = dw.s;
  const int64_t rows = conv2d_fused_block_rows(s.ow, kW), block = rows * s.ow, plane = s.oh * s.ow;
  float* panel = scratch;
  float* buf = panel + conv2d_fast_scratch_floats(s, kW);
  float* tail = buf + s.oc * block;
  const int64_t span = conv2d_fused_after_pixels(kW);  // pixels per pass through `mid`
  float* mid = tail + conv2d_fast_scratch_floats(pw.s, kW);
  float* after_tail = mid + pw.s.oc * span;
  int64_t tap_off[16];
  depthwise_taps(dw, tap_off);
  PanelRowCache cache(s, dw.x + n * s.ic * s.ih * s.iw, dw.panel_len, panel);
  float* y_img = pw.y + n * pw.s.oc * plane;
  const float* x_img = dw.x + n * s.ic * s.ih * s.iw;
  const bool direct = conv2d_depthwise3x3_same(s);
  for (int64_t r0 = row_begin; r0 < row_end; r0 += rows) {
    const int64_t r1 = std::min(r0 + rows, row_end);
    // Input rows the next block adds, fetched ahead one channel at a time: each block reads a
    // few short rows per channel, planes apart, too short for the hardware prefetcher.
    const int64_t next_lo = std::max<int64_t>(0, (r1 + rows - 1) * s.stride_h - s.pad_top - (rows - 1) * s.stride_h);
    const int64_t next_hi = std::min<int64_t>(s.ih, (r1 + rows - 1) * s.stride_h - s.pad_top + (s.kh - 1) * s.dil_h + 1);
    for (int64_t c = 0; c < s.oc; ++c) {
      if (r1 < row_end)
        for (int64_t iy = next_lo; iy < next_hi; ++iy) {
          const float* row = x_img + (c * s.ih + iy) * s.iw;
          prefetch_span(row, row + s.iw);
        }
      if (direct) {
        depthwise3x3_rows(dw, c, r0, r1, x_img + c * s.ih * s.iw, buf + c * block, x_img + s.ic * s.ih * s.iw);
        continue;
      }
      cache.start_channel(c);
      for (int64_t oy = r0; oy < r1; ++oy) depthwise_row(dw, c, oy, tap_off, &cache, buf + c * block + (oy - r0) * s.ow);
    }
    const int64_t count = (r1 - r0) * s.ow;
    if (!after) {
      pointwise_range(pw, buf, block, y_img + r0 * s.ow, plane, 0, count, tail);
      continue;
    }
    float* y_after = after->y + n * after->s.oc * plane + r0 * s.ow;
    for (int64_t q0 = 0; q0 < count; q0 += span) {
      const int64_t q1 = std::min(count, q0 + span);
      pointwise_range(pw, buf + q0, block, mid, span, 0, q1 - q0, tail);
      pointwise_range(*after, mid, span, y_after + q0, plane, 0, q1 - q0, after_tail);
    }
  }
}

}  // namespace

const Conv2dFastTable* IRTRACK_ISA_FN(conv2d_fast_isa_table)() {
  // SSE4.2 has no fused multiply-add (xsimd emulates fma as a multiply and an add, two
  // roundings), so it could not match the reference's std::fma: that ISA runs the reference.
  if constexpr (std::is_same<Arch, xsimd::sse4_2>::value) return nullptr;
  static const Conv2dFastTable table{IRTRACK_ISA_NAME, kMr, kW, &rows, &pointwise, &depthwise_rows,
                                     &depthwise_pointwise_rows, &rows_oc};
  return &table;
}

}  // namespace irtrack

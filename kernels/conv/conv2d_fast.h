// Fast 2-D convolution (NCHW float32), one xsimd implementation compiled per ISA, and
// bit-identical to conv2d_reference: every output keeps the reference's order of operations
// (acc = 0, fma over K = (ic, kh, kw) in order, + bias, activation with exp_poly). The only
// difference is the sign of an exactly-zero sum after an underflow (a padded tap is an fma
// with 0 here, a skipped term there).
//
// Vectorised across output pixels, register-blocked over `mr` output channels, weights
// prepacked once per model ([group][oc block][K][mr], zero-padded), input rows copied into a
// zero-padded, stride-deinterleaved panel per output row (no im2col of the whole tensor):
//  * conv2d_fast_rows: any kernel, stride, padding, dilation, groups — output rows of one image;
//  * conv2d_fast_pointwise: 1x1 stride 1 unpadded convolution (groups 1) over pixel ranges of
//    the flattened plane (no panel);
//  * conv2d_fast_depthwise_rows: groups == ic == oc, one channel at a time (3x3 stride-1
//    "same" ones straight from the input rows, without the panel);
//  * depthwise_pointwise_rows: a depthwise convolution and the 1x1 after it, per row block;
//  * rows_oc: groups 1, vectorised over output channels instead of pixels (each input value
//    broadcast, no panel), for strided layers with narrow outputs (engine: direct_oc_wins).
#pragma once

#include <cstdint>
#include <vector>

#include "kernels/common/isa.h"
#include "kernels/conv/conv2d_reference.h"

namespace irtrack {

struct Conv2dFastArgs {
  Conv2dShape s;
  const float* x = nullptr;
  const float* w = nullptr;  // packed (rows, pointwise) or as given (depthwise)
  const float* bias = nullptr;
  Activation act = Activation::kNone;
  float* y = nullptr;
  int64_t panel_len = 0;  // floats per panel row (conv2d_fast_panel_len)
};

struct Conv2dFastTable {
  const char* isa;
  int mr;     // output channels per register block (the packing unit)
  int lanes;  // floats per vector; a pixel block is up to 2 vectors
  void (*rows)(const Conv2dFastArgs& a, int64_t n, int64_t row_begin, int64_t row_end, float* scratch);
  void (*pointwise)(const Conv2dFastArgs& a, int64_t n, int64_t pixel_begin, int64_t pixel_end, float* scratch);
  void (*depthwise_rows)(const Conv2dFastArgs& a, int64_t n, int64_t row_begin, int64_t row_end, float* scratch);
  // A depthwise convolution `dw` (conv2d_is_depthwise) fused with the 1x1 `pw`
  // (conv2d_is_pointwise) that reads its output: output rows [row_begin, row_end) of pw's
  // image n, dw's output never stored (dw.y unused). With `after` (non-null), a second 1x1
  // that reads pw's output runs in the same pass and only its output is stored (pw.y unused).
  // Bits as running the two (three) one by one.
  void (*depthwise_pointwise_rows)(const Conv2dFastArgs& dw, const Conv2dFastArgs& pw, const Conv2dFastArgs* after,
                                   int64_t n, int64_t row_begin, int64_t row_end, float* scratch);
  // Direct convolution (groups 1, conv2d_oc_supported) vectorised over output channels: a
  // block of conv2d_oc_block output channels x up to 24 / 12 pixels of one row per register
  // block, each input value broadcast, weights packed by conv2d_pack_weights_oc; no panel (the
  // input is read in place), pixels whose taps leave the image skip those taps as the
  // reference does. Output rows [row_begin, row_end) of image n; needs no scratch.
  void (*rows_oc)(const Conv2dFastArgs& a, int64_t n, int64_t row_begin, int64_t row_end, float* scratch);
};

// The table for `isa`, or null when there is none (scalar, and SSE4.2, which has no FMA to
// match the reference's fma with): those run conv2d_reference.
const Conv2dFastTable* conv2d_fast_table(Isa isa);

bool conv2d_is_pointwise(const Conv2dShape& s);
bool conv2d_is_depthwise(const Conv2dShape& s);
// Shapes the fast kernels take (kernel width <= 16); others run the reference.
bool conv2d_fast_supported(const Conv2dShape& s);

// [group][oc block][K = icg*kh*kw][mr], oc beyond the group zero-filled.
std::vector<float> conv2d_pack_weights(const Conv2dShape& s, const float* w, int mr);
// rows_oc: groups 1, not a 1x1 (conv2d_is_pointwise), kernel up to 16 x 16.
bool conv2d_oc_supported(const Conv2dShape& s);
// rows_oc's output channels per block: two vectors, or one where the layer has at most one.
int64_t conv2d_oc_block(const Conv2dShape& s, int lanes);
// [oc block][K = ic*kh*kw][block], oc beyond the layer zero-filled (block = conv2d_oc_block).
std::vector<float> conv2d_pack_weights_oc(const Conv2dShape& s, const float* w, int lanes);
int64_t conv2d_fast_panel_len(const Conv2dShape& s, int lanes);
// Floats of scratch one thread needs.
int64_t conv2d_fast_scratch_floats(const Conv2dShape& s, int lanes);
// Depthwise 3x3, stride 1, padding 1, undilated, output as wide as the input (every depthwise
// layer of the models' heads).
bool conv2d_depthwise3x3_same(const Conv2dShape& s);
// Those with rows of at most 2 vectors on 16-lane ISAs (the heads' P5 planes on AVX-512) run
// their rows as one flat run of vectors (conv2d_fast_simd.cpp, depthwise3x3_flat_rows).
bool conv2d_depthwise3x3_flat(const Conv2dShape& s, int lanes);
// The fused depthwise + 1x1 pair: output rows per block (a whole number of 1x1 pixel blocks
// where a few rows make one, so the 1x1 runs without partial blocks), and per-thread scratch.
int64_t conv2d_fused_block_rows(int64_t ow, int lanes);
// With a trailing 1x1 (`after`, or null): pw's output passes through a buffer of this many
// pixels (5 of the 1x1's pixel blocks) per channel.
int64_t conv2d_fused_after_pixels(int lanes);
int64_t conv2d_fused_scratch_floats(const Conv2dShape& dw, const Conv2dShape& pw, int lanes,
                                    const Conv2dShape* after = nullptr);

}  // namespace irtrack

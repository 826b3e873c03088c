// Fast convolution: weight packing, panel geometry and the ISA dispatch (see conv2d_fast.h).
#include "kernels/conv/conv2d_fast.h"

#include <algorithm>

#include "kernels/common/dispatch.h"

namespace irtrack {

IRTRACK_DEFINE_OPTIONAL_ISA_DISPATCH(Conv2dFastTable, conv2d_fast_table, conv2d_fast_isa_table)

bool conv2d_is_pointwise(const Conv2dShape& s) {
  return s.kh == 1 && s.kw == 1 && s.stride_h == 1 && s.stride_w == 1 && s.pad_top == 0 && s.pad_left == 0 &&
         s.groups == 1 && s.oh == s.ih && s.ow == s.iw;
}

bool conv2d_is_depthwise(const Conv2dShape& s) { return s.groups > 1 && s.groups == s.ic && s.groups == s.oc; }

bool conv2d_fast_supported(const Conv2dShape& s) { return s.kw <= 16 && s.kh <= 16; }

std::vector<float> conv2d_pack_weights(const Conv2dShape& s, const float* w, int mr) {
  const int64_t icg = s.ic / s.groups, ocg = s.oc / s.groups, k = icg * s.kh * s.kw;
  const int64_t nb = (ocg + mr - 1) / mr;
  std::vector<float> p(static_cast<size_t>(s.groups * nb * k * mr), 0.0f);
  for (int64_t g = 0; g < s.groups; ++g)
    for (int64_t b = 0; b < nb; ++b)
      for (int64_t m = 0; m < mr && b * mr + m < ocg; ++m) {
        const int64_t oc = g * ocg + b * mr + m;
        for (int64_t q = 0; q < k; ++q) p[static_cast<size_t>(((g * nb + b) * k + q) * mr + m)] = w[oc * k + q];
      }
  return p;
}

bool conv2d_oc_supported(const Conv2dShape& s) {
  return s.groups == 1 && !conv2d_is_pointwise(s) && s.kw <= 16 && s.kh <= 16;
}

int64_t conv2d_oc_block(const Conv2dShape& s, int lanes) { return (s.oc <= lanes ? 1 : 2) * lanes; }

std::vector<float> conv2d_pack_weights_oc(const Conv2dShape& s, const float* w, int lanes) {
  const int64_t block = conv2d_oc_block(s, lanes), k = s.ic * s.kh * s.kw, nb = (s.oc + block - 1) / block;
  std::vector<float> p(static_cast<size_t>(nb * k * block), 0.0f);
  for (int64_t oc = 0; oc < s.oc; ++oc)
    for (int64_t q = 0; q < k; ++q) p[static_cast<size_t>(((oc / block) * k + q) * block + oc % block)] = w[oc * k + q];
  return p;
}

int64_t conv2d_fast_panel_len(const Conv2dShape& s, int lanes) {
  const int64_t block = 2 * lanes;
  const int64_t ow_up = (s.ow + block - 1) / block * block;
  return ow_up + (s.kw - 1) * s.dil_w / s.stride_w + 1;
}

int64_t conv2d_fast_scratch_floats(const Conv2dShape& s, int lanes) {
  const int64_t icg = s.ic / s.groups;
  if (conv2d_is_pointwise(s)) return icg * 3 * lanes;  // the zero-padded tail block (up to 3 vectors)
  const int64_t rows = conv2d_is_depthwise(s) ? 1 : icg;
  return rows * s.kh * s.stride_w * conv2d_fast_panel_len(s, lanes);
}

bool conv2d_depthwise3x3_same(const Conv2dShape& s) {
  return conv2d_is_depthwise(s) && s.kh == 3 && s.kw == 3 && s.stride_h == 1 && s.stride_w == 1 && s.dil_h == 1 &&
         s.dil_w == 1 && s.pad_top == 1 && s.pad_left == 1 && s.oh == s.ih && s.ow == s.iw;
}

bool conv2d_depthwise3x3_flat(const Conv2dShape& s, int lanes) {
  // Where it measured faster than row by row, alone and fused with its 1x1 (the models run
  // every head depthwise fused). On AVX-512 (taskset -c 1 bench_kernels, alternating builds,
  // time new / old): alone the 256-channel depthwise at 16x20, 32x40, 64x80 and 128x160 ran at
  // 0.46, 0.60, 0.87 and 1.18; fused at 32x40 and 64x80 at 1.016 and 1.060 (0 of 10 rounds
  // faster), at 16x20 at 0.90. On AVX2 (16 registers) alone at 32x40 1.11. So rows of at
  // most 2 vectors, on 16-lane ISAs.
  return conv2d_depthwise3x3_same(s) && lanes >= 16 && s.ow <= 2 * lanes;
}

int64_t conv2d_fused_block_rows(int64_t ow, int lanes) {
  // The 1x1 kernel's pixel block: 3 vectors on 16-lane ISAs, else 2 (conv2d_fast_simd.cpp).
  const int64_t block = (lanes >= 16 ? 3 : 2) * lanes;
  // Up to 16 rows: P5's 20 columns on AVX-512 take 12 (5 whole blocks); with 3 rows of 60
  // pixels a block each, the pair at 256 x 16 x 20 ran 1.17x as long (bench_kernels' fused/
  // rows, 6 alternating rounds, every one slower).
  for (int64_t r = 1; r <= 16; ++r)
    if (r * ow % block == 0) return r;
  return std::max<int64_t>(1, std::min<int64_t>(8, (block + ow - 1) / ow));
}

int64_t conv2d_fused_after_pixels(int lanes) { return 5 * (lanes >= 16 ? 3 : 2) * lanes; }

int64_t conv2d_fused_scratch_floats(const Conv2dShape& dw, const Conv2dShape& pw, int lanes, const Conv2dShape* after) {
  // The depthwise panel, the row buffer, the 1x1's partial-block buffer; with `after`, pw's
  // output buffer and after's partial-block buffer (the layout depthwise_pointwise_rows uses).
  const int64_t pair = conv2d_fast_scratch_floats(dw, lanes) + dw.oc * conv2d_fused_block_rows(dw.ow, lanes) * dw.ow +
                       conv2d_fast_scratch_floats(pw, lanes);
  if (!after) return pair;
  return pair + pw.oc * conv2d_fused_after_pixels(lanes) + conv2d_fast_scratch_floats(*after, lanes);
}

}  // namespace irtrack

// The fast convolution kernels against conv2d_reference, bit for bit, on every ISA this
// machine runs, over the shape policy of DESIGN.md: widths around the vector width (1, N-1,
// N, N+1, 2N+1, 3N+2), odd heights, channel counts that are not multiples of the register
// block, strides 1/2/4/8, padding (asymmetric too), dilation, groups and depthwise, every
// fused activation, misaligned pointers, guard values after the output, and work ranges
// split as threads split them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "kernels/common/isa.h"
#include "kernels/conv/conv2d_fast.h"
#include "tests/engine/random_data.h"

namespace irtrack {
namespace {

constexpr float kGuard = 12345.0f;

using testing_data::random_vec;

struct Case {
  int64_t ic, ih, iw, oc, kh, kw, stride, pad_t, pad_l, pad_b, pad_r, dil, groups;
};

Conv2dShape shape_of(const Case& c, int64_t n) {
  Conv2dShape s;
  s.n = n; s.ic = c.ic; s.ih = c.ih; s.iw = c.iw; s.oc = c.oc; s.kh = c.kh; s.kw = c.kw;
  s.stride_h = s.stride_w = c.stride; s.pad_top = c.pad_t; s.pad_left = c.pad_l; s.dil_h = s.dil_w = c.dil;
  s.groups = c.groups;
  s.oh = conv_out_size(c.ih, c.kh, c.stride, c.pad_t, c.pad_b, c.dil);
  s.ow = conv_out_size(c.iw, c.kw, c.stride, c.pad_l, c.pad_r, c.dil);
  return s;
}

// With oc_vectors, the layer runs rows_oc (the direct kernel vectorised over output channels)
// instead of the kernel the shape would otherwise take.
void check(const Case& c, const Conv2dFastTable& t, Activation act, bool with_bias, uint32_t seed,
           bool oc_vectors = false) {
  const Conv2dShape s = shape_of(c, 2);
  ASSERT_GT(s.oh, 0);
  ASSERT_GT(s.ow, 0);
  const int64_t icg = s.ic / s.groups;
  // +1: every buffer starts one float past an aligned allocation.
  std::vector<float> xbuf(static_cast<size_t>(s.n * s.ic * s.ih * s.iw) + 1);
  const auto xv = random_vec(xbuf.size() - 1, seed);
  std::copy(xv.begin(), xv.end(), xbuf.begin() + 1);
  const auto w = random_vec(static_cast<size_t>(s.oc * icg * s.kh * s.kw), seed + 1);
  const auto b = random_vec(static_cast<size_t>(s.oc), seed + 2);
  const size_t out_n = static_cast<size_t>(s.n * s.oc * s.oh * s.ow);
  std::vector<float> want(out_n), got(out_n + 1 + 64, kGuard);
  conv2d_reference(s, xbuf.data() + 1, w.data(), with_bias ? b.data() : nullptr, act, want.data(), 0, s.n * s.oc);
  Conv2dFastArgs a;
  a.s = s;
  a.x = xbuf.data() + 1;
  a.bias = with_bias ? b.data() : nullptr;
  a.act = act;
  a.y = got.data() + 1;
  a.panel_len = conv2d_fast_panel_len(s, t.lanes);
  std::vector<float> packed;
  if (oc_vectors) {
    packed = conv2d_pack_weights_oc(s, w.data(), t.lanes);
    a.w = packed.data();
  } else if (conv2d_is_depthwise(s)) {
    a.w = w.data();
  } else {
    packed = conv2d_pack_weights(s, w.data(), t.mr);
    a.w = packed.data();
  }
  std::vector<float> scratch(static_cast<size_t>(conv2d_fast_scratch_floats(s, t.lanes)), kGuard);
  for (int64_t n = 0; n < s.n; ++n) {
    if (oc_vectors) {
      const int64_t cut = s.oh / 2;
      t.rows_oc(a, n, 0, cut, scratch.data());
      t.rows_oc(a, n, cut, s.oh, scratch.data());
    } else if (conv2d_is_pointwise(s)) {
      const int64_t plane = s.oh * s.ow, cut = plane / 3;  // an uneven split, as threads do
      t.pointwise(a, n, 0, cut, scratch.data());
      t.pointwise(a, n, cut, plane, scratch.data());
    } else {
      const int64_t cut = s.oh / 2;
      auto fn = conv2d_is_depthwise(s) ? t.depthwise_rows : t.rows;
      fn(a, n, 0, cut, scratch.data());
      fn(a, n, cut, s.oh, scratch.data());
    }
  }
  for (size_t i = 0; i < out_n; ++i) {
    uint32_t gw, ww;
    std::memcpy(&gw, &got[i + 1], 4);
    std::memcpy(&ww, &want[i], 4);
    ASSERT_EQ(gw, ww) << t.isa << " element " << i << ": " << got[i + 1] << " vs " << want[i];
  }
  EXPECT_EQ(got[0], kGuard);
  for (size_t i = out_n + 1; i < got.size(); ++i) ASSERT_EQ(got[i], kGuard) << "guard " << i - out_n - 1;
}

std::vector<Case> policy(int lanes) {
  std::vector<Case> cases;
  const int64_t n = lanes;
  for (int64_t w : {int64_t(1), n - 1, n, n + 1, 2 * n + 1, 3 * n + 2}) {
    if (w < 1) continue;
    cases.push_back({5, 3, w, 11, 3, 3, 1, 1, 1, 1, 1, 1, 1});   // 3x3 same, oc not a block multiple
    cases.push_back({3, 5, w, 9, 1, 1, 1, 0, 0, 0, 0, 1, 1});    // 1x1 (pointwise path)
    cases.push_back({6, 3, 3 * w, 1, 1, 1, 1, 0, 0, 0, 0, 1, 1});  // 1x1 to one channel (head's class map)
    cases.push_back({7, 7, w, 7, 3, 3, 1, 1, 1, 1, 1, 1, 7});    // depthwise
    cases.push_back({6, 7, w + 4, 6, 3, 3, 2, 1, 1, 1, 1, 1, 6});  // depthwise stride 2
    cases.push_back({4, 9, w + 4, 6, 3, 3, 2, 1, 1, 1, 1, 1, 1});  // stride 2
  }
  cases.push_back({5, 4, 4 * n + 3, 5, 3, 3, 1, 1, 1, 1, 1, 1, 5});  // depthwise, 4-vector blocks + tail
  // Wider depthwise rows (4-vector blocks, single vectors and a partial one), no padding,
  // dilation 2, 5x5 with asymmetric pads.
  cases.push_back({5, 4, 6 * n + 5, 5, 3, 3, 1, 1, 1, 1, 1, 1, 5});
  // 3x3 same depthwise rows whose last vector is whole and still reads past the row (the
  // models' 160, 80, 40 and 20 wide planes), after single vectors and after a 4-vector block.
  cases.push_back({4, 5, 5 * n, 4, 3, 3, 1, 1, 1, 1, 1, 1, 4});
  cases.push_back({3, 6, 10 * n, 3, 3, 3, 1, 1, 1, 1, 1, 1, 3});
  cases.push_back({3, 5, 6 * n + 2, 3, 3, 3, 1, 0, 0, 0, 0, 1, 3});
  cases.push_back({3, 7, 6 * n + 9, 3, 3, 3, 1, 2, 2, 2, 2, 2, 3});
  cases.push_back({4, 5, 5 * n + 1, 4, 5, 5, 1, 2, 3, 2, 1, 1, 4});
  cases.push_back({3, 5, 8 * n + 9, 3, 3, 3, 2, 1, 1, 1, 1, 1, 3});  // the same at stride 2
  // Wide 3x3 same depthwise rows (301 columns: 4-vector blocks, single vectors and a partial
  // one on every ISA) on a taller plane.
  cases.push_back({2, 15, 301, 2, 3, 3, 1, 1, 1, 1, 1, 1, 2});
  // Taller 3x3 same depthwise planes of rows up to 2 vectors wide (on 16-lane ISAs the flat
  // run of rows: vectors crossing row ends, away from the plane's first and last rows, in
  // groups of four and one by one).
  cases.push_back({3, 19, n + 4, 3, 3, 3, 1, 1, 1, 1, 1, 1, 3});
  cases.push_back({2, 23, 2 * n, 2, 3, 3, 1, 1, 1, 1, 1, 1, 2});
  // Wide direct rows: pixel blocks of 3 + 3 vectors, and 3 + 2 + 2 (stride 2, partial last).
  cases.push_back({3, 5, 5 * n + 3, 9, 3, 3, 1, 1, 1, 1, 1, 1, 1});
  cases.push_back({4, 7, 14 * n - 3, 10, 3, 3, 2, 1, 1, 1, 1, 1, 1});
  cases.push_back({4, 16, 2 * n + 8, 5, 2, 2, 2, 0, 0, 0, 0, 1, 1});  // AFPN 2x2 stride 2
  cases.push_back({3, 16, 4 * n, 5, 4, 4, 4, 0, 0, 0, 0, 1, 1});      // 4x4 stride 4
  cases.push_back({2, 16, 8 * n, 3, 8, 8, 8, 0, 0, 0, 0, 1, 1});      // 8x8 stride 8
  cases.push_back({4, 9, 2 * n + 3, 6, 3, 3, 1, 0, 2, 1, 0, 1, 2});   // groups 2, asymmetric pads
  cases.push_back({3, 11, 2 * n + 5, 4, 3, 3, 1, 2, 2, 2, 2, 2, 1});  // dilation 2
  cases.push_back({2, 6, n + 3, 3, 3, 5, 1, 1, 2, 1, 2, 1, 1});       // rectangular kernel
  cases.push_back({3, 6, n + 3, 4, 1, 1, 2, 0, 0, 0, 0, 1, 1});       // 1x1 stride 2 (not pointwise)
  cases.push_back({3, 5, n + 2, 4, 1, 1, 1, 1, 1, 1, 1, 1, 1});       // 1x1 padded (not pointwise)
  // 1x1 to many output-channel blocks (as the models' 1x1s to 256 channels), over whole pixel
  // blocks and a partial one, oc not a block multiple.
  cases.push_back({7, 3, 3 * n + 2, 37, 1, 1, 1, 0, 0, 0, 0, 1, 1});
  // ... over several chunks of pixel blocks (few input channels: one output-channel block at
  // a time per chunk), ranges starting mid-block and a partial last block.
  cases.push_back({5, 9, 9 * n + 5, 19, 1, 1, 1, 0, 0, 0, 0, 1, 1});
  // rows_oc: two output-channel vectors with a partial second block, whole pixel blocks and
  // every shorter rest, stride 2 (the backbone's downsampling) and 1.
  cases.push_back({5, 9, 3 * n + 7, 2 * n + 5, 3, 3, 2, 1, 1, 1, 1, 1, 1});
  cases.push_back({3, 5, 4 * n + 9, 3 * n, 3, 3, 1, 1, 1, 1, 1, 1, 1});
  // rows_oc with the row's first pixel in the first block: padding 2 with dilation 2 (its
  // first kernel column alone outside).
  cases.push_back({4, 9, 3 * n + 5, 2 * n + 3, 3, 3, 2, 2, 2, 2, 2, 2, 1});
  return cases;
}

TEST(Conv2dFast, BitIdenticalToTheReferenceOnEveryIsa) {
  int tested = 0;
  for (Isa isa : available_isas()) {
    const Conv2dFastTable* t = conv2d_fast_table(isa);
    if (!t || isa == Isa::kScalar) continue;
    ++tested;
    uint32_t seed = 1;
    for (const Case& c : policy(t->lanes))
      for (Activation act : {Activation::kNone, Activation::kSilu, Activation::kSigmoid}) {
        SCOPED_TRACE(::testing::Message() << isa_name(isa) << " ic=" << c.ic << " iw=" << c.iw << " k=" << c.kh << "x"
                                          << c.kw << " s=" << c.stride << " g=" << c.groups);
        check(c, *t, act, seed % 2 == 0, seed);
        if (HasFatalFailure()) return;
        if (conv2d_oc_supported(shape_of(c, 1))) {
          SCOPED_TRACE("rows_oc");
          check(c, *t, act, seed % 2 == 1, seed, true);
          if (HasFatalFailure()) return;
        }
        ++seed;
      }
  }
  EXPECT_GT(tested, 0) << "no SIMD ISA available";
}

// The 3x3 "same" depthwise paths skip the kernel rows above the image's first row and below
// its last, as the reference does, rather than multiplying zeros in: with infinite weights
// in kernel rows 0 and 2 (middle column, which never leaves the image sideways) an fma with a
// zero there would give NaN where the reference keeps the sum of the other taps. Row widths
// for every path (row by row: a partial vector, short rows, wide rows; on 16-lane ISAs the
// flat run of rows up to 2 vectors wide), one, two and many rows, split as threads split them.
TEST(Conv2dFast, DepthwiseSkipsKernelRowsBeyondTheImage) {
  const float inf = std::numeric_limits<float>::infinity();
  int tested = 0;
  for (Isa isa : available_isas()) {
    const Conv2dFastTable* t = conv2d_fast_table(isa);
    if (!t || isa == Isa::kScalar) continue;
    ++tested;
    const int64_t n = t->lanes;
    for (int64_t w : {n - 1, n + 4, 2 * n, 2 * n + 3, 4 * n, 6 * n + 5, 10 * n + 3})
      for (int64_t h : {int64_t(1), int64_t(2), int64_t(19)}) {
        if (w < 1) continue;
        const Case c{3, h, w, 3, 3, 3, 1, 1, 1, 1, 1, 1, 3};
        const Conv2dShape s = shape_of(c, 1);
        ASSERT_TRUE(conv2d_depthwise3x3_same(s));
        const auto x = random_vec(static_cast<size_t>(s.ic * h * w), static_cast<uint32_t>(w * 31 + h));
        auto wt = random_vec(static_cast<size_t>(s.oc * 9), static_cast<uint32_t>(w + h));
        for (int64_t ch = 0; ch < s.oc; ++ch) {
          wt[static_cast<size_t>(ch * 9 + 1)] = inf;
          wt[static_cast<size_t>(ch * 9 + 7)] = -inf;
        }
        std::vector<float> want(static_cast<size_t>(s.oc * h * w)), got(want.size(), kGuard);
        conv2d_reference(s, x.data(), wt.data(), nullptr, Activation::kNone, want.data(), 0, s.oc);
        Conv2dFastArgs a;
        a.s = s; a.x = x.data(); a.w = wt.data(); a.y = got.data();
        a.panel_len = conv2d_fast_panel_len(s, t->lanes);
        std::vector<float> scratch(static_cast<size_t>(conv2d_fast_scratch_floats(s, t->lanes)), kGuard);
        t->depthwise_rows(a, 0, 0, h / 2, scratch.data());
        t->depthwise_rows(a, 0, h / 2, h, scratch.data());
        size_t finite = 0;
        for (size_t i = 0; i < want.size(); ++i) {
          finite += std::isfinite(want[i]) ? 1 : 0;
          uint32_t gw, ww;
          std::memcpy(&gw, &got[i], 4);
          std::memcpy(&ww, &want[i], 4);
          ASSERT_EQ(gw, ww) << isa_name(isa) << " w=" << w << " h=" << h << " element " << i << ": " << got[i]
                            << " vs " << want[i];
        }
        if (h == 1) {
          ASSERT_EQ(finite, want.size());  // one row: neither infinite weight is used
        }
      }
  }
  EXPECT_GT(tested, 0) << "no SIMD ISA available";
}

// The activations' exp_poly on the values where its steps matter, SIMD against the reference
// bit for bit: a 1x1 convolution from one channel with weight 1 and no bias gives act(x)
// (fma(1, x, 0) = x). A dense sweep over and past the clamping range (results that are
// subnormal, 0 or inf), values whose x * log2 e lies near a tie, and the special values.
TEST(Conv2dFast, ActivationsOfSpecialValuesMatchTheReference) {
  std::vector<float> x;
  for (float v = -110.0f; v <= 110.0f; v += 0.00917f) x.push_back(v);
  for (int k = -130; k <= 130; ++k) {  // x * log2 e = k + 1/2, and the floats around it
    const float t = static_cast<float>((k + 0.5) / 1.4426950408889634);
    x.insert(x.end(), {t, std::nextafter(t, 1e9f), std::nextafter(t, -1e9f), -t});
  }
  const float inf = std::numeric_limits<float>::infinity();
  x.insert(x.end(), {0.0f, 1e-30f, -1e-30f, std::numeric_limits<float>::min(), std::numeric_limits<float>::denorm_min(),
                     87.3f, 88.3f, 88.72f, 88.73f, -87.3f, -87.31f, -88.72f, -88.73f, inf, -inf,
                     std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::max(),
                     -std::numeric_limits<float>::max()});
  // NaNs among ordinary values too (x near 0), alone in their vectors: above, the NaN shares
  // its vector with overflowing lanes, and an exp that looked for NaN lanes only in vectors
  // with an overflowing one (tried in the eleventh session) passed; it fails here.
  const size_t near_zero = static_cast<size_t>(110.0f / 0.00917f);
  x[near_zero] = std::numeric_limits<float>::quiet_NaN();
  x[near_zero + 37] = -std::numeric_limits<float>::quiet_NaN();
  Conv2dShape s;
  s.n = 1; s.ic = 1; s.oc = 1; s.ih = s.oh = 1; s.iw = s.ow = static_cast<int64_t>(x.size());
  s.kh = s.kw = 1; s.stride_h = s.stride_w = 1; s.dil_h = s.dil_w = 1; s.pad_top = s.pad_left = 0; s.groups = 1;
  ASSERT_TRUE(conv2d_is_pointwise(s));
  const float one = 1.0f;
  int tested = 0;
  for (Isa isa : available_isas()) {
    const Conv2dFastTable* t = conv2d_fast_table(isa);
    if (!t || isa == Isa::kScalar) continue;
    ++tested;
    const std::vector<float> packed = conv2d_pack_weights(s, &one, t->mr);
    for (Activation act : {Activation::kSilu, Activation::kSigmoid}) {
      std::vector<float> want(x.size()), got(x.size());
      conv2d_reference(s, x.data(), &one, nullptr, act, want.data(), 0, 1);
      Conv2dFastArgs a;
      a.s = s; a.x = x.data(); a.w = packed.data(); a.act = act; a.y = got.data();
      std::vector<float> scratch(static_cast<size_t>(conv2d_fast_scratch_floats(s, t->lanes)));
      t->pointwise(a, 0, 0, s.ow, scratch.data());
      for (size_t i = 0; i < x.size(); ++i) {
        if (std::isnan(want[i])) {
          ASSERT_TRUE(std::isnan(got[i])) << isa_name(isa) << " x = " << x[i];
          continue;
        }
        uint32_t gw, ww;
        std::memcpy(&gw, &got[i], 4);
        std::memcpy(&ww, &want[i], 4);
        ASSERT_EQ(gw, ww) << isa_name(isa) << " x = " << x[i] << ": " << got[i] << " vs " << want[i];
      }
    }
  }
  EXPECT_GT(tested, 0) << "no SIMD ISA available";
}

// The fused depthwise + 1x1 pair (and with a second 1x1 after it) against the reference
// convolutions in a row, bit for bit: widths around the vector and pixel-block sizes (row blocks with and without a partial
// 1x1 block), stride 1 and 2, odd heights, channel counts off the register block, both
// activations, with and without biases, row ranges split as threads split them.
TEST(Conv2dFast, FusedDepthwisePointwiseEqualsTheTwoReferenceConvolutions) {
  int tested = 0;
  uint32_t seed = 100;
  for (Isa isa : available_isas()) {
    const Conv2dFastTable* t = conv2d_fast_table(isa);
    if (!t || isa == Isa::kScalar) continue;
    ++tested;
    const int64_t n = t->lanes;
    for (int64_t w : {int64_t(1), n - 1, n + 1, 2 * n + 3, 3 * n, 5 * n + 1, 10 * n})
      for (int64_t stride : {1, 2})
        for (int64_t c : {int64_t(3), int64_t(12)}) {
          SCOPED_TRACE(::testing::Message() << isa_name(isa) << " w=" << w << " stride=" << stride << " c=" << c);
          Conv2dShape dw;
          dw.n = 2; dw.ic = dw.oc = dw.groups = c; dw.ih = 7; dw.iw = w; dw.kh = dw.kw = 3;
          dw.stride_h = dw.stride_w = stride; dw.pad_top = dw.pad_left = 1;
          dw.oh = conv_out_size(dw.ih, 3, stride, 1, 1, 1);
          dw.ow = conv_out_size(dw.iw, 3, stride, 1, 1, 1);
          Conv2dShape pw;
          pw.n = 2; pw.ic = c; pw.oc = 2 * c + 1; pw.ih = pw.oh = dw.oh; pw.iw = pw.ow = dw.ow;
          ASSERT_TRUE(conv2d_is_depthwise(dw) && conv2d_is_pointwise(pw));
          const auto x = random_vec(static_cast<size_t>(dw.n * c * dw.ih * dw.iw), seed++);
          const auto wd = random_vec(static_cast<size_t>(c * 9), seed++);
          const auto bd = random_vec(static_cast<size_t>(c), seed++);
          const auto wp = random_vec(static_cast<size_t>(pw.oc * c), seed++);
          const auto bp = random_vec(static_cast<size_t>(pw.oc), seed++);
          const bool bias = seed % 2 == 0;
          const Activation act_d = Activation::kSilu, act_p = seed % 3 == 0 ? Activation::kSigmoid : Activation::kNone;
          const int64_t plane = dw.oh * dw.ow;
          std::vector<float> mid(static_cast<size_t>(dw.n * c * plane)), want(static_cast<size_t>(pw.n * pw.oc * plane));
          conv2d_reference(dw, x.data(), wd.data(), bias ? bd.data() : nullptr, act_d, mid.data(), 0, dw.n * c);
          conv2d_reference(pw, mid.data(), wp.data(), bias ? bp.data() : nullptr, act_p, want.data(), 0, pw.n * pw.oc);
          const std::vector<float> packed = conv2d_pack_weights(pw, wp.data(), t->mr);
          std::vector<float> got(want.size() + 64, kGuard);
          Conv2dFastArgs da, pa;
          da.s = dw; da.x = x.data(); da.w = wd.data(); da.bias = bias ? bd.data() : nullptr; da.act = act_d;
          da.panel_len = conv2d_fast_panel_len(dw, t->lanes);
          pa.s = pw; pa.w = packed.data(); pa.bias = bias ? bp.data() : nullptr; pa.act = act_p; pa.y = got.data();
          std::vector<float> scratch(static_cast<size_t>(conv2d_fused_scratch_floats(dw, pw, t->lanes)), kGuard);
          for (int64_t img = 0; img < dw.n; ++img) {
            const int64_t cut = dw.oh / 2 + 1;  // not on a row-block boundary
            t->depthwise_pointwise_rows(da, pa, nullptr, img, 0, std::min(cut, dw.oh), scratch.data());
            t->depthwise_pointwise_rows(da, pa, nullptr, img, std::min(cut, dw.oh), dw.oh, scratch.data());
          }
          ASSERT_EQ(0, std::memcmp(got.data(), want.data(), want.size() * sizeof(float)));
          for (size_t i = want.size(); i < got.size(); ++i) ASSERT_EQ(got[i], kGuard) << "guard " << i - want.size();
          // A second 1x1 after it in the same pass (one output channel, as the head's class
          // map, or several): only its output is written.
          for (int64_t after_oc : {int64_t(1), int64_t(5)}) {
            SCOPED_TRACE(::testing::Message() << "after, oc=" << after_oc);
            Conv2dShape af = pw;
            af.ic = pw.oc;
            af.oc = after_oc;
            const auto wa = random_vec(static_cast<size_t>(af.oc * af.ic), seed++);
            const auto ba = random_vec(static_cast<size_t>(af.oc), seed++);
            std::vector<float> want_after(static_cast<size_t>(af.n * af.oc * plane));
            conv2d_reference(af, want.data(), wa.data(), bias ? ba.data() : nullptr, Activation::kNone, want_after.data(),
                             0, af.n * af.oc);
            const std::vector<float> packed_after = conv2d_pack_weights(af, wa.data(), t->mr);
            std::vector<float> got_after(want_after.size() + 64, kGuard), unused(want.size(), kGuard);
            Conv2dFastArgs aa;
            aa.s = af; aa.w = packed_after.data(); aa.bias = bias ? ba.data() : nullptr; aa.y = got_after.data();
            pa.y = unused.data();
            std::vector<float> scratch_after(static_cast<size_t>(conv2d_fused_scratch_floats(dw, pw, t->lanes, &af)),
                                             kGuard);
            for (int64_t img = 0; img < dw.n; ++img) {
              const int64_t cut = dw.oh / 2 + 1;
              t->depthwise_pointwise_rows(da, pa, &aa, img, 0, std::min(cut, dw.oh), scratch_after.data());
              t->depthwise_pointwise_rows(da, pa, &aa, img, std::min(cut, dw.oh), dw.oh, scratch_after.data());
            }
            ASSERT_EQ(0, std::memcmp(got_after.data(), want_after.data(), want_after.size() * sizeof(float)));
            for (size_t i = want_after.size(); i < got_after.size(); ++i) ASSERT_EQ(got_after[i], kGuard);
            for (float v : unused) ASSERT_EQ(v, kGuard) << "the middle 1x1's output was written";
            pa.y = got.data();
          }
        }
  }
  EXPECT_GT(tested, 0) << "no SIMD ISA available";
}

}  // namespace
}  // namespace irtrack

// The scalar reference kernels against independent formulas (written differently: float64,
// whole-tensor loops) and hand-worked values.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "kernels/conv/conv2d_reference.h"
#include "kernels/eltwise/exp_poly.h"
#include "kernels/eltwise/binary_reference.h"
#include "kernels/gemm/matmul_reference.h"
#include "kernels/pool/maxpool_reference.h"
#include "kernels/resize/resize_reference.h"
#include "kernels/softmax/softmax_reference.h"
#include "kernels/tensor/strided_copy.h"
#include "tests/engine/random_data.h"

namespace irtrack {
namespace {

using testing_data::random_vec;

struct ConvCase {
  int64_t n, ic, ih, iw, oc, kh, kw, sh, sw, pt, pl, pb, pr, dh, dw, groups;
};

class ConvVsNaive : public ::testing::TestWithParam<ConvCase> {};

TEST_P(ConvVsNaive, MatchesFloat64Formula) {
  const ConvCase c = GetParam();
  Conv2dShape s;
  s.n = c.n; s.ic = c.ic; s.ih = c.ih; s.iw = c.iw; s.oc = c.oc; s.kh = c.kh; s.kw = c.kw;
  s.stride_h = c.sh; s.stride_w = c.sw; s.pad_top = c.pt; s.pad_left = c.pl; s.dil_h = c.dh; s.dil_w = c.dw;
  s.groups = c.groups;
  s.oh = conv_out_size(c.ih, c.kh, c.sh, c.pt, c.pb, c.dh);
  s.ow = conv_out_size(c.iw, c.kw, c.sw, c.pl, c.pr, c.dw);
  ASSERT_GT(s.oh, 0);
  ASSERT_GT(s.ow, 0);
  const int64_t icg = c.ic / c.groups, ocg = c.oc / c.groups;
  const auto x = random_vec(static_cast<size_t>(c.n * c.ic * c.ih * c.iw), 1);
  const auto w = random_vec(static_cast<size_t>(c.oc * icg * c.kh * c.kw), 2);
  const auto b = random_vec(static_cast<size_t>(c.oc), 3);
  std::vector<float> y(static_cast<size_t>(c.n * c.oc * s.oh * s.ow), -7.0f);
  conv2d_reference(s, x.data(), w.data(), b.data(), Activation::kNone, y.data(), 0, c.n * c.oc);
  // The formula on a zero-padded copy of the input, in float64.
  const int64_t ph = c.ih + c.pt + c.pb, pw = c.iw + c.pl + c.pr;
  std::vector<double> xp(static_cast<size_t>(c.n * c.ic * ph * pw), 0.0);
  for (int64_t i = 0; i < c.n * c.ic; ++i)
    for (int64_t r = 0; r < c.ih; ++r)
      for (int64_t q = 0; q < c.iw; ++q)
        xp[static_cast<size_t>((i * ph + r + c.pt) * pw + q + c.pl)] = x[static_cast<size_t>((i * c.ih + r) * c.iw + q)];
  for (int64_t n = 0; n < c.n; ++n)
    for (int64_t o = 0; o < c.oc; ++o)
      for (int64_t r = 0; r < s.oh; ++r)
        for (int64_t q = 0; q < s.ow; ++q) {
          double acc = b[static_cast<size_t>(o)];
          const int64_t g = o / ocg;
          for (int64_t k = 0; k < icg; ++k)
            for (int64_t u = 0; u < c.kh; ++u)
              for (int64_t v = 0; v < c.kw; ++v)
                acc += xp[static_cast<size_t>(((n * c.ic + g * icg + k) * ph + r * c.sh + u * c.dh) * pw + q * c.sw + v * c.dw)] *
                       w[static_cast<size_t>(((o * icg + k) * c.kh + u) * c.kw + v)];
          const float got = y[static_cast<size_t>(((n * c.oc + o) * s.oh + r) * s.ow + q)];
          ASSERT_NEAR(got, acc, 1e-5 * (1 + std::fabs(acc))) << n << "," << o << "," << r << "," << q;
        }
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, ConvVsNaive,
    ::testing::Values(ConvCase{1, 3, 7, 9, 4, 3, 3, 1, 1, 1, 1, 1, 1, 1, 1, 1},   // 3x3 same
                      ConvCase{2, 4, 8, 5, 6, 3, 3, 2, 2, 1, 1, 1, 1, 1, 1, 1},   // stride 2, batch 2
                      ConvCase{1, 5, 6, 6, 3, 1, 1, 1, 1, 0, 0, 0, 0, 1, 1, 1},   // 1x1
                      ConvCase{1, 6, 9, 7, 6, 3, 3, 1, 1, 1, 1, 1, 1, 1, 1, 6},   // depthwise
                      ConvCase{1, 6, 9, 7, 6, 3, 3, 2, 2, 1, 1, 1, 1, 1, 1, 6},   // depthwise stride 2
                      ConvCase{1, 4, 8, 8, 6, 3, 3, 1, 1, 0, 2, 1, 0, 1, 1, 2},   // groups 2, asymmetric pads
                      ConvCase{1, 3, 9, 11, 2, 3, 2, 1, 2, 2, 1, 2, 1, 2, 3, 1},  // dilation, rectangular kernel
                      ConvCase{1, 2, 16, 16, 3, 4, 4, 4, 4, 0, 0, 0, 0, 1, 1, 1},  // AFPN 4x4 stride 4
                      ConvCase{1, 2, 16, 16, 3, 8, 8, 8, 8, 0, 0, 0, 0, 1, 1, 1},  // 8x8 stride 8
                      ConvCase{1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 1, 1, 1}));

TEST(Conv2dReference, FusedActivationIsTheActivationOfTheSum) {
  Conv2dShape s;
  s.ic = 3; s.ih = 5; s.iw = 4; s.oc = 2; s.kh = s.kw = 3; s.pad_top = s.pad_left = 1; s.oh = 5; s.ow = 4;
  const auto x = random_vec(60, 4), w = random_vec(54, 5), b = random_vec(2, 6);
  std::vector<float> plain(40), silu(40), sig(40);
  conv2d_reference(s, x.data(), w.data(), b.data(), Activation::kNone, plain.data(), 0, 2);
  conv2d_reference(s, x.data(), w.data(), b.data(), Activation::kSilu, silu.data(), 0, 2);
  conv2d_reference(s, x.data(), w.data(), b.data(), Activation::kSigmoid, sig.data(), 0, 2);
  for (size_t i = 0; i < 40; ++i) {
    EXPECT_EQ(silu[i], silu_ref(plain[i]));
    EXPECT_EQ(sig[i], sigmoid_ref(plain[i]));
  }
  // Splitting the planes (as threads do) gives the same bits.
  std::vector<float> parts(40);
  conv2d_reference(s, x.data(), w.data(), b.data(), Activation::kSilu, parts.data(), 0, 1);
  conv2d_reference(s, x.data(), w.data(), b.data(), Activation::kSilu, parts.data(), 1, 2);
  EXPECT_EQ(parts, silu);
}

TEST(Activations, HandValues) {
  EXPECT_FLOAT_EQ(sigmoid_ref(0.0f), 0.5f);
  EXPECT_FLOAT_EQ(silu_ref(0.0f), 0.0f);
  EXPECT_NEAR(silu_ref(1.0f), 0.7310585786, 1e-7);
  EXPECT_NEAR(silu_ref(-3.0f), -3.0 / (1.0 + std::exp(3.0)), 1e-7);
  EXPECT_EQ(sigmoid_ref(-200.0f), 0.0f);  // no NaN when exp overflows
}

// silu_ref folds exp_poly's special cases into clamps (activation_reference.h): the bits of
// x / (1 + exp_poly(-x)) from -88.3 up, within a few ULP of float64 SiLU there, and below it
// one tiny negative constant instead of values that end in -0 and NaN.
TEST(Activations, SiluKeepsTheExpPolyBitsAboveItsClampAndATinyConstantBelow) {
  const auto bits = [](float f) {
    int32_t b;
    std::memcpy(&b, &f, 4);
    return b;
  };
  int worst_ulp = 0;
  for (float x = -88.3f; x <= 100.0f; x += 0.00917f) {
    const float got = silu_ref(x);
    ASSERT_EQ(bits(got), bits(x / (1.0f + exp_poly(-x)))) << x;
    const double want = static_cast<double>(x) / (1.0 + std::exp(-static_cast<double>(x)));
    if (std::fabs(want) > 1e-30) worst_ulp = std::max(worst_ulp, std::abs(bits(got) - bits(static_cast<float>(want))));
  }
  EXPECT_LE(worst_ulp, 4);
  const float floor_value = silu_ref(-88.3f);
  EXPECT_LT(floor_value, 0.0f);
  EXPECT_GT(floor_value, -1e-36f);
  for (float x : {-88.31f, -88.72f, -88.73f, -200.0f, -1e30f, -std::numeric_limits<float>::max(),
                  -std::numeric_limits<float>::infinity()})
    EXPECT_EQ(bits(silu_ref(x)), bits(floor_value)) << x;
  EXPECT_EQ(silu_ref(std::numeric_limits<float>::infinity()), std::numeric_limits<float>::infinity());
  EXPECT_EQ(silu_ref(std::numeric_limits<float>::max()), std::numeric_limits<float>::max());
  EXPECT_TRUE(std::isnan(silu_ref(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_TRUE(std::isnan(silu_ref(-std::numeric_limits<float>::quiet_NaN())));
}

TEST(MaxPoolReference, HandValuesPaddingAndNan) {
  // 1x1x3x4, kernel 2, stride 1, pad 1 (left/top): padding never wins, even over negatives.
  const std::vector<float> x = {-1, -2, -3, -4, -5, -6, -7, -8, -9, -10, -11, -12};
  Pool2dShape s{1, 1, 3, 4, 3, 4, 2, 2, 1, 1, 1, 1, 1, 1};
  std::vector<float> y(12);
  maxpool2d_reference(s, x.data(), y.data(), 0, 1);
  const std::vector<float> want = {-1, -1, -2, -3, -1, -1, -2, -3, -5, -5, -6, -7};
  EXPECT_EQ(y, want);
  std::vector<float> xn = x;
  xn[5] = std::numeric_limits<float>::quiet_NaN();
  maxpool2d_reference(s, xn.data(), y.data(), 0, 1);
  EXPECT_TRUE(std::isnan(y[5]) && std::isnan(y[6]) && std::isnan(y[9]) && std::isnan(y[10]));
  EXPECT_EQ(y[0], -1.0f);
}

TEST(ResizeReference, BilinearHalfPixelAndNearestHandValues) {
  const std::vector<float> x = {1, 2, 3, 4};  // 2x2
  const auto t = resize_axis_taps(true, ResizeCoord::kHalfPixel, ResizeNearest::kFloor, 2, 4, 2.0f);
  std::vector<float> y(16);
  resize2d_reference(true, t, t, x.data(), 2, 2, y.data(), 0, 1);
  // Row weights (1, .75/.25, .25/.75, 1) on rows [1 2] and [3 4].
  const std::vector<float> want = {1, 1.25f, 1.75f, 2, 1.5f, 1.75f, 2.25f, 2.5f, 2.5f, 2.75f, 3.25f, 3.5f, 3, 3.25f, 3.75f, 4};
  EXPECT_EQ(y, want);
  const auto tn = resize_axis_taps(false, ResizeCoord::kAsymmetric, ResizeNearest::kFloor, 2, 4, 2.0f);
  resize2d_reference(false, tn, tn, x.data(), 2, 2, y.data(), 0, 1);
  const std::vector<float> rep = {1, 1, 2, 2, 1, 1, 2, 2, 3, 3, 4, 4, 3, 3, 4, 4};
  EXPECT_EQ(y, rep);
  const auto ta = resize_axis_taps(true, ResizeCoord::kAlignCorners, ResizeNearest::kFloor, 2, 3, 1.5f);
  std::vector<float> y3(9);
  resize2d_reference(true, ta, ta, x.data(), 2, 2, y3.data(), 0, 1);
  EXPECT_EQ(y3[1], 1.5f);
  EXPECT_EQ(y3[4], 2.5f);
  EXPECT_EQ(y3[8], 4.0f);
}

TEST(SoftmaxReference, AxisInTheMiddleAndLargeValues) {
  // [2, 3, 2], softmax over the middle axis.
  const std::vector<float> x = {0, 1000, 1, 1001, 2, 1002, -1, 5, -1, 5, -1, 5};
  std::vector<float> y(12);
  softmax_reference(x.data(), y.data(), 2, 3, 2, 0, 4);
  const double e0 = 1 / (1 + std::exp(1.0) + std::exp(2.0));
  EXPECT_NEAR(y[0], e0, 1e-7);
  EXPECT_NEAR(y[1], e0, 1e-7);  // shifted by 1000: no overflow
  EXPECT_NEAR(y[4], std::exp(2.0) * e0, 1e-7);
  for (int k = 6; k < 12; ++k) EXPECT_NEAR(y[static_cast<size_t>(k)], 1.0 / 3, 1e-7);
}

TEST(MatMulReference, MatchesFloat64) {
  const int64_t m = 5, k = 17, n = 7;
  const auto a = random_vec(static_cast<size_t>(m * k), 8), b = random_vec(static_cast<size_t>(k * n), 9);
  std::vector<float> c(static_cast<size_t>(m * n));
  matmul_reference(a.data(), b.data(), c.data(), m, k, n, 0, m);
  for (int64_t i = 0; i < m; ++i)
    for (int64_t j = 0; j < n; ++j) {
      double acc = 0;
      for (int64_t p = 0; p < k; ++p) acc += static_cast<double>(a[static_cast<size_t>(i * k + p)]) * b[static_cast<size_t>(p * n + j)];
      EXPECT_NEAR(c[static_cast<size_t>(i * n + j)], acc, 1e-5);
    }
}

TEST(BinaryReference, BroadcastsEveryElementAndIntegerDivision) {
  NdShape out;
  out.rank = 3;
  out.d[0] = 2; out.d[1] = 4; out.d[2] = 3;
  std::vector<float> a = {1, 2, 3, 4, 5, 6};  // [2, 1, 3]
  std::vector<float> b = {10, 20, 30, 40};    // [4, 1]
  const int64_t sa[3] = {3, 0, 1}, sb[3] = {0, 1, 0};
  std::vector<float> y(24);
  binary_reference<float>(BinaryOp::kSub, out, a.data(), sa, b.data(), sb, y.data(), 0, 8);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(y[static_cast<size_t>((i * 4 + j) * 3 + k)], a[static_cast<size_t>(i * 3 + k)] - b[static_cast<size_t>(j)]);
  NdShape one;
  one.rank = 1;
  one.d[0] = 4;
  const std::vector<int64_t> p = {7, -7, 7, 5}, q = {2, 2, 0, -5};
  const int64_t s1[1] = {1};
  std::vector<int64_t> r(4);
  binary_reference<int64_t>(BinaryOp::kDiv, one, p.data(), s1, q.data(), s1, r.data(), 0, 1);
  EXPECT_EQ(r, (std::vector<int64_t>{3, -3, 0, -1}));  // truncation; /0 gives 0, never a trap
}

TEST(StridedCopy, TransposeAndReverse) {
  const std::vector<int32_t> x = {0, 1, 2, 3, 4, 5};  // [2, 3]
  NdShape d;
  d.rank = 2;
  d.d[0] = 3; d.d[1] = 2;
  const int64_t st[2] = {1, 3};
  std::vector<int32_t> y(6);
  strided_copy(4, d, reinterpret_cast<const uint8_t*>(x.data()), st, reinterpret_cast<uint8_t*>(y.data()));
  EXPECT_EQ(y, (std::vector<int32_t>{0, 3, 1, 4, 2, 5}));
  NdShape r;
  r.rank = 1;
  r.d[0] = 6;
  const int64_t back[1] = {-1};
  strided_copy(4, r, reinterpret_cast<const uint8_t*>(x.data() + 5), back, reinterpret_cast<uint8_t*>(y.data()));
  EXPECT_EQ(y, (std::vector<int32_t>{5, 4, 3, 2, 1, 0}));
}

// Every element of a strided copy against its definition, for 4-byte elements (the tiled
// path whenever the inner stride is not 1) and 2-byte ones: transposes of the last two axes
// with sizes around the tile, a 4-D permutation, a broadcast axis, a reversed axis, row
// ranges split as threads split them.
TEST(StridedCopy, EveryElementWhereItsStridesSay) {
  struct Case { std::vector<int64_t> dims, strides; int64_t base; };
  const std::vector<Case> cases = {
      {{3, 2}, {1, 3}, 0},                  // [2, 3] transposed
      {{33, 17}, {1, 33}, 0},               // [17, 33] transposed: partial tiles both ways
      {{2, 20, 31}, {620, 1, 20}, 0},       // batched [31, 20] transposed
      {{16, 4, 40}, {40, 640, 1}, 0},       // inner stride 1: rows copied whole
      {{3, 5, 7, 2}, {2, 42, 6, 1}, 0},     // a 4-D permutation, inner stride 1
      {{4, 18}, {0, 4}, 0},                 // broadcast rows, strided columns
      {{5, 19}, {1, -5}, 90},               // reversed columns
      {{27, 2}, {1, 27}, 0}};               // the head's [N, 2] -> [2, N] shape, small
  for (const Case& c : cases) {
    NdShape d;
    d.rank = static_cast<int>(c.dims.size());
    int64_t rows = 1, inner = c.dims.back();
    for (int j = 0; j < d.rank; ++j) d.d[j] = c.dims[static_cast<size_t>(j)];
    for (int j = 0; j + 1 < d.rank; ++j) rows *= d.d[j];
    std::vector<int32_t> x(4000);  // the largest offset of any case (2559) is inside, values fit int16
    for (size_t i = 0; i < x.size(); ++i) x[i] = static_cast<int32_t>(i * 7 + 3);
    std::vector<int32_t> want(static_cast<size_t>(rows * inner));
    for (int64_t e = 0; e < rows * inner; ++e) {
      int64_t rem = e, off = c.base;
      for (int j = d.rank - 1; j >= 0; --j) {
        off += (rem % d.d[j]) * c.strides[static_cast<size_t>(j)];
        rem /= d.d[j];
      }
      want[static_cast<size_t>(e)] = x[static_cast<size_t>(off)];
    }
    std::vector<int32_t> got(want.size() + 4, -1);
    const int64_t cut = rows / 3 + 1;  // split mid-tile
    const auto* src = reinterpret_cast<const uint8_t*>(x.data() + c.base);
    strided_copy_rows(4, d, src, c.strides.data(), reinterpret_cast<uint8_t*>(got.data()), 0, std::min(cut, rows));
    strided_copy_rows(4, d, src, c.strides.data(), reinterpret_cast<uint8_t*>(got.data()), std::min(cut, rows), rows);
    for (size_t i = 0; i < want.size(); ++i) ASSERT_EQ(want[i], got[i]) << "element " << i << " of case " << &c - cases.data();
    EXPECT_EQ(got[want.size()], -1);
    // The same copy of 2-byte elements (the generic path).
    std::vector<int16_t> x16(x.begin(), x.end()), got16(want.size(), -1);
    strided_copy(2, d, reinterpret_cast<const uint8_t*>(x16.data() + c.base), c.strides.data(),
                 reinterpret_cast<uint8_t*>(got16.data()));
    for (size_t i = 0; i < want.size(); ++i) ASSERT_EQ(static_cast<int16_t>(want[i]), got16[i]) << "2-byte element " << i << " of case " << &c - cases.data();
  }
}

}  // namespace
}  // namespace irtrack

namespace irtrack {
namespace {

TEST(ExpPoly, WithinTwoUlpOfTheTrueValueAndSpecialValues) {
  int worst = 0;
  for (float x = -87.0f; x <= 88.0f; x += 0.00731f) {
    const float got = exp_poly(x);
    const float want = static_cast<float>(std::exp(static_cast<double>(x)));
    int32_t a, b;
    std::memcpy(&a, &got, 4);
    std::memcpy(&b, &want, 4);
    worst = std::max(worst, std::abs(a - b));
  }
  EXPECT_LE(worst, 2);
  EXPECT_EQ(exp_poly(0.0f), 1.0f);
  EXPECT_TRUE(std::isnan(exp_poly(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_EQ(exp_poly(100.0f), std::numeric_limits<float>::infinity());
  EXPECT_EQ(exp_poly(std::numeric_limits<float>::infinity()), std::numeric_limits<float>::infinity());
  const float tiny = exp_poly(-1000.0f);
  EXPECT_GE(tiny, 0.0f);
  EXPECT_LT(tiny, 1e-37f);
}

}  // namespace
}  // namespace irtrack

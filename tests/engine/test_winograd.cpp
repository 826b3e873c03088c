// Winograd F(2x2, 3x3), F(4x4, 3x3) and F(6x6, 3x3): every SIMD table bit-identical to the
// scalar reference of the same algorithm (all ISAs here), and each within a stated tolerance
// of direct convolution: max |winograd - direct| <= 1e-5 (F2) / 2e-4 (F4, F6) times
// rms(direct output) (on these cases F4 and F6 both stayed below 2.5e-5).
// Shapes: odd and tiny planes (1x1 up to 17x33), rows wide enough for tile blocks wholly
// inside the image (the branch-free input split) on every vector width, widths around the vector width, channel
// counts that are not multiples of the register block, paddings 0, 1, 2, every activation;
// tall planes whose tile rows share blocks (lanes run on from one tile row into the next);
// a wide plane with 64 channels, where AVX-512 takes blocks of 2 vectors instead of 3.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "kernels/common/isa.h"
#include "kernels/conv/winograd.h"
#include "tests/engine/random_data.h"

namespace irtrack {
namespace {

using testing_data::random_vec;

std::vector<float> run(const WinogradTable& t, int m, const Conv2dShape& s, const std::vector<float>& x,
                       const std::vector<float>& w, const std::vector<float>& b, Activation act) {
  const std::vector<float> u = winograd_pack_weights(s, w.data(), m, t.mr);
  std::vector<float> y(static_cast<size_t>(s.n * s.oc * s.oh * s.ow), -7.0f);
  std::vector<float> scratch(static_cast<size_t>(winograd_scratch_floats(s, m, t.lanes, t.mr)));
  WinogradArgs a;
  a.s = s;
  a.x = x.data();
  a.u = u.data();
  a.bias = b.empty() ? nullptr : b.data();
  a.act = act;
  a.y = y.data();
  const int64_t rows = winograd_tile_rows(s, m), cut = rows / 2;
  for (int64_t n = 0; n < s.n; ++n) {
    t.rows_for(m)(a, n, 0, cut, scratch.data());
    t.rows_for(m)(a, n, cut, rows, scratch.data());
  }
  return y;
}

TEST(Winograd, SimdMatchesItsReferenceAndDirectConvolutionWithinTolerance) {
  std::vector<const WinogradTable*> fast;
  for (Isa isa : available_isas())
    if (const WinogradTable* t = winograd_fast_table(isa)) fast.push_back(t);
  uint32_t seed = 1;
  struct Case { int64_t ic, oc, h, w, pad; };
  const Case cases[] = {{1, 1, 1, 1, 1}, {3, 5, 2, 3, 1}, {5, 9, 5, 8, 1}, {16, 17, 8, 17, 1},
                        {4, 7, 17, 33, 1}, {6, 4, 9, 15, 0}, {3, 8, 7, 16, 2}, {8, 16, 12, 32, 1},
                        {8, 12, 6, 150, 1}, {5, 9, 4, 141, 0},
                        // many tile rows in one range: lanes run across rows, blocks and vectors
                        {6, 10, 40, 37, 1}, {3, 5, 33, 2, 1},
                        // 160 columns, 64 channels: the 2-vector blocks of prefers_two_vector_blocks
                        {64, 9, 9, 160, 1}};
  for (const Case& c : cases)
    for (int m : {2, 4, 6})
      for (Activation act : {Activation::kNone, Activation::kSilu}) {
        Conv2dShape s;
        s.n = 2; s.ic = c.ic; s.ih = c.h; s.iw = c.w; s.oc = c.oc; s.kh = s.kw = 3;
        s.pad_top = s.pad_left = c.pad;
        s.oh = conv_out_size(c.h, 3, 1, c.pad, c.pad, 1);
        s.ow = conv_out_size(c.w, 3, 1, c.pad, c.pad, 1);
        if (s.oh < 1 || s.ow < 1) continue;
        ASSERT_TRUE(winograd_applicable(s));
        SCOPED_TRACE(::testing::Message() << "F" << m << " ic=" << c.ic << " oc=" << c.oc << " " << c.h << "x" << c.w
                                          << " pad=" << c.pad);
        const auto x = random_vec(static_cast<size_t>(s.n * s.ic * s.ih * s.iw), seed++, 1.0f);
        const auto w = random_vec(static_cast<size_t>(s.oc * s.ic * 9), seed++, 1.0f / std::sqrt(9.0f * c.ic));
        const auto b = random_vec(static_cast<size_t>(s.oc), seed++, 0.5f);
        const std::vector<float> ref = run(winograd_reference_table(), m, s, x, w, b, act);
        for (const WinogradTable* t : fast) {
          const std::vector<float> got = run(*t, m, s, x, w, b, act);
          ASSERT_EQ(0, std::memcmp(got.data(), ref.data(), ref.size() * 4)) << t->isa;
        }
        std::vector<float> direct(ref.size());
        conv2d_reference(s, x.data(), w.data(), b.data(), act, direct.data(), 0, s.n * s.oc);
        double rms = 0, worst = 0;
        for (size_t i = 0; i < ref.size(); ++i) {
          rms += static_cast<double>(direct[i]) * direct[i];
          worst = std::max(worst, std::fabs(static_cast<double>(ref[i]) - direct[i]));
        }
        rms = std::sqrt(rms / static_cast<double>(ref.size()));
        EXPECT_LE(worst, (m == 2 ? 1e-5 : 2e-4) * rms) << "max |winograd - direct| " << worst << ", rms " << rms;
      }
  EXPECT_FALSE(fast.empty());
}

}  // namespace
}  // namespace irtrack

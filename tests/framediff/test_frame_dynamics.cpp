// Frame-level gray, frame difference, the start-of-sequence rule, and bad input.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "kernels/framediff/frame_dynamics.h"

namespace irtrack {
namespace {

struct Image {
  std::vector<uint8_t> px;
  int w, h;
  ptrdiff_t stride;
  Image(int w_, int h_, int pad, uint8_t fill = 0) : px(static_cast<size_t>((w_ + pad) * h_), fill), w(w_), h(h_), stride(w_ + pad) {}
  Plane8 plane() { return {px.data(), w, h, stride}; }
  ConstPlane8 cplane() const { return {px.data(), w, h, stride}; }
  uint8_t at(int x, int y) const { return px[static_cast<size_t>(y * stride + x)]; }
};

Image random_image(std::mt19937* rng, int w, int h, int pad) {
  Image im(w, h, pad);
  for (auto& v : im.px) v = static_cast<uint8_t>((*rng)());
  return im;
}

TEST(FrameDynamics, GrayFromPaddedBgrAndGray16Frames) {
  std::mt19937 rng(5);
  for (int w : {1, 17, 640}) {
    const int h = 3, pad_bytes = 5;
    std::vector<uint8_t> bgr(static_cast<size_t>((3 * w + pad_bytes) * h));
    for (auto& v : bgr) v = static_cast<uint8_t>(rng());
    Image out(w, h, 3);
    FrameView f{bgr.data(), w, h, 3 * w + pad_bytes, PixelFormat::kBgr8};
    ASSERT_TRUE(convert_to_gray(f, out.plane()).ok());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const uint8_t* p = &bgr[static_cast<size_t>(y * (3 * w + pad_bytes) + 3 * x)];
        ASSERT_EQ(out.at(x, y), (p[0] + p[1] + p[2]) / 3);
      }
    std::vector<uint16_t> raw(static_cast<size_t>((w + 2) * h));
    for (auto& v : raw) v = static_cast<uint16_t>(rng());
    FrameView f16{raw.data(), w, h, static_cast<ptrdiff_t>((w + 2) * 2), PixelFormat::kGray16};
    ASSERT_TRUE(convert_to_gray(f16, out.plane()).ok());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const int v = raw[static_cast<size_t>(y * (w + 2) + x)];
        // Default window: v * 255 / 65535 in float32, truncated: v / 257 within float rounding.
        ASSERT_NEAR(out.at(x, y), v / 257, 1) << v;
      }
  }
}

TEST(FrameDynamics, GrayRejectsBadFrames) {
  uint8_t buf[64] = {};
  Image out(4, 2, 0);
  EXPECT_FALSE(convert_to_gray({nullptr, 4, 2, 12, PixelFormat::kBgr8}, out.plane()).ok());
  EXPECT_FALSE(convert_to_gray({buf, 0, 2, 12, PixelFormat::kBgr8}, out.plane()).ok());
  const Status st = convert_to_gray({buf, 4, 2, 11, PixelFormat::kBgr8}, out.plane());
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("stride"), std::string::npos);
  EXPECT_FALSE(convert_to_gray({buf, 4, 2, 9, PixelFormat::kGray16}, out.plane()).ok());  // odd stride
  EXPECT_FALSE(convert_to_gray({buf, 5, 2, 5, PixelFormat::kGray8}, out.plane()).ok());  // size mismatch
  EXPECT_FALSE(convert_to_gray({buf, 4, 2, 8, PixelFormat::kGray16}, out.plane(), {100, 100}).ok());
}

TEST(FrameDynamics, FrameDifferenceOnPaddedStrides) {
  std::mt19937 rng(6);
  for (int w : {1, 63, 65, 641}) {
    const int h = 4;
    Image a = random_image(&rng, w, h, 7), b = random_image(&rng, w, h, 0), c = random_image(&rng, w, h, 1);
    Image d1(w, h, 2), d2(w, h, 9);
    ASSERT_TRUE(frame_difference(a.cplane(), b.cplane(), c.cplane(), d1.plane(), d2.plane()).ok());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        ASSERT_EQ(d1.at(x, y), std::abs(a.at(x, y) - b.at(x, y)));
        ASSERT_EQ(d2.at(x, y), std::abs(a.at(x, y) - c.at(x, y)));
      }
  }
}

TEST(FrameDynamics, FrameDifferenceRejectsMismatchedAndNullFrames) {
  Image a(8, 4, 0), b(8, 5, 0), d1(8, 4, 0), d2(8, 4, 0);
  Status st = frame_difference(a.cplane(), b.cplane(), a.cplane(), d1.plane(), d2.plane());
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("sizes differ"), std::string::npos);
  ConstPlane8 null_plane{nullptr, 8, 4, 8};
  EXPECT_FALSE(frame_difference(null_plane, a.cplane(), a.cplane(), d1.plane(), d2.plane()).ok());
  ConstPlane8 bad_stride{a.px.data(), 8, 4, 7};
  EXPECT_FALSE(frame_difference(bad_stride, a.cplane(), a.cplane(), d1.plane(), d2.plane()).ok());
}

TEST(FrameDynamics, HistoryStartRuleAndSteadyState) {
  Image f0(5, 2, 0, 10), f1(5, 2, 3, 30), f2(5, 2, 0, 70), f3(5, 2, 1, 100);
  FrameHistory h;
  // Frame 0: both history frames are frame 0 itself.
  EXPECT_EQ(h.prev(f0.cplane()).data, f0.cplane().data);
  EXPECT_EQ(h.prev2(f0.cplane()).data, f0.cplane().data);
  ASSERT_TRUE(h.push(f0.cplane()).ok());
  // Frame 1: t-1 = t-2 = frame 0.
  EXPECT_EQ(h.prev(f1.cplane()).data[0], 10);
  EXPECT_EQ(h.prev2(f1.cplane()).data[0], 10);
  ASSERT_TRUE(h.push(f1.cplane()).ok());
  EXPECT_EQ(h.prev(f2.cplane()).data[4], 30);
  EXPECT_EQ(h.prev2(f2.cplane()).data[4], 10);
  ASSERT_TRUE(h.push(f2.cplane()).ok());
  EXPECT_EQ(h.prev(f3.cplane()).row(1)[4], 70);
  EXPECT_EQ(h.prev2(f3.cplane()).row(1)[4], 30);
  Image other(6, 2, 0);
  EXPECT_FALSE(h.push(other.cplane()).ok());
  h.reset();
  EXPECT_TRUE(h.push(other.cplane()).ok());
}

}  // namespace
}  // namespace irtrack

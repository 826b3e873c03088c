// Letterbox geometry against ultralytics' rules, including Python's half-to-even rounding.
#include <gtest/gtest.h>

#include "kernels/boxes/letterbox.h"

namespace irtrack {
namespace {

TEST(Letterbox, SameSizeIsIdentity) {
  Letterbox lb;
  ASSERT_TRUE(make_letterbox(640, 512, 640, 512, &lb).ok());
  EXPECT_EQ(lb.scaled_w, 640);
  EXPECT_EQ(lb.scaled_h, 512);
  EXPECT_EQ(lb.pad_left, 0);
  EXPECT_EQ(lb.pad_top, 0);
  const Detection d = letterbox_unmap(lb, {10.5f, 20.25f, 30, 40, 0.5f, 0});
  EXPECT_EQ(d.x1, 10.5f);
  EXPECT_EQ(d.y1, 20.25f);
}

TEST(Letterbox, PadsTheShortSideAndUnmapsBack) {
  Letterbox lb;
  ASSERT_TRUE(make_letterbox(1920, 1080, 640, 640, &lb).ok());
  EXPECT_EQ(lb.scaled_w, 640);
  EXPECT_EQ(lb.scaled_h, 360);
  EXPECT_EQ(lb.pad_top, 140);
  EXPECT_EQ(lb.unmap_pad_y, 140);
  const Detection d = letterbox_unmap(lb, {320, 140, 640, 500, 0.5f, 0});
  EXPECT_FLOAT_EQ(d.x1, 960.0f);
  EXPECT_FLOAT_EQ(d.y1, 0.0f);
  EXPECT_FLOAT_EQ(d.x2, 1920.0f);
  EXPECT_FLOAT_EQ(d.y2, 1080.0f);
  // Outside the frame: clipped.
  const Detection c = letterbox_unmap(lb, {-50, 100, 700, 600, 0.5f, 0});
  EXPECT_EQ(c.x1, 0.0f);
  EXPECT_EQ(c.y1, 0.0f);
  EXPECT_EQ(c.x2, 1920.0f);
  EXPECT_EQ(c.y2, 1080.0f);
}

TEST(Letterbox, HalfPixelPaddingRoundsAsPython) {
  // 512x507 into 512x512: dh = 2.5 -> top = round(2.4) = 2 (bottom would be round(2.6) = 3).
  Letterbox lb;
  ASSERT_TRUE(make_letterbox(512, 507, 512, 512, &lb).ok());
  EXPECT_EQ(lb.scaled_h, 507);
  EXPECT_EQ(lb.pad_top, 2);
  // 640x512 frame into 640x513: dh = 0.5 -> round(0.4) = 0.
  ASSERT_TRUE(make_letterbox(640, 512, 640, 513, &lb).ok());
  EXPECT_EQ(lb.pad_top, 0);
}

TEST(Letterbox, RejectsNonPositiveSizes) {
  Letterbox lb;
  EXPECT_FALSE(make_letterbox(0, 512, 640, 640, &lb).ok());
  EXPECT_FALSE(make_letterbox(640, 512, 640, -1, &lb).ok());
}

}  // namespace
}  // namespace irtrack

// Offline gap filler: interior gaps interpolated, trailing gaps held, leading gaps empty.
#include <gtest/gtest.h>

#include "engine/tracker/gap_fill.h"

namespace irtrack {
namespace {

TEST(GapFill, InterpolatesHoldsAndLeavesLeadingGaps) {
  std::vector<OptionalXywh> t(7);
  t[1] = {true, {10, 20, 4, 4}};
  t[4] = {true, {40, 50, 10, 4}};
  fill_track_gaps(&t);
  EXPECT_FALSE(t[0].present);
  ASSERT_TRUE(t[2].present && t[3].present);
  EXPECT_DOUBLE_EQ(t[2].box.x, 20);
  EXPECT_DOUBLE_EQ(t[2].box.y, 30);
  EXPECT_DOUBLE_EQ(t[2].box.w, 6);
  EXPECT_DOUBLE_EQ(t[3].box.x, 30);
  EXPECT_DOUBLE_EQ(t[3].box.w, 8);
  ASSERT_TRUE(t[5].present && t[6].present);
  EXPECT_DOUBLE_EQ(t[6].box.x, 40);
  EXPECT_DOUBLE_EQ(t[6].box.w, 10);
}

TEST(GapFill, EmptyAndFullTracksAreUnchanged) {
  std::vector<OptionalXywh> none(3);
  fill_track_gaps(&none);
  for (const auto& f : none) EXPECT_FALSE(f.present);
  std::vector<OptionalXywh> full = {{true, {1, 2, 3, 4}}, {true, {5, 6, 7, 8}}};
  fill_track_gaps(&full);
  EXPECT_DOUBLE_EQ(full[1].box.x, 5);
}

}  // namespace
}  // namespace irtrack

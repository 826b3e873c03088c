// Frame naming and order.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "engine/formats/frame_key.h"

namespace irtrack {
namespace {

TEST(FrameKey, SplitsSequenceAndStem) {
  std::string s, f;
  ASSERT_TRUE(split_image_id("/mnt/x/test2/4_1/000205.png", &s, &f).ok());
  EXPECT_EQ(s, "4_1");
  EXPECT_EQ(f, "000205");
  ASSERT_TRUE(split_image_id("seq/a.b.jpg", &s, &f).ok());
  EXPECT_EQ(f, "a.b");
  EXPECT_FALSE(split_image_id("000205.png", &s, &f).ok());
  EXPECT_FALSE(split_image_id("seq/", &s, &f).ok());
  EXPECT_FALSE(split_image_id("/000205.png", &s, &f).ok());
}

TEST(FrameKey, NumericNamesSortByValueBeforeText) {
  std::vector<std::string> v = {"10", "b", "000009", "9", "a", "100", "0010"};
  std::sort(v.begin(), v.end(), frame_name_less);
  EXPECT_EQ(v, (std::vector<std::string>{"000009", "9", "0010", "10", "100", "a", "b"}));
  // Huge numbers compare without overflow.
  EXPECT_TRUE(frame_name_less("99999999999999999999", "100000000000000000000"));
}

}  // namespace
}  // namespace irtrack

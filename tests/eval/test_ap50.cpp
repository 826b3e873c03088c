// AP@50 on hand-computed rankings.
#include <gtest/gtest.h>

#include "engine/eval/ap50.h"

namespace irtrack {
namespace {

LabelFrame present(double x, double y) { return {true, true, {x, y, 10, 10}}; }

TEST(Ap50, PerfectDetectionsGiveOne) {
  const std::vector<LabelFrame> gt = {present(0, 0), present(5, 5)};
  std::vector<FrameDetections> d(2);
  d[0] = {{{0, 0, 10, 10}}, {0.9}};
  d[1] = {{{5, 5, 10, 10}}, {0.8}};
  double ap = 0;
  ASSERT_TRUE(average_precision_50(d, gt, &ap).ok());
  EXPECT_DOUBLE_EQ(ap, 1.0);
}

TEST(Ap50, FalsePositiveRankedFirstAndAMiss) {
  // Ranked: FP (0.9), TP (0.8), TP (0.7); third target missed.
  // precision 0, 1/2, 2/3 at recall 0, 1/3, 2/3 -> envelope 2/3, 2/3, 2/3 ->
  // AP = 1/3 * 2/3 + 1/3 * 2/3 = 4/9.
  const std::vector<LabelFrame> gt = {present(0, 0), present(0, 0), present(0, 0)};
  std::vector<FrameDetections> d(3);
  d[0] = {{{50, 50, 10, 10}, {0, 0, 10, 10}}, {0.9, 0.8}};
  d[1] = {{{0, 0, 10, 10}}, {0.7}};
  double ap = 0;
  ASSERT_TRUE(average_precision_50(d, gt, &ap).ok());
  EXPECT_NEAR(ap, 4.0 / 9.0, 1e-12);
}

TEST(Ap50, DuplicateOnOneTargetIsAFalsePositive) {
  // Ranked: TP (0.9), duplicate on the same target (0.8, FP), TP in frame 1 (0.7).
  // precision 1, 1/2, 2/3 at recall 1/2, 1/2, 1 -> AP = 1/2 * 1 + 1/2 * 2/3 = 5/6.
  const std::vector<LabelFrame> gt = {present(0, 0), present(0, 0)};
  std::vector<FrameDetections> d(2);
  d[0] = {{{0, 0, 10, 10}, {1, 0, 10, 10}}, {0.9, 0.8}};
  d[1] = {{{0, 0, 10, 10}}, {0.7}};
  double ap = 0;
  ASSERT_TRUE(average_precision_50(d, gt, &ap).ok());
  EXPECT_NEAR(ap, 5.0 / 6.0, 1e-12);
}

TEST(Ap50, IouOfExactlyOneHalfIsAHit) {
  const std::vector<LabelFrame> gt = {present(0, 0)};
  std::vector<FrameDetections> d(1);
  d[0] = {{{0, 0, 10, 20}}, {0.9}};  // 100 / 200
  double ap = 0;
  ASSERT_TRUE(average_precision_50(d, gt, &ap).ok());
  EXPECT_DOUBLE_EQ(ap, 1.0);
  d[0] = {{{0, 0, 10, 20.5}}, {0.9}};
  ASSERT_TRUE(average_precision_50(d, gt, &ap).ok());
  EXPECT_DOUBLE_EQ(ap, 0.0);
  EXPECT_FALSE(average_precision_50({}, {}, &ap).ok());
}

}  // namespace
}  // namespace irtrack

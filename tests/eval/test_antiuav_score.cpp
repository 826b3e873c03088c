// Anti-UAV score on hand-computed sequences.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/eval/antiuav_score.h"

namespace irtrack {
namespace {

LabelFrame present(double x, double y, double w, double h) { return {true, true, {x, y, w, h}}; }
LabelFrame absent() { return {false, false, {0, 0, 0, 0}}; }
OptionalXywh box(double x, double y, double w, double h) { return {true, {x, y, w, h}}; }
OptionalXywh empty() { return {}; }

TEST(AntiUavScore, AllPresentWithMissesPaysThePenalty) {
  const std::vector<LabelFrame> gt(4, present(0, 0, 10, 10));
  // IoU 1, 1/3 (half shifted), 0 (empty), 0 (no overlap).
  const std::vector<OptionalXywh> pred = {box(0, 0, 10, 10), box(5, 0, 10, 10), empty(),
                                          box(20, 20, 5, 5)};
  SequenceScore s;
  ASSERT_TRUE(score_sequence(pred, gt, &s).ok());
  EXPECT_EQ(s.scored_frames, 4);
  EXPECT_EQ(s.present_frames, 4);
  EXPECT_EQ(s.missed_frames, 2);
  EXPECT_NEAR(s.mean, (1.0 + 1.0 / 3.0) / 4.0, 1e-12);
  EXPECT_NEAR(s.penalty, 0.2 * std::pow(0.5, 0.3), 1e-12);
  EXPECT_NEAR(s.score, 1.0 / 3.0 - 0.2 * std::pow(0.5, 0.3), 1e-12);
}

TEST(AntiUavScore, AbsentFramesRewardEmptyPredictions) {
  const std::vector<LabelFrame> gt = {absent(), absent(), present(0, 0, 4, 4)};
  const std::vector<OptionalXywh> pred = {empty(), box(1, 1, 2, 2), box(0, 0, 4, 4)};
  SequenceScore s;
  ASSERT_TRUE(score_sequence(pred, gt, &s).ok());
  EXPECT_NEAR(s.mean, 2.0 / 3.0, 1e-12);
  EXPECT_EQ(s.present_frames, 1);
  EXPECT_EQ(s.missed_frames, 0);
  EXPECT_EQ(s.penalty, 0.0);
  EXPECT_NEAR(s.score, 2.0 / 3.0, 1e-12);
}

TEST(AntiUavScore, TinyOverlapCountsAsMissed) {
  // IoU = 0.001 * 10 / (100 + 100 - 0.01) ~ 5e-5 > 1e-5: not missed; 1e-7 overlap: missed.
  const std::vector<LabelFrame> gt(2, present(0, 0, 10, 10));
  const std::vector<OptionalXywh> pred = {box(9.999, 0, 10, 10), box(9.9999999, 0, 10, 10)};
  SequenceScore s;
  ASSERT_TRUE(score_sequence(pred, gt, &s).ok());
  EXPECT_EQ(s.missed_frames, 1);
}

TEST(AntiUavScore, TouchingBoxesHaveZeroIou) {
  EXPECT_EQ(antiuav_iou({0, 0, 10, 10}, {10, 0, 10, 10}), 0.0);
  EXPECT_NEAR(antiuav_iou({0, 0, 10, 10}, {5, 5, 10, 10}), 25.0 / 175.0, 1e-15);
}

TEST(AntiUavScore, PresentFramesWithoutARectAreSkipped) {
  const std::vector<LabelFrame> gt = {{true, false, {0, 0, 0, 0}}, present(0, 0, 4, 4)};
  const std::vector<OptionalXywh> pred = {empty(), box(0, 0, 4, 4)};
  SequenceScore s;
  ASSERT_TRUE(score_sequence(pred, gt, &s).ok());
  EXPECT_EQ(s.scored_frames, 1);
  EXPECT_EQ(s.score, 1.0);
}

TEST(AntiUavScore, LengthMismatchIsAnError) {
  SequenceScore s;
  const Status st = score_sequence({empty()}, {absent(), absent()}, &s);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("1 frames but the labels have 2"), std::string::npos);
  EXPECT_FALSE(score_sequence({}, {}, &s).ok());
}

}  // namespace
}  // namespace irtrack

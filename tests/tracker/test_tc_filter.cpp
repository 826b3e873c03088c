// TC-Filtering, both published forms, on constructed trajectories.
#include <gtest/gtest.h>

#include <vector>

#include "engine/tracker/tc_filter.h"
#include "engine/tracker/track_state.h"

namespace irtrack {
namespace {

FusedBox box_at(double cx, double cy, double score = 0.9) {
  return {cx - 0.01, cy - 0.01, cx + 0.01, cy + 0.01, score, 0, 1};
}

TrackState make(TcMode mode, double d, TcUnits units = TcUnits::kNormalized, int hold = 0) {
  TrackerParams p;
  p.tc = {mode, d, units};
  p.hold_frames = hold;
  return TrackState(p, 640, 512);
}

// Feeds one box per frame (nullptr-free: a negative cx means "no box this frame").
std::vector<TrackStep::Kind> feed(TrackState* t, const std::vector<double>& xs, double y = 0.5) {
  std::vector<TrackStep::Kind> kinds;
  for (double x : xs) {
    const FusedBox b = box_at(x, y);
    kinds.push_back(t->update(&b, x < 0 ? 0 : 1).kind);
  }
  return kinds;
}

constexpr auto D = TrackStep::kDetected;
constexpr auto N = TrackStep::kNone;
constexpr auto H = TrackStep::kHeld;

TEST(TcFilter, ConstantVelocityIsAcceptedByBothForms) {
  const std::vector<double> xs = {0.10, 0.11, 0.12, 0.13, 0.14, 0.15};
  auto paper = make(TcMode::kPaper, 0.015);
  EXPECT_EQ(feed(&paper, xs), std::vector<TrackStep::Kind>(6, D));
  auto authors = make(TcMode::kAuthors, 0.015);
  EXPECT_EQ(feed(&authors, xs), std::vector<TrackStep::Kind>(6, D));
}

TEST(TcFilter, PaperFormFollowsAnAcceleratingTarget) {
  // Steps 0.01, 0.02, 0.03, 0.04: the paper's prediction is off by 0.01 each frame (within
  // 0.015); the authors' form compares with the previous centre and loses it at 0.02.
  const std::vector<double> xs = {0.10, 0.11, 0.13, 0.16, 0.20};
  auto paper = make(TcMode::kPaper, 0.015);
  EXPECT_EQ(feed(&paper, xs), std::vector<TrackStep::Kind>(5, D));
  auto authors = make(TcMode::kAuthors, 0.015);
  EXPECT_EQ(feed(&authors, xs), (std::vector<TrackStep::Kind>{D, D, N, N, N}));
}

TEST(TcFilter, AJumpIsRejectedAndThePathResumes) {
  // Frame 4 jumps by 0.1; frame 5 is back on the path, two frames after the last accepted
  // centre 0.13. Paper: velocity extrapolated over the gap, 0.13 + 2 * 0.01 = 0.15 ->
  // accepted. Authors: 0.02 and then 0.03 from the previous accepted centre -> rejected.
  const std::vector<double> xs = {0.10, 0.11, 0.12, 0.13, 0.24, 0.15, 0.16};
  auto paper = make(TcMode::kPaper, 0.015);
  EXPECT_EQ(feed(&paper, xs), (std::vector<TrackStep::Kind>{D, D, D, D, N, D, D}));
  auto authors = make(TcMode::kAuthors, 0.015);
  EXPECT_EQ(feed(&authors, xs), (std::vector<TrackStep::Kind>{D, D, D, D, N, N, N}));
}

TEST(TcFilter, AFrameWithNoBoxResetsTheHistory) {
  // After the empty frame, a box far away is accepted as a new start.
  const std::vector<double> xs = {0.10, 0.11, -1, 0.80, 0.81};
  for (TcMode m : {TcMode::kPaper, TcMode::kAuthors}) {
    auto t = make(m, 0.015);
    EXPECT_EQ(feed(&t, xs), (std::vector<TrackStep::Kind>{D, D, N, D, D}));
  }
  // Without the empty frame the far box is rejected.
  auto t = make(TcMode::kAuthors, 0.015);
  EXPECT_EQ(feed(&t, {0.10, 0.11, 0.80}), (std::vector<TrackStep::Kind>{D, D, N}));
}

TEST(TcFilter, PixelUnitsScaleByTheFrameSize) {
  // 0.01 normalised in x is 6.4 px at width 640.
  auto t = make(TcMode::kAuthors, 6.5, TcUnits::kPixels);
  EXPECT_EQ(feed(&t, {0.10, 0.11, 0.13}), (std::vector<TrackStep::Kind>{D, D, N}));
  // In y, 0.01 is 5.12 px at height 512.
  auto ty = make(TcMode::kAuthors, 5.2, TcUnits::kPixels);
  const FusedBox a = box_at(0.5, 0.10), b = box_at(0.5, 0.11), c = box_at(0.5, 0.125);
  EXPECT_EQ(ty.update(&a, 1).kind, D);
  EXPECT_EQ(ty.update(&b, 1).kind, D);
  EXPECT_EQ(ty.update(&c, 1).kind, N);  // 7.68 px
}

TEST(TcFilter, NoneAcceptsEverything) {
  auto t = make(TcMode::kNone, 0.0);
  EXPECT_EQ(feed(&t, {0.1, 0.9, 0.1}), std::vector<TrackStep::Kind>(3, D));
}

TEST(TrackState, BestMinIsStrictAndResetsTheHistory) {
  TrackerParams p;
  p.tc = {TcMode::kAuthors, 0.015, TcUnits::kNormalized};
  TrackState t(p, 640, 512);
  const FusedBox a = box_at(0.1, 0.5, 0.9), weak = box_at(0.1, 0.5, 0.1), far = box_at(0.8, 0.5);
  EXPECT_EQ(t.update(&a, 1).kind, D);
  EXPECT_EQ(t.update(&weak, 1).kind, N);  // 0.1 is not > 0.1
  EXPECT_EQ(t.update(&far, 1).kind, D);   // history was reset by the weak frame
}

TEST(TrackState, HoldReportsThePredictionForAtMostNFrames) {
  auto t = make(TcMode::kPaper, 0.015, TcUnits::kNormalized, 2);
  const auto kinds = feed(&t, {0.10, 0.11, 0.9, 0.9, 0.9, 0.14});
  EXPECT_EQ(kinds, (std::vector<TrackStep::Kind>{D, D, H, H, N, D}));
  // The held box is centred on the prediction with the last accepted size.
  auto t2 = make(TcMode::kPaper, 0.015, TcUnits::kNormalized, 1);
  feed(&t2, {0.10, 0.11});
  const FusedBox far = box_at(0.9, 0.5);
  const TrackStep s = t2.update(&far, 1);
  ASSERT_EQ(s.kind, H);
  EXPECT_NEAR(0.5 * (s.box.x1 + s.box.x2), 0.12, 1e-12);
  EXPECT_NEAR(s.box.x2 - s.box.x1, 0.02, 1e-12);
  EXPECT_EQ(s.box.score, 0.0);
}

TEST(TrackState, Track1StartUsesTheGivenFirstBox) {
  TrackerParams p;
  p.tc = {TcMode::kAuthors, 0.015, TcUnits::kNormalized};
  TrackState t(p, 640, 512);
  t.start_with_box({0.49, 0.49, 0.51, 0.51, 1.0, 0});
  EXPECT_EQ(t.next_frame(), 1);
  const FusedBox near = box_at(0.505, 0.5), far = box_at(0.2, 0.5);
  EXPECT_EQ(t.update(&far, 1).kind, N);
  EXPECT_EQ(t.update(&near, 1).kind, D);
  t.reset();  // Track-2 start: nothing known, anything goes
  EXPECT_EQ(t.next_frame(), 0);
  EXPECT_EQ(t.update(&far, 1).kind, D);
}

}  // namespace
}  // namespace irtrack

// WBF on hand-worked cases, one per rule of ensemble-boxes 1.0.9 that wbf.h lists.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kernels/boxes/wbf.h"

namespace irtrack {
namespace {

// Float32 precision of the library's running fused box: a few ULPs of float at ~0.1..1.
constexpr double kF32 = 2e-7;

bool is_float32(double v) { return static_cast<double>(static_cast<float>(v)) == v; }

std::vector<FusedBox> fuse(const std::vector<std::vector<ScoredBox>>& per_model,
                           const std::vector<double>& weights, const WbfParams& p = {}) {
  std::vector<WbfModelInput> models;
  for (size_t t = 0; t < per_model.size(); ++t)
    models.push_back({per_model[t].data(), per_model[t].size(), weights[t]});
  WbfFuser fuser;
  std::vector<FusedBox> out;
  Status st = fuser.fuse(models.data(), models.size(), p, &out);
  EXPECT_TRUE(st.ok()) << st.message();
  return out;
}

TEST(Wbf, SingleBoxReturnedUnroundedAndRescaledByModelCount) {
  const ScoredBox b{0.1, 0.2, 0.3, 0.4, 0.8, 0};
  auto out = fuse({{b}}, {1.0});
  ASSERT_EQ(out.size(), 1u);
  // A one-member cluster is the float64 input itself (never rounded to float32).
  EXPECT_EQ(out[0].x1, 0.1);
  EXPECT_EQ(out[0].y2, 0.4);
  EXPECT_EQ(out[0].score, 0.8);
  EXPECT_EQ(out[0].members, 1);
  // Three models, two of them silent: score * min(3, 1) / 3.
  out = fuse({{b}, {}, {}}, {1.0, 1.0, 1.0});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_DOUBLE_EQ(out[0].score, 0.8 / 3.0);
  // Weight 2 on the only model: (0.8 * 2) * 1 / 2.
  out = fuse({{b}}, {2.0});
  EXPECT_DOUBLE_EQ(out[0].score, 0.8);
}

TEST(Wbf, TwoOverlappingBoxesAverageByScoreInFloat32) {
  const ScoredBox a{0.10, 0.10, 0.30, 0.30, 0.9, 0};
  const ScoredBox b{0.12, 0.10, 0.32, 0.30, 0.6, 0};  // IoU 0.818
  auto out = fuse({{a}, {b}}, {1.0, 1.0});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].members, 2);
  EXPECT_NEAR(out[0].x1, (0.9 * 0.10 + 0.6 * 0.12) / 1.5, kF32);
  EXPECT_NEAR(out[0].x2, (0.9 * 0.30 + 0.6 * 0.32) / 1.5, kF32);
  EXPECT_TRUE(is_float32(out[0].x1) && is_float32(out[0].y1) && is_float32(out[0].x2));
  EXPECT_DOUBLE_EQ(out[0].score, 0.75);  // (0.9 + 0.6) / 2 * min(2, 2) / 2
}

TEST(Wbf, CoordinatesAreClippedAndInvertedCornersSwapped) {
  const ScoredBox clipped{-0.1, 0.5, 0.2, 1.2, 0.9, 0};
  const ScoredBox inverted{0.7, 0.4, 0.5, 0.2, 0.8, 0};
  auto out = fuse({{clipped, inverted}}, {1.0});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].x1, 0.0);
  EXPECT_EQ(out[0].y2, 1.0);
  EXPECT_EQ(out[0].x2, 0.2);
  EXPECT_EQ(out[1].x1, 0.5);
  EXPECT_EQ(out[1].x2, 0.7);
  EXPECT_EQ(out[1].y1, 0.2);
  EXPECT_EQ(out[1].y2, 0.4);
}

TEST(Wbf, ZeroAreaAndFullyOutsideBoxesAreSkipped) {
  const ScoredBox flat{0.2, 0.2, 0.2, 0.5, 0.9, 0};
  const ScoredBox outside{1.1, 0.2, 1.3, 0.4, 0.9, 0};  // clips to x1 == x2 == 1
  const ScoredBox kept{0.5, 0.5, 0.6, 0.6, 0.4, 0};
  auto out = fuse({{flat, outside, kept}}, {1.0});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].x1, 0.5);
}

TEST(Wbf, SkipThresholdUsesTheRawScoreInclusive) {
  WbfParams p;
  p.skip_thr = 0.3;
  const ScoredBox below{0.1, 0.1, 0.2, 0.2, 0.29, 0};
  const ScoredBox at{0.5, 0.5, 0.6, 0.6, 0.3, 0};
  // Weighted score 0.4 * 0.5 = 0.2 < skip_thr, but the raw score 0.4 passes.
  const ScoredBox weighted{0.7, 0.7, 0.8, 0.8, 0.4, 0};
  auto out = fuse({{below, at}, {weighted}}, {1.0, 0.5}, p);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].x1, 0.5);  // 0.3 * 1 * 1 / 1.5 = 0.2
  EXPECT_NEAR(out[0].score, 0.3 / 1.5, 1e-15);
  EXPECT_EQ(out[1].x1, 0.7);  // 0.2 * 1 / 1.5
  EXPECT_NEAR(out[1].score, 0.2 / 1.5, 1e-15);
}

TEST(Wbf, ModelWeightsScaleScoresAndOrder) {
  const ScoredBox a{0.1, 0.1, 0.3, 0.3, 0.6, 0};
  const ScoredBox b{0.1, 0.1, 0.3, 0.3, 0.9, 0};
  auto out = fuse({{a}, {b}}, {2.0, 1.0});
  ASSERT_EQ(out.size(), 1u);
  // Weighted scores 1.2 and 0.9: avg 1.05, rescaled by min(2, 2) / (2 + 1).
  EXPECT_NEAR(out[0].score, static_cast<double>(static_cast<float>(1.05)) * 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(out[0].x1, 0.1, kF32);
  WbfParams pmax;
  pmax.conf_type = WbfConfType::kMax;
  out = fuse({{a}, {b}}, {2.0, 1.0}, pmax);
  EXPECT_NEAR(out[0].score, 1.2 / 2.0, 1e-7);  // max weighted score / max weight
}

TEST(Wbf, OverflowRuleCapsByModelCount) {
  const ScoredBox a{0.1, 0.1, 0.3, 0.3, 0.8, 0};
  auto out = fuse({{a, a}, {a}}, {1.0, 1.0});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].members, 3);
  EXPECT_NEAR(out[0].score, 0.8 * 2.0 / 2.0, 1e-7);
  WbfParams p;
  p.allows_overflow = true;
  out = fuse({{a, a}, {a}}, {1.0, 1.0}, p);
  EXPECT_NEAR(out[0].score, 0.8 * 3.0 / 2.0, 1e-7);
}

TEST(Wbf, SeveralClustersSortedByFusedScore) {
  const ScoredBox a1{0.1, 0.1, 0.2, 0.2, 0.9, 0}, b1{0.6, 0.6, 0.8, 0.8, 0.5, 0};
  const ScoredBox a2{0.1, 0.1, 0.2, 0.2, 0.7, 0}, b2{0.6, 0.6, 0.8, 0.8, 0.8, 0};
  auto out = fuse({{a1, b1}, {a2, b2}}, {1.0, 1.0});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].score, 0.8, 1e-7);   // (0.9 + 0.7) / 2
  EXPECT_NEAR(out[0].x1, 0.1, kF32);
  EXPECT_NEAR(out[1].score, 0.65, 1e-7);  // (0.8 + 0.5) / 2
  EXPECT_NEAR(out[1].x1, 0.6, kF32);
}

TEST(Wbf, BoxesMatchTheRunningFusedBoxNotTheFirstMember) {
  // IoU(A, C) = 0.43 < 0.5, but IoU(fuse(A, B), C) = 0.54: C joins the cluster.
  const ScoredBox a{0.0, 0.0, 0.5, 1.0, 0.9, 0};
  const ScoredBox b{0.1, 0.0, 0.6, 1.0, 0.9, 0};
  const ScoredBox c{0.2, 0.0, 0.7, 1.0, 0.8, 0};
  auto out = fuse({{a}, {b}, {c}}, {1.0, 1.0, 1.0});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].members, 3);
  EXPECT_NEAR(out[0].x1, (0.9 * 0.0 + 0.9 * 0.1 + 0.8 * 0.2) / 2.6, kF32);
  EXPECT_NEAR(out[0].x2, (0.9 * 0.5 + 0.9 * 0.6 + 0.8 * 0.7) / 2.6, kF32);
  EXPECT_NEAR(out[0].score, (0.9 + 0.9 + 0.8) / 3.0, 1e-7);
}

TEST(Wbf, IouExactlyAtThresholdDoesNotMatch) {
  // Threshold set to the pair's own IoU: the strict '>' rule alone decides.
  const ScoredBox a{0.0, 0.0, 0.5, 1.0, 0.9, 0};
  const ScoredBox b{0.25, 0.0, 0.75, 1.0, 0.8, 0};
  WbfParams p;
  p.iou_thr = iou_xyxy(a.x1, a.y1, a.x2, a.y2, b.x1, b.y1, b.x2, b.y2);
  EXPECT_EQ(fuse({{a}, {b}}, {1.0, 1.0}, p).size(), 2u);
  p.iou_thr = std::nextafter(p.iou_thr, 0.0);
  EXPECT_EQ(fuse({{a}, {b}}, {1.0, 1.0}, p).size(), 1u);
}

TEST(Wbf, TiedScoresFollowReverseInputOrder) {
  // Disjoint boxes with equal scores: visited in reverse input order (Q then P), then the
  // final sort reverses creation order again, so P comes first.
  const ScoredBox p{0.1, 0.1, 0.2, 0.2, 0.5, 0};
  const ScoredBox q{0.5, 0.5, 0.6, 0.6, 0.5, 0};
  auto out = fuse({{p}, {q}}, {1.0, 1.0});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].x1, 0.1);
  EXPECT_EQ(out[1].x1, 0.5);
  // The visiting order decides membership. Input order X, Y, Z would give {X, Z} {Y};
  // reverse order visits Z, Y (IoU 0.54: merged into [0.225, 0.725]), then X (IoU 0.38
  // with the fused box: alone).
  const ScoredBox x{0.0, 0.0, 0.5, 1.0, 0.5, 0};
  const ScoredBox y{0.3, 0.0, 0.8, 1.0, 0.5, 0};
  const ScoredBox z{0.15, 0.0, 0.65, 1.0, 0.5, 0};
  out = fuse({{x}, {y}, {z}}, {1.0, 1.0, 1.0});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].members, 2);
  EXPECT_NEAR(out[0].x1, 0.225, kF32);
  EXPECT_NEAR(out[0].x2, 0.725, kF32);
  EXPECT_NEAR(out[0].score, 0.5 * 2.0 / 3.0, 1e-7);
  EXPECT_EQ(out[1].x1, 0.0);
  EXPECT_NEAR(out[1].score, 0.5 / 3.0, 1e-15);
}

TEST(Wbf, LabelsAreFusedSeparately) {
  const ScoredBox a{0.1, 0.1, 0.3, 0.3, 0.9, 0};
  const ScoredBox b{0.1, 0.1, 0.3, 0.3, 0.8, 1};
  auto out = fuse({{a}, {b}}, {1.0, 1.0});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].label, 0);
  EXPECT_EQ(out[1].label, 1);
  EXPECT_EQ(out[0].members, 1);
}

TEST(Wbf, NonFiniteInputIsAnError) {
  const ScoredBox bad{0.1, NAN, 0.3, 0.3, 0.9, 0};
  WbfModelInput m{&bad, 1, 1.0};
  WbfFuser fuser;
  std::vector<FusedBox> out;
  Status st = fuser.fuse(&m, 1, WbfParams{}, &out);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("non-finite"), std::string::npos);
  const ScoredBox good{0.1, 0.1, 0.3, 0.3, 0.9, 0};
  WbfModelInput zero_weight{&good, 1, 0.0};
  EXPECT_FALSE(fuser.fuse(&zero_weight, 1, WbfParams{}, &out).ok());
}

}  // namespace
}  // namespace irtrack

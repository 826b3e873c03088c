// WBF property tests on random frames: invariances the algorithm guarantees.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "kernels/boxes/wbf.h"

namespace irtrack {
namespace {

// Random frame: boxes clustered around a few centres so that fusion really merges, with
// all scores distinct (ties would make model order matter, by design).
std::vector<std::vector<ScoredBox>> random_frame(std::mt19937* rng, int models, int boxes) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> centres;
  for (int c = 0; c < 3; ++c) centres.push_back(0.15 + 0.7 * u(*rng));
  std::vector<std::vector<ScoredBox>> out(models);
  for (int t = 0; t < models; ++t)
    for (int j = 0; j < boxes; ++j) {
      const double cx = centres[j % 3] + 0.02 * (u(*rng) - 0.5);
      const double cy = centres[(j + 1) % 3] + 0.02 * (u(*rng) - 0.5);
      const double w = 0.05 + 0.05 * u(*rng), h = 0.05 + 0.05 * u(*rng);
      out[t].push_back({cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2, 0.3 + 0.7 * u(*rng), 0});
    }
  return out;
}

std::vector<FusedBox> run(const std::vector<std::vector<ScoredBox>>& frame, const WbfParams& p) {
  std::vector<WbfModelInput> models;
  for (const auto& m : frame) models.push_back({m.data(), m.size(), 1.0});
  WbfFuser fuser;
  std::vector<FusedBox> out;
  EXPECT_TRUE(fuser.fuse(models.data(), models.size(), p, &out).ok());
  return out;
}

TEST(WbfProperties, PermutingEquallyWeightedModelsChangesNothing) {
  std::mt19937 rng(7);
  WbfParams p;
  p.skip_thr = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    auto frame = random_frame(&rng, 3, 5);
    const auto ref = run(frame, p);
    ASSERT_FALSE(ref.empty());
    std::vector<int> perm = {0, 1, 2};
    while (std::next_permutation(perm.begin(), perm.end())) {
      std::vector<std::vector<ScoredBox>> permuted;
      for (int i : perm) permuted.push_back(frame[i]);
      const auto got = run(permuted, p);
      ASSERT_EQ(got.size(), ref.size());
      for (size_t k = 0; k < ref.size(); ++k) {
        EXPECT_EQ(got[k].x1, ref[k].x1);
        EXPECT_EQ(got[k].y1, ref[k].y1);
        EXPECT_EQ(got[k].x2, ref[k].x2);
        EXPECT_EQ(got[k].y2, ref[k].y2);
        EXPECT_EQ(got[k].score, ref[k].score);
        EXPECT_EQ(got[k].members, ref[k].members);
      }
    }
  }
}

TEST(WbfProperties, OneModelWithOneBoxReturnsItRescaled) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    double x1 = u(rng), x2 = u(rng), y1 = u(rng), y2 = u(rng);
    if (x1 == x2 || y1 == y2) continue;
    const ScoredBox b{x1, y1, x2, y2, 0.3 + 0.7 * u(rng), 0};
    const double w = 0.5 + 2.0 * u(rng);
    WbfModelInput m{&b, 1, w};
    WbfFuser fuser;
    std::vector<FusedBox> out;
    ASSERT_TRUE(fuser.fuse(&m, 1, WbfParams{}, &out).ok());
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].x1, std::min(x1, x2));
    EXPECT_EQ(out[0].x2, std::max(x1, x2));
    EXPECT_EQ(out[0].y1, std::min(y1, y2));
    EXPECT_EQ(out[0].y2, std::max(y1, y2));
    EXPECT_EQ(out[0].score, b.score * w * 1.0 / w);
  }
}

TEST(WbfProperties, FusedBoxesLieInsideTheirMembersHull) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    auto frame = random_frame(&rng, 3, 5);
    const auto out = run(frame, WbfParams{});
    double lo = 1, hi = 0;
    for (const auto& m : frame)
      for (const auto& b : m) {
        lo = std::min(lo, b.x1);
        hi = std::max(hi, b.x2);
      }
    for (const auto& f : out) {
      EXPECT_GE(f.x1, lo - 1e-7);
      EXPECT_LE(f.x2, hi + 1e-7);
      EXPECT_LE(f.score, 1.0 + 1e-12);
      EXPECT_GT(f.members, 0);
    }
    for (size_t k = 1; k < out.size(); ++k) EXPECT_GE(out[k - 1].score, out[k].score);
  }
}

}  // namespace
}  // namespace irtrack

// NMS and detector-output decode on hand-built outputs.
#include <gtest/gtest.h>

#include <vector>

#include "kernels/boxes/decode.h"
#include "kernels/boxes/nms.h"

namespace irtrack {
namespace {

TEST(Nms, SuppressesAboveThresholdKeepsAtOrBelow) {
  // b overlaps a with IoU 0.25 exactly (x overlap 0.4 of 1.6 union in unit-high boxes).
  const std::vector<Detection> d = {
      {0.0f, 0.0f, 1.0f, 1.0f, 0.9f, 0},
      {0.6f, 0.0f, 1.6f, 1.0f, 0.8f, 0},   // IoU with a: 0.4 / 1.6 = 0.25
      {0.1f, 0.0f, 1.1f, 1.0f, 0.7f, 0},   // IoU with a: 0.9 / 1.1 = 0.818
      {5.0f, 5.0f, 6.0f, 6.0f, 0.95f, 0},  // disjoint, best score
  };
  Nms nms;
  std::vector<uint32_t> keep;
  nms.run(d.data(), d.size(), 0.25f, 10, &keep);
  EXPECT_EQ(keep, (std::vector<uint32_t>{3, 0, 1}));
  nms.run(d.data(), d.size(), 0.2f, 10, &keep);
  EXPECT_EQ(keep, (std::vector<uint32_t>{3, 0}));
  nms.run(d.data(), d.size(), 0.2f, 1, &keep);
  EXPECT_EQ(keep, (std::vector<uint32_t>{3}));
}

TEST(Nms, TiesKeepTheLowerIndexFirst) {
  const std::vector<Detection> d = {{0, 0, 1, 1, 0.5f, 0}, {0, 0, 1, 1, 0.5f, 0}};
  Nms nms;
  std::vector<uint32_t> keep;
  nms.run(d.data(), d.size(), 0.5f, 5, &keep);
  EXPECT_EQ(keep, (std::vector<uint32_t>{0}));
}

// Output tensor [5, n]: cx, cy, w, h, score rows.
std::vector<float> make_output(size_t n, const std::vector<std::vector<float>>& anchors,
                               const std::vector<size_t>& at) {
  std::vector<float> out(5 * n, 0.0f);
  for (size_t k = 0; k < at.size(); ++k)
    for (size_t r = 0; r < 5; ++r) out[r * n + at[k]] = anchors[k][r];
  return out;
}

TEST(Decode, ThresholdNmsMaxDetAndLetterboxUnmapping) {
  const size_t n = 1000;
  const auto out = make_output(n,
                               {{100, 164, 20, 10, 0.9f},   // kept
                                {102, 164, 20, 10, 0.8f},   // suppressed by the first
                                {300, 300, 10, 10, 0.2f},   // not > conf 0.2
                                {400, 264, 8, 8, 0.5f},     // kept
                                {500, 364, 8, 8, 0.3f}},    // third: dropped by max_det 2
                               {10, 11, 500, 998, 999});
  Letterbox lb;
  ASSERT_TRUE(make_letterbox(640, 512, 640, 640, &lb).ok());  // pad 64 rows on top
  DecodeParams p;
  p.max_det = 2;
  DetectionDecoder dec;
  std::vector<Detection> dets;
  ASSERT_TRUE(dec.decode(out.data(), 1, n, p, &lb, &dets).ok());
  ASSERT_EQ(dets.size(), 2u);
  EXPECT_FLOAT_EQ(dets[0].x1, 90.0f);
  EXPECT_FLOAT_EQ(dets[0].y1, 95.0f);  // 164 - 5 - 64
  EXPECT_FLOAT_EQ(dets[0].x2, 110.0f);
  EXPECT_FLOAT_EQ(dets[0].y2, 105.0f);
  EXPECT_FLOAT_EQ(dets[0].score, 0.9f);
  EXPECT_FLOAT_EQ(dets[1].x1, 396.0f);
  EXPECT_FLOAT_EQ(dets[1].y1, 196.0f);
}

TEST(Decode, MultiClassTakesTheFirstBestClass) {
  const size_t n = 3;
  // rows: cx cy w h s0 s1
  std::vector<float> out = {10, 20, 30,  10, 20, 30,  4, 4, 4,  4, 4, 4,
                            0.1f, 0.7f, 0.5f,  0.6f, 0.7f, 0.1f};
  DetectionDecoder dec;
  std::vector<Detection> dets;
  DecodeParams p;
  p.max_det = 10;
  ASSERT_TRUE(dec.decode(out.data(), 2, n, p, nullptr, &dets).ok());
  ASSERT_EQ(dets.size(), 3u);
  EXPECT_EQ(dets[0].label, 0);  // anchor 1: tie 0.7 / 0.7 -> class 0
  EXPECT_FLOAT_EQ(dets[0].x1, 18.0f);
  EXPECT_EQ(dets[1].label, 1);  // anchor 0: 0.6 in class 1
  EXPECT_EQ(dets[2].label, 0);  // anchor 2: 0.5 in class 0
}

TEST(Decode, NonFiniteBoxOfACandidateIsAnError) {
  const size_t n = 4;
  auto out = make_output(n, {{NAN, 10, 5, 5, 0.9f}}, {2});
  DetectionDecoder dec;
  std::vector<Detection> dets;
  Status st = dec.decode(out.data(), 1, n, DecodeParams{}, nullptr, &dets);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("anchor 2"), std::string::npos);
  EXPECT_FALSE(dec.decode(out.data(), 0, n, DecodeParams{}, nullptr, &dets).ok());
}

}  // namespace
}  // namespace irtrack

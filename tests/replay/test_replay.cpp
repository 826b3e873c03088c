// Offline fusion replay: conventions on hand-built sources, and the real detections of the
// paper's authors end to end against a committed per-sequence summary.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "engine/formats/coco_detections.h"
#include "engine/formats/json_file.h"
#include "engine/replay/fuse_replay.h"

namespace irtrack {
namespace {

CocoDetection det(const char* seq, const char* frame, double x, double y, double w, double h,
                  double score) {
  return {seq, frame, x, y, w, h, score, 0};
}

TEST(Replay, ConventionsDifferOnFramesWithOneSource) {
  // Frame 1: both sources agree; frame 2: only source A has a box.
  const std::vector<CocoDetection> a = {det("s", "1", 100, 100, 20, 10, 0.8),
                                        det("s", "2", 110, 100, 20, 10, 0.6)};
  const std::vector<CocoDetection> b = {det("s", "1", 100, 100, 20, 10, 0.6)};
  std::vector<ReplaySource> src = {{"a", &a}, {"b", &b}};
  ReplayOptions o;
  std::vector<SequenceTrack> out;
  ASSERT_TRUE(replay_fusion(src, o, &out).ok());
  ASSERT_EQ(out.size(), 1u);
  ASSERT_EQ(out[0].track.res.size(), 2u);
  EXPECT_EQ(out[0].track.frames, (std::vector<std::string>{"1", "2"}));
  EXPECT_NEAR(out[0].track.res[0].box.x, 100.0, 1e-4);
  EXPECT_NEAR(out[0].track.res[0].box.w, 20.0, 1e-4);
  // Standard: frame 2 is fused with a silent model: 0.6 / 2 = 0.3 > 0.1 -> kept.
  EXPECT_TRUE(out[0].track.res[1].present);
  // With --best-min 0.35 the standard convention drops it; the authors' keeps the raw 0.6.
  o.tracker.best_min = 0.35;
  ASSERT_TRUE(replay_fusion(src, o, &out).ok());
  EXPECT_FALSE(out[0].track.res[1].present);
  o.convention = FusionConvention::kAuthors;
  ASSERT_TRUE(replay_fusion(src, o, &out).ok());
  ASSERT_TRUE(out[0].track.res[1].present);
  EXPECT_DOUBLE_EQ(out[0].track.res[1].box.x, 110.0 / 640 * 640);
}

TEST(Replay, MinScoreTopKFrameOrderAndSizes) {
  const std::vector<CocoDetection> a = {
      det("q", "10", 10, 10, 5, 5, 0.35), det("q", "9", 300, 300, 5, 5, 0.9),
      det("q", "9", 10, 10, 5, 5, 0.95),  det("q", "9", 500, 10, 5, 5, 0.5),
      det("p", "000001", 0, 0, 512, 512, 0.9)};
  std::vector<ReplaySource> src = {{"a", &a}};
  src[0].top_k = 1;
  src[0].min_score = 0.4;
  ReplayOptions o;
  o.size_for["p"] = {512, 512};
  std::vector<SequenceTrack> out;
  ASSERT_TRUE(replay_fusion(src, o, &out).ok());
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].sequence, "p");
  EXPECT_EQ(out[0].width, 512);
  EXPECT_NEAR(out[0].track.res[0].box.w, 512.0, 1e-9);
  EXPECT_EQ(out[1].sequence, "q");
  // Frame "10" only had a 0.35 box (below min_score): the frame is not seen at all.
  EXPECT_EQ(out[1].track.frames, (std::vector<std::string>{"9"}));
  EXPECT_NEAR(out[1].track.res[0].box.x, 10.0, 1e-9);  // top-1 is the 0.95 box
}

TEST(Replay, OutOfOrderEntriesAndBoxesOutsideTheFrame) {
  // Entries arrive out of frame order and a box reaches past the frame's right edge:
  // frames come out sorted, and the box is clipped to the frame (WBF's [0, 1] clipping).
  const std::vector<CocoDetection> a = {det("s", "3", 630, 100, 20, 10, 0.9),
                                        det("s", "1", 100, 100, 20, 10, 0.9),
                                        det("s", "2", 700, 100, 20, 10, 0.9)};  // fully outside
  std::vector<ReplaySource> src = {{"a", &a}};
  std::vector<SequenceTrack> out;
  ASSERT_TRUE(replay_fusion(src, ReplayOptions{}, &out).ok());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].track.frames, (std::vector<std::string>{"1", "2", "3"}));
  EXPECT_TRUE(out[0].track.res[0].present);
  EXPECT_FALSE(out[0].track.res[1].present);  // zero area after clipping: dropped
  ASSERT_TRUE(out[0].track.res[2].present);
  EXPECT_DOUBLE_EQ(out[0].track.res[2].box.x, 630.0);
  EXPECT_DOUBLE_EQ(out[0].track.res[2].box.w, 10.0);  // clipped at x = 640
}

TEST(Replay, ErrorsNameTheProblem) {
  std::vector<SequenceTrack> out;
  EXPECT_FALSE(replay_fusion({}, ReplayOptions{}, &out).ok());
  const std::vector<CocoDetection> a = {det("q", "1", 10, 10, 5, 5, 0.9)};
  std::vector<ReplaySource> src = {{"a", &a}};
  src[0].weight = 0;
  const Status st = replay_fusion(src, ReplayOptions{}, &out);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("sequence q frame 1"), std::string::npos) << st.message();
}

// ---- The authors' published detections, end to end. ----

std::string shared_detections(const char* fold) {
  return std::string(IRTRACK_SHARED_DIR) + "/data/detections/yolox_afpn_p2345_c3k2h_imgsz640_diff_" +
         fold + ".json";
}

bool have_shared_data() {
  if (std::filesystem::exists(shared_detections("fold1"))) return true;
  // CI sets IRTRACK_REQUIRE_SHARED: there, missing data is a failure, not a skip.
  EXPECT_EQ(std::getenv("IRTRACK_REQUIRE_SHARED"), nullptr) << "shared data missing in CI";
  return false;
}

// The options tests/fixtures/make_replay_summary.py runs `irtrack fuse` with.
ReplayOptions summary_options(FusionConvention convention) {
  ReplayOptions o;
  o.size_for["4_1"] = {512, 512};
  o.size_for["44_1"] = {512, 512};
  o.convention = convention;
  o.tracker.tc.mode = TcMode::kAuthors;
  return o;
}

nlohmann::json summarise(const std::vector<SequenceTrack>& tracks) {
  nlohmann::json s = nlohmann::json::object();
  for (const SequenceTrack& t : tracks) {
    double sx = 0, sy = 0, sw = 0, sh = 0;
    size_t n = 0;
    for (const OptionalXywh& r : t.track.res)
      if (r.present) {
        sx += r.box.x;
        sy += r.box.y;
        sw += r.box.w;
        sh += r.box.h;
        ++n;
      }
    s[t.sequence] = {{"frames", t.track.res.size()}, {"with_target", n}, {"first_frame", t.track.frames.front()},
                     {"last_frame", t.track.frames.back()}, {"sum_x", sx}, {"sum_y", sy},
                     {"sum_w", sw}, {"sum_h", sh}};
  }
  return s;
}

TEST(ReplayShared, AuthorsDetectionsMatchTheCommittedSummaryAndAreDeterministic) {
  if (!have_shared_data()) GTEST_SKIP() << "no ../shared/data (fresh clone)";
  std::vector<CocoDetection> f1, f2;
  ASSERT_TRUE(read_coco_detections(shared_detections("fold1"), &f1).ok());
  ASSERT_TRUE(read_coco_detections(shared_detections("fold2"), &f2).ok());
  EXPECT_EQ(f1.size() + f2.size(), 12623u);
  std::vector<ReplaySource> src = {{"fold1", &f1}, {"fold2", &f2}};
  nlohmann::json golden;
  ASSERT_TRUE(read_json_file(std::string(IRTRACK_SOURCE_DIR) + "/tests/fixtures/replay_summary.json",
                             &golden).ok());
  for (const char* conv : {"standard", "authors"}) {
    const auto convention =
        std::string(conv) == "standard" ? FusionConvention::kStandard : FusionConvention::kAuthors;
    std::vector<SequenceTrack> a, b;
    ASSERT_TRUE(replay_fusion(src, summary_options(convention), &a).ok());
    ASSERT_TRUE(replay_fusion(src, summary_options(convention), &b).ok());
    ASSERT_EQ(a.size(), 8u);
    for (size_t i = 0; i < a.size(); ++i) {  // run to run: bit-identical
      ASSERT_EQ(a[i].track.res.size(), b[i].track.res.size());
      for (size_t k = 0; k < a[i].track.res.size(); ++k) {
        ASSERT_EQ(a[i].track.res[k].present, b[i].track.res[k].present);
        ASSERT_EQ(a[i].track.res[k].box.x, b[i].track.res[k].box.x);
        ASSERT_EQ(a[i].track.res[k].box.h, b[i].track.res[k].box.h);
      }
    }
    const nlohmann::json got = summarise(a);
    const nlohmann::json& want = golden.at(conv);
    ASSERT_EQ(got.size(), want.size());
    for (auto it = want.begin(); it != want.end(); ++it) {
      const std::string seq = it.key();
      ASSERT_TRUE(got.contains(seq)) << seq;
      const auto& g = got[seq];
      const auto& w = it.value();
      EXPECT_EQ(g["frames"], w["frames"]) << conv << " " << seq;
      EXPECT_EQ(g["with_target"], w["with_target"]) << conv << " " << seq;
      EXPECT_EQ(g["first_frame"], w["first_frame"]) << seq;
      EXPECT_EQ(g["last_frame"], w["last_frame"]) << seq;
      for (const char* k : {"sum_x", "sum_y", "sum_w", "sum_h"})
        EXPECT_NEAR(g[k].get<double>(), w[k].get<double>(), 1e-9 * (1 + std::fabs(w[k].get<double>())))
            << conv << " " << seq << " " << k;
    }
  }
}

}  // namespace
}  // namespace irtrack

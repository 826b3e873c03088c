// Post-processing benchmarks: one tracker frame (WBF + best box + TC, 3 models x 5 boxes),
// the detector-output score scan per ISA at the P2345 head's real anchor count, and the
// offline replay of the authors' detections end to end (JSON parsing included).
#include <benchmark/benchmark.h>

#include <cstring>
#include <random>
#include <vector>

#include "engine/formats/coco_detections.h"
#include "engine/formats/json_file.h"
#include "engine/replay/fuse_replay.h"
#include "engine/tracker/track_state.h"
#include "kernels/boxes/decode.h"
#include "kernels/boxes/score_scan.h"
#include "kernels/boxes/wbf.h"

namespace irtrack {
namespace {

// Three detectors agreeing on a target near (0.5, 0.5) with small jitter, plus clutter.
std::vector<std::vector<ScoredBox>> tracker_frames(int frames) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::vector<ScoredBox>> out;
  for (int f = 0; f < frames; ++f)
    for (int m = 0; m < 3; ++m) {
      std::vector<ScoredBox> boxes;
      const double cx = 0.3 + 0.0005 * f, cy = 0.5;
      boxes.push_back({cx - 0.015 + 0.002 * u(rng), cy - 0.01, cx + 0.015, cy + 0.01 + 0.002 * u(rng),
                       0.6 + 0.3 * u(rng), 0});
      for (int k = 1; k < 5; ++k) {
        const double x = u(rng) * 0.95, y = u(rng) * 0.95;
        boxes.push_back({x, y, x + 0.02, y + 0.015, 0.2 + 0.4 * u(rng), 0});
      }
      out.push_back(boxes);
    }
  return out;
}

void BM_TrackerFrame_Wbf3x5_Best_TC(benchmark::State& state) {
  constexpr int kFrames = 256;
  const auto boxes = tracker_frames(kFrames);
  TrackerParams tp;
  tp.tc = {TcMode::kPaper, 0.09, TcUnits::kNormalized};
  TrackState track(tp, 640, 512);
  WbfFuser fuser;
  std::vector<FusedBox> fused;
  fused.reserve(16);
  WbfParams wp;
  int f = 0;
  for (auto _ : state) {
    const WbfModelInput models[3] = {{boxes[3 * f].data(), 5, 1.0},
                                     {boxes[3 * f + 1].data(), 5, 1.0},
                                     {boxes[3 * f + 2].data(), 5, 1.0}};
    fuser.fuse(models, 3, wp, &fused);
    benchmark::DoNotOptimize(track.update(fused.data(), fused.size()));
    if (++f == kFrames) {
      f = 0;
      track.reset();
    }
  }
  state.SetItemsProcessed(state.iterations());  // frames per second; Time is per frame
}
BENCHMARK(BM_TrackerFrame_Wbf3x5_Best_TC);

// P2345 head at 640x512: 160x128 + 80x64 + 40x32 + 20x16 anchors.
constexpr size_t kP2345Anchors = 27200;

void BM_ScoreScan(benchmark::State& state, Isa isa) {
  if (!isa_available(isa)) {
    state.SkipWithError("ISA not available on this CPU");
    return;
  }
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.0f, 0.15f);
  std::vector<float> scores(kP2345Anchors);
  for (float& s : scores) s = u(rng);
  for (size_t k = 0; k < 6; ++k) scores[1000 + 4000 * k] = 0.8f;  // a few real hits
  std::vector<uint32_t> idx(kP2345Anchors);
  std::vector<float> best(kP2345Anchors);
  std::vector<int32_t> cls(kP2345Anchors);
  const ScoreScanTable& t = isa == Isa::kScalar ? score_scan_reference() : score_scan_for(isa);
  for (auto _ : state)
    benchmark::DoNotOptimize(t.scan(scores.data(), 1, kP2345Anchors, kP2345Anchors, 0.2f,
                                    idx.data(), best.data(), cls.data(), kP2345Anchors));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * kP2345Anchors * sizeof(float)));
}
BENCHMARK_CAPTURE(BM_ScoreScan, scalar, Isa::kScalar);
BENCHMARK_CAPTURE(BM_ScoreScan, sse4, Isa::kSse4);
BENCHMARK_CAPTURE(BM_ScoreScan, avx2, Isa::kAvx2);
BENCHMARK_CAPTURE(BM_ScoreScan, avx512, Isa::kAvx512);

// The peer of the score scan: reading the same bytes (memcpy) sets the bandwidth ceiling.
void BM_ScoreScan_MemcpyPeer(benchmark::State& state) {
  std::vector<float> a(kP2345Anchors, 0.1f), b(kP2345Anchors);
  for (auto _ : state) {
    std::memcpy(b.data(), a.data(), a.size() * sizeof(float));
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * kP2345Anchors * sizeof(float)));
}
BENCHMARK(BM_ScoreScan_MemcpyPeer);

// Whole offline replay of both published folds, parsing included (files read from disk
// once before timing; the parse of their text is timed).
void BM_ReplayAuthorsDetections(benchmark::State& state) {
  const std::string dir = std::string(IRTRACK_SHARED_DIR) + "/data/detections/";
  std::string text[2];
  for (int k = 0; k < 2; ++k) {
    const Status st = read_text_file(
        dir + "yolox_afpn_p2345_c3k2h_imgsz640_diff_fold" + std::to_string(k + 1) + ".json", &text[k]);
    if (!st.ok()) {
      state.SkipWithError(st.message().c_str());
      return;
    }
  }
  ReplayOptions o;
  o.size_for["4_1"] = {512, 512};
  o.size_for["44_1"] = {512, 512};
  o.tracker.tc.mode = TcMode::kAuthors;
  size_t frames = 0, boxes = 0;
  for (auto _ : state) {
    std::vector<CocoDetection> lists[2];
    for (int k = 0; k < 2; ++k) parse_coco_detections(text[k], "fold", &lists[k]);
    std::vector<ReplaySource> src = {{"fold1", &lists[0]}, {"fold2", &lists[1]}};
    std::vector<SequenceTrack> out;
    replay_fusion(src, o, &out);
    frames = 0;
    for (const auto& t : out) frames += t.track.res.size();
    boxes = lists[0].size() + lists[1].size();
    std::string json;
    for (const auto& t : out) json += results_to_json(t.track);  // serialising, not disk
    benchmark::DoNotOptimize(json.data());
  }
  state.counters["frames"] = static_cast<double>(frames);
  state.counters["boxes"] = static_cast<double>(boxes);
}
BENCHMARK(BM_ReplayAuthorsDetections)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace irtrack

BENCHMARK_MAIN();

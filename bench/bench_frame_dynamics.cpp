// Frame-dynamics benchmarks at 640x512 on real frames of ../shared/data/antiuav-ir:
// Farneback flow (pair, streaming and a video's first pair; 1 and 2 threads) beside
// cv::calcOpticalFlowFarneback with the same parameters in the same run, and gray + frame
// difference + fused input per ISA beside a memcpy of the tensor's bytes. Ratios are printed
// at the end.
#include <benchmark/benchmark.h>

#include <malloc.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "bench/peer_ratio_reporter.h"
#include "kernels/flow/farneback.h"
#include "kernels/framediff/frame_dynamics.h"
#include "kernels/framediff/fused_input.h"

namespace irtrack {
namespace {

// Frames 100..102 of clip04 (BGR), or nothing when the shared data is absent.
const std::vector<cv::Mat>& frames() {
  static const std::vector<cv::Mat> f = [] {
    std::vector<cv::Mat> out;
    cv::VideoCapture cap(std::string(IRTRACK_SHARED_DIR) + "/data/antiuav-ir/clip04/IR.avi");
    cv::Mat m;
    for (int t = 0; t <= 102 && cap.read(m); ++t)
      if (t >= 100) out.push_back(m.clone());
    return out;
  }();
  return f;
}

std::vector<uint8_t> gray_of(const cv::Mat& bgr) {
  std::vector<uint8_t> g(static_cast<size_t>(bgr.cols) * bgr.rows);
  convert_to_gray({bgr.data, bgr.cols, bgr.rows, static_cast<ptrdiff_t>(bgr.step), PixelFormat::kBgr8},
                  {g.data(), bgr.cols, bgr.rows, bgr.cols});
  return g;
}

bool have_frames(benchmark::State& state) {
  if (frames().size() == 3) return true;
  state.SkipWithError("no ../shared/data/antiuav-ir/clip04/IR.avi");
  return false;
}

void set_flow_counters(benchmark::State& state, int w, int h) {
  state.counters["MPix/s"] = benchmark::Counter(w * h * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

// range(1): 1 = OpenCV's running float64 box sums (the default), 0 = float32 sliding sums.
FarnebackParams params_of(const benchmark::State& state) {
  FarnebackParams p;
  p.opencv_box_sums = state.range(1) != 0;
  return p;
}

// The two gray frames, flow buffers, pool and flow object one irtrack benchmark uses.
struct FlowBench {
  std::vector<uint8_t> a = gray_of(frames()[0]), b = gray_of(frames()[1]);
  int w = frames()[0].cols, h = frames()[0].rows;
  std::vector<float> u = std::vector<float>(a.size()), v = std::vector<float>(a.size());
  ThreadPool pool;
  FarnebackFlow flow;
  FarnebackParams params;
  explicit FlowBench(const benchmark::State& state) : pool(static_cast<int>(state.range(0))), params(params_of(state)) {
    flow.set_thread_pool(&pool);
  }
  ConstPlane8 frame(bool first) const { return {(first ? a : b).data(), w, h, w}; }
  FloatPlane pu() { return {u.data(), w, h, w}; }
  FloatPlane pv() { return {v.data(), w, h, w}; }
};

// Untimed calls before the timed ones, for a video's steady state: buffers are sized on the
// first frame (steady state allocates nothing), and at several threads the first six frames
// time the box's three splits in turn before the fastest is kept (FarnebackFlow::BoxSplit).
constexpr int kWarmupCalls = 8;

void BM_Farneback_irtrack(benchmark::State& state) {
  if (!have_frames(state)) return;
  FlowBench fb(state);
  for (int i = 0; i < kWarmupCalls; ++i) fb.flow.compute(fb.frame(true), fb.frame(false), fb.params, fb.pu(), fb.pv());
  for (auto _ : state) fb.flow.compute(fb.frame(true), fb.frame(false), fb.params, fb.pu(), fb.pv());
  set_flow_counters(state, fb.w, fb.h);
}
BENCHMARK(BM_Farneback_irtrack)->ArgNames({"threads", "opencv_sums"})->ArgsProduct({{1, 2}, {1, 0}})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// Two threads with each of the box's splits forced (the default, kAuto, times all three and
// keeps the fastest): split 1 = column parts, 2 = pipeline, 3 = sweeps.
void BM_Farneback_irtrack_split(benchmark::State& state) {
  if (!have_frames(state)) return;
  FlowBench fb(state);
  const FarnebackFlow::BoxSplit splits[] = {FarnebackFlow::BoxSplit::kColumns, FarnebackFlow::BoxSplit::kPipeline,
                                             FarnebackFlow::BoxSplit::kSweeps};
  fb.flow.set_box_split(splits[state.range(2) - 1]);
  for (int i = 0; i < kWarmupCalls; ++i) fb.flow.compute(fb.frame(true), fb.frame(false), fb.params, fb.pu(), fb.pv());
  for (auto _ : state) fb.flow.compute(fb.frame(true), fb.frame(false), fb.params, fb.pu(), fb.pv());
  set_flow_counters(state, fb.w, fb.h);
}
BENCHMARK(BM_Farneback_irtrack_split)->ArgNames({"threads", "opencv_sums", "split"})->ArgsProduct({{2}, {1}, {1, 2, 3}})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// Whole sweeps at 2 threads led by thread 0 (the caller), thread 1 (the pool's worker) or,
// lead:2, by the thread measured fastest (the default, FarnebackFlow::next_sweep_lead). The
// VM's two CPUs differ in speed for minutes at a time and the lead runs 3 of each level's 5
// sweeps: the adaptive row should match the faster of the fixed ones (which one depends on
// where the OS put the two threads in this run).
void BM_Farneback_irtrack_lead(benchmark::State& state) {
  if (!have_frames(state)) return;
  FlowBench fb(state);
  fb.flow.set_box_split(FarnebackFlow::BoxSplit::kSweeps);
  fb.flow.set_sweep_lead(state.range(2) == 2 ? -1 : static_cast<int>(state.range(2)));
  for (int i = 0; i < kWarmupCalls; ++i) fb.flow.compute(fb.frame(true), fb.frame(false), fb.params, fb.pu(), fb.pv());
  for (auto _ : state) fb.flow.compute(fb.frame(true), fb.frame(false), fb.params, fb.pu(), fb.pv());
  set_flow_counters(state, fb.w, fb.h);
}
BENCHMARK(BM_Farneback_irtrack_lead)->ArgNames({"threads", "opencv_sums", "lead"})->ArgsProduct({{2}, {1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// The pair at 1 to 6 iterations (the paper's 5), the sweeps forced at 2 threads: how the
// iterations share the threads. With whole sweeps one thread runs every other iteration, so an
// odd count leaves one thread idle for the last sweep of each level: at 2 threads each odd
// iteration adds about twice the time of an even one.
void BM_Farneback_irtrack_iterations(benchmark::State& state) {
  if (!have_frames(state)) return;
  FlowBench fb(state);
  fb.params.iterations = static_cast<int>(state.range(2));
  if (state.range(0) > 1) fb.flow.set_box_split(FarnebackFlow::BoxSplit::kSweeps);
  for (int i = 0; i < kWarmupCalls; ++i) fb.flow.compute(fb.frame(true), fb.frame(false), fb.params, fb.pu(), fb.pv());
  for (auto _ : state) fb.flow.compute(fb.frame(true), fb.frame(false), fb.params, fb.pu(), fb.pv());
  set_flow_counters(state, fb.w, fb.h);
}
BENCHMARK(BM_Farneback_irtrack_iterations)->ArgNames({"threads", "opencv_sums", "iterations"})
    ->ArgsProduct({{1, 2}, {1}, {1, 2, 3, 4, 5, 6}})->Unit(benchmark::kMillisecond)->UseRealTime();

// The tracker's use: one new frame per call, the previous frame's expansion reused.
void BM_Farneback_irtrack_streaming(benchmark::State& state) {
  if (!have_frames(state)) return;
  FlowBench fb(state);
  fb.flow.push_frame(fb.frame(true), fb.params);
  bool first = false;
  for (int i = 0; i < kWarmupCalls; ++i) {
    fb.flow.compute_next(fb.frame(first), fb.params, fb.pu(), fb.pv());
    first = !first;
  }
  for (auto _ : state) {
    fb.flow.compute_next(fb.frame(first), fb.params, fb.pu(), fb.pv());
    first = !first;
  }
  set_flow_counters(state, fb.w, fb.h);
}
BENCHMARK(BM_Farneback_irtrack_streaming)->ArgNames({"threads", "opencv_sums"})->ArgsProduct({{1, 2}, {1, 0}})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// A video's first flow: a new flow object, push_frame and the first compute_next (the first
// pair), with or without FarnebackFlow::reserve before them (untimed): the cost reserve moves
// to the set-up. range(1) = 1: reserve. Each iteration builds and frees its own flow object,
// then hands the freed pages back to the system (malloc_trim: glibc would otherwise keep them
// for the next iteration's buffers), so each iteration pays the first use of fresh pages, as
// a new process does.
void BM_Farneback_irtrack_first_pair(benchmark::State& state) {
  if (!have_frames(state)) return;
  const auto a = gray_of(frames()[0]), b = gray_of(frames()[1]);
  const int w = frames()[0].cols, h = frames()[0].rows;
  std::vector<float> u(a.size()), v(a.size());
  ThreadPool pool(static_cast<int>(state.range(0)));
  const FarnebackParams p;
  malloc_trim(0);
  for (auto _ : state) {
    state.PauseTiming();
    auto flow = std::make_unique<FarnebackFlow>();
    flow->set_thread_pool(&pool);
    if (state.range(1) != 0) flow->reserve(w, h, p);
    state.ResumeTiming();
    flow->push_frame({a.data(), w, h, w}, p);
    flow->compute_next({b.data(), w, h, w}, p, {u.data(), w, h, w}, {v.data(), w, h, w});
    state.PauseTiming();
    flow.reset();
    malloc_trim(0);
    state.ResumeTiming();
  }
}
BENCHMARK(BM_Farneback_irtrack_first_pair)->ArgNames({"threads", "reserve"})->ArgsProduct({{1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(10);

void BM_Farneback_opencv(benchmark::State& state) {
  if (!have_frames(state)) return;
  const auto a = gray_of(frames()[0]), b = gray_of(frames()[1]);
  const int w = frames()[0].cols, h = frames()[0].rows;
  const cv::Mat ma(h, w, CV_8U, const_cast<uint8_t*>(a.data())), mb(h, w, CV_8U, const_cast<uint8_t*>(b.data()));
  cv::Mat flow;
  cv::setNumThreads(static_cast<int>(state.range(0)));
  cv::calcOpticalFlowFarneback(ma, mb, flow, 0.5, 5, 9, 5, 5, 1.1, 0);  // untimed warm-up, as for irtrack
  for (auto _ : state) cv::calcOpticalFlowFarneback(ma, mb, flow, 0.5, 5, 9, 5, 5, 1.1, 0);
  cv::setNumThreads(1);
  set_flow_counters(state, w, h);
}
BENCHMARK(BM_Farneback_opencv)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// One frame from decoded BGR to the detector's float tensor: gray, then [g, d1, d2]
// normalised (/255) into 3 x 512 x 640 floats; the history frames are already gray.
void BM_GrayFdFusedInput(benchmark::State& state, Isa isa) {
  if (!have_frames(state)) return;
  if (!isa_available(isa)) {
    state.SkipWithError("ISA not available on this CPU");
    return;
  }
  const cv::Mat& bgr = frames()[2];
  const int w = bgr.cols, h = bgr.rows;
  const auto p1 = gray_of(frames()[1]), p2 = gray_of(frames()[0]);
  std::vector<uint8_t> g(p1.size());
  std::vector<float> tensor(3 * p1.size());
  const DynamicsRowTable* rows = &dynamics_rows_for(isa);
  FusedInputBuilder builder;
  builder.set_rows(rows);
  InputLayout layout;
  layout.width = w;
  layout.height = h;
  for (auto _ : state) {
    convert_to_gray({bgr.data, w, h, static_cast<ptrdiff_t>(bgr.step), PixelFormat::kBgr8}, {g.data(), w, h, w}, {}, rows);
    builder.build_fd({g.data(), w, h, w}, {p1.data(), w, h, w}, {p2.data(), w, h, w}, layout, tensor.data());
    benchmark::DoNotOptimize(tensor.data());
  }
  // Bytes written (the float tensor); the memcpy peer writes the same number of bytes.
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(tensor.size() * sizeof(float)));
}
BENCHMARK_CAPTURE(BM_GrayFdFusedInput, scalar, Isa::kScalar)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_GrayFdFusedInput, sse4, Isa::kSse4)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_GrayFdFusedInput, avx2, Isa::kAvx2)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_GrayFdFusedInput, avx512, Isa::kAvx512)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_MemcpyTensorPeer(benchmark::State& state) {
  const size_t bytes = 3 * 640 * 512 * sizeof(float);
  std::vector<char> a(bytes, 1), b(bytes);
  for (auto _ : state) {
    std::memcpy(b.data(), a.data(), bytes);
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(bytes));
}
BENCHMARK(BM_MemcpyTensorPeer)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
}  // namespace irtrack

int main(int argc, char** argv) {
  // OpenCV allocates its Farneback buffers (tens of MB) on every call. With glibc's default,
  // dynamic mmap threshold they can come back as fresh pages each time, and the page faults
  // cost the peer ~30 ms a call (104 ms instead of 70 ms here), depending on what ran before.
  // A fixed high threshold keeps freed blocks for reuse: the peer always runs at its best.
  // irtrack allocates nothing per call, so this changes nothing for it.
  // IRTRACK_BENCH_DEFAULT_MALLOC=1 keeps glibc's defaults, to see the difference.
  if (std::getenv("IRTRACK_BENCH_DEFAULT_MALLOC") == nullptr) {
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
  }
  benchmark::Initialize(&argc, argv);
  irtrack::bench::PeerRatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\nratios measured in this run (peer time / irtrack time):\n");
  std::vector<std::pair<std::string, std::string>> flow_pairs;
  for (const char* kind : {"BM_Farneback_irtrack", "BM_Farneback_irtrack_streaming"})
    for (int threads : {1, 2})
      for (int sums : {1, 0})
        flow_pairs.push_back({std::string(kind) + "/threads:" + std::to_string(threads) + "/opencv_sums:" +
                                  std::to_string(sums) + "/real_time",
                              "BM_Farneback_opencv/threads:" + std::to_string(threads) + "/real_time"});
  for (int split : {1, 2, 3})
    flow_pairs.push_back({"BM_Farneback_irtrack_split/threads:2/opencv_sums:1/split:" + std::to_string(split) +
                              "/real_time",
                          "BM_Farneback_opencv/threads:2/real_time"});
  reporter.print_ratios(flow_pairs, "farneback 640x512");
  reporter.print_ratios({{"BM_GrayFdFusedInput/avx512/real_time", "BM_MemcpyTensorPeer/real_time"},
                         {"BM_GrayFdFusedInput/avx2/real_time", "BM_MemcpyTensorPeer/real_time"},
                         {"BM_GrayFdFusedInput/scalar/real_time", "BM_MemcpyTensorPeer/real_time"}},
                        "gray+FD+fused input vs memcpy of the tensor bytes");
  benchmark::Shutdown();
  return 0;
}

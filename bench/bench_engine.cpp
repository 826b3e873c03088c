// End-to-end engine latency: every model file in bench/models/ (bench/make_bench_models.sh
// makes the three n-scale AFPN-P2345-C3k2 configs at 640x512) at 1 and 2 threads, with
// the time per run (ms) and counters for GFLOP/s and arena bytes. The ONNX Runtime peer on the same ONNX
// files: bench/peers/run_engine_vs_ort.sh (one run, prints the ratios).
//   IRTRACK_BENCH_MODELS=DIR overrides the folder; IRTRACK_BENCH_KERNELS=reference times the
//   scalar reference kernels instead of the fast ones.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "engine/runtime/session.h"

namespace irtrack {
namespace {

void BM_Model(benchmark::State& state, const std::string& path, int threads) {
  Session s;
  SessionOptions o;
  o.threads = threads;
  const char* k = std::getenv("IRTRACK_BENCH_KERNELS");
  o.kernels = k && std::string(k) == "reference" ? KernelSet::kReference : KernelSet::kFast;
  Status st = s.load(path, o);
  if (!st.ok()) {
    state.SkipWithError(st.message().c_str());
    return;
  }
  for (size_t i = 0; i < s.input_count(); ++i) {
    const TensorInfo& t = s.input_info(i);
    if (t.dtype != DType::kFloat32) continue;
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    float* p = static_cast<float*>(s.input_data(i));
    for (int64_t e = 0; e < t.count(); ++e) p[e] = u(rng);
  }
  for (auto _ : state) {
    st = s.run();
    if (!st.ok()) {
      state.SkipWithError(st.message().c_str());
      return;
    }
  }
  const double flops = static_cast<double>(s.flops());
  state.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["GFLOP"] = flops * 1e-9;
  state.counters["arena_MB"] = static_cast<double>(s.arena_bytes()) / (1 << 20);
}

std::string models_dir() {
  const char* e = std::getenv("IRTRACK_BENCH_MODELS");
  return e ? e : std::string(IRTRACK_SOURCE_DIR) + "/bench/models";
}

}  // namespace
}  // namespace irtrack

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(irtrack::models_dir(), ec))
    if (e.path().extension() == ".irm") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  if (files.empty())
    std::fprintf(stderr, "bench_engine: no .irm files in %s (run bench/make_bench_models.sh)\n", irtrack::models_dir().c_str());
  for (const std::string& f : files)
    for (int threads : {1, 2}) {
      const std::string name = "engine/" + fs::path(f).stem().string() + "/threads:" + std::to_string(threads);
      benchmark::RegisterBenchmark(name.c_str(), [f, threads](benchmark::State& s) { irtrack::BM_Model(s, f, threads); })
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime()
          ->MinTime(0.5);
    }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

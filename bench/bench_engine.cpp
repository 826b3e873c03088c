// End-to-end engine latency: every model file in bench/models/ (bench/make_bench_models.sh
// makes the three n-scale AFPN-P2345-C3k2 configs at 640x512) at 1 and 2 threads, with
// the time per run (ms) and counters for GFLOP/s and arena bytes. The ONNX Runtime peer on the same ONNX
// files: bench/peers/run_engine_vs_ort.sh (one run, prints the ratios).
//   IRTRACK_BENCH_MODELS=DIR overrides the folder; IRTRACK_BENCH_KERNELS=reference times the
//   scalar reference kernels instead of the fast ones.
// And the models' other kernels one node at a time on their real shapes (node/<model>/<op>/
// <node>/<fast|reference>, 1 thread, GB/s of the node's non-constant inputs and outputs, and
// GFLOP/s where the op registry counts FLOPs):
// every distinct MaxPool, Resize, Softmax, MatMul, Transpose and Sigmoid of the models (the
// convolutions are bench_kernels' layer/...), each run alone as a graph of its own
// (engine/graph/node_graph.h), so the engine picks its kernel as in the model. Not here: the
// ASFF weighted sums and the DFL, which exist only as fusions of several nodes.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <set>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "engine/graph/node_graph.h"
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

void fill_random(Session* s) {
  for (size_t i = 0; i < s->input_count(); ++i) {
    const TensorInfo& t = s->input_info(i);
    if (t.dtype != DType::kFloat32) continue;
    std::mt19937 rng(static_cast<uint32_t>(i + 1));
    std::uniform_real_distribution<float> u(-2.0f, 2.0f);
    float* p = static_cast<float*>(s->input_data(i));
    for (int64_t e = 0; e < t.count(); ++e) p[e] = u(rng);
  }
}

int64_t io_bytes(const Graph& g) {
  int64_t b = 0;
  for (int32_t t : g.inputs) b += g.tensors[static_cast<size_t>(t)].count() * static_cast<int64_t>(dtype_size(g.tensors[static_cast<size_t>(t)].dtype));
  for (int32_t t : g.outputs) b += g.tensors[static_cast<size_t>(t)].count() * static_cast<int64_t>(dtype_size(g.tensors[static_cast<size_t>(t)].dtype));
  return b;
}

void BM_Node(benchmark::State& state, const Graph& node, KernelSet kernels) {
  Session s;
  SessionOptions o;
  o.kernels = kernels;
  Status st = s.load_graph(node, o);
  if (!st.ok()) {
    state.SkipWithError(st.message().c_str());
    return;
  }
  fill_random(&s);
  for (auto _ : state) {
    st = s.run();
    if (!st.ok()) {
      state.SkipWithError(st.message().c_str());
      return;
    }
  }
  state.SetBytesProcessed(state.iterations() * io_bytes(node));
  const double flops = static_cast<double>(s.flops());  // the op registry's count (MatMul: 2 m k n)
  if (flops > 0) state.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// The node graphs of `path`'s nodes of the timed op types whose op, input shapes and attributes
// no earlier node (of any model) had, with the node's name.
void collect_nodes(const std::string& path, std::set<std::string>* seen,
                   std::vector<std::pair<std::string, Graph>>* out) {
  static const char* const kOps[] = {"MaxPool", "Resize", "Softmax", "MatMul", "Transpose", "Sigmoid"};
  Session s;
  const Status st = s.load(path, SessionOptions());
  if (!st.ok()) {
    std::fprintf(stderr, "bench_engine: %s: %s\n", path.c_str(), st.message().c_str());
    return;
  }
  const Graph& g = s.graph();
  for (size_t k = 0; k < g.nodes.size(); ++k) {
    const Node& n = g.nodes[k];
    if (std::find_if(std::begin(kOps), std::end(kOps), [&](const char* op) { return n.op == op; }) == std::end(kOps))
      continue;
    std::string key = n.op;
    for (int32_t t : n.inputs) {
      key += "|";
      if (t < 0) continue;
      for (int64_t d : g.tensors[static_cast<size_t>(t)].shape) key += std::to_string(d) + "x";
    }
    for (const auto& a : n.attributes) {
      key += "|" + a.first + "=" + std::to_string(a.second.i) + "," + std::to_string(a.second.f) + a.second.s;
      for (int64_t v : a.second.ints) key += "," + std::to_string(v);
      for (double v : a.second.floats) key += "," + std::to_string(v);
    }
    if (!seen->insert(key).second) continue;
    Graph one;
    if (!node_graph(g, k, &one).ok()) continue;
    out->emplace_back(n.op + "/" + n.name, std::move(one));
  }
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
  // Node graphs live until the end (the benchmarks refer to them; a deque never moves them).
  static std::deque<std::pair<std::string, irtrack::Graph>> nodes;
  std::set<std::string> seen;
  for (const std::string& f : files) {
    std::vector<std::pair<std::string, irtrack::Graph>> found;
    irtrack::collect_nodes(f, &seen, &found);
    const std::string model = fs::path(f).stem().string();
    for (auto& nd : found) {
      nodes.push_back(std::move(nd));
      const std::string& what = nodes.back().first;
      const irtrack::Graph* g = &nodes.back().second;
      for (irtrack::KernelSet k : {irtrack::KernelSet::kFast, irtrack::KernelSet::kReference}) {
        const std::string name = "node/" + model + "/" + what + (k == irtrack::KernelSet::kFast ? "/fast" : "/reference");
        benchmark::RegisterBenchmark(name.c_str(), [g, k](benchmark::State& s) { irtrack::BM_Node(s, *g, k); })
            ->Unit(benchmark::kMicrosecond)
            ->UseRealTime();
      }
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

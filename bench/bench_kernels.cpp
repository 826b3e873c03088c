// Kernel benchmarks: the machine's fp32 FMA peak (one core, independent FMA chains in
// registers, per ISA) and the convolution kernels on every distinct layer shape of the three
// reference detectors (n-scale AFPN-P2345-C3k2 at 640x512), as `irtrack layers` dumped them
// into bench/layer_shapes.csv (bench/dump_layer_shapes.sh; IRTRACK_LAYER_SHAPES overrides the
// path). Each shape runs the kernel the engine picks for it (the CSV's kernel column), and 3x3
// stride-1 shapes also the alternatives (direct, Winograd F2 and F4), with GFLOP/s and peak%,
// the share of the FMA peak measured in this process; each depthwise + 1x1 pair the engine runs
// as one kernel (the CSV's fused_into column) also as that fused kernel (`fused/`). At the
// end, per model: the sum of its layers' times (one thread, each layer on its own) and their
// FLOP-weighted share of the peak.
// Also the standalone activations (SiLU, Sigmoid) per ISA and scalar, in GB/s.
// IRTRACK_BENCH_REFERENCE=1 adds one timed run of the scalar reference per shape (slow).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "kernels/common/isa.h"
#include "kernels/conv/conv2d_fast.h"
#include "kernels/conv/conv2d_reference.h"
#include "kernels/conv/winograd.h"
#include "kernels/eltwise/activation_fast.h"
#include "kernels/eltwise/activation_reference.h"
#include "bench/peer_ratio_reporter.h"

namespace irtrack {

// The per-ISA peak loops (bench/fma_peak_simd.cpp).
#ifdef IRTRACK_HAVE_ISA_AVX2
double fma_peak_run_avx2(int64_t iters, float* sink);
#endif
#ifdef IRTRACK_HAVE_ISA_AVX512
double fma_peak_run_avx512(int64_t iters, float* sink);
#endif
#ifdef IRTRACK_HAVE_ISA_NEON
double fma_peak_run_neon(int64_t iters, float* sink);
#endif

namespace {

void BM_FmaPeak(benchmark::State& state, double (*run)(int64_t, float*)) {
  float sink = 0;
  double flops = 0;
  for (auto _ : state) {
    flops = run(int64_t(1) << 16, &sink);
    benchmark::DoNotOptimize(sink);
  }
  state.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// A standalone activation over 16384 floats (64 KB in, 64 KB out: in L2) in [-8, 8), where
// the detectors' pre-activations mostly lie: the epilogue every convolution runs, alone.
// `isa` null: the scalar reference. GB/s of the bytes read and written, and values per second.
void BM_Activation(benchmark::State& state, Activation act, const ActivationFastTable* t) {
  constexpr size_t kN = 16384;
  std::vector<float> x(kN), y(kN);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> dist(-8.0f, 8.0f);
  for (float& v : x) v = dist(rng);
  for (auto _ : state) {
    if (t) t->rows(act, x.data(), y.data(), kN);
    else activation_reference(act, x.data(), y.data(), kN);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(2 * kN * sizeof(float)));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(kN));
}

// One distinct layer shape of bench/layer_shapes.csv and where it occurs.
struct LayerShape {
  Conv2dShape s;
  Activation act = Activation::kNone;
  std::string path;                     // the kernel the engine picked when the file was dumped
  std::map<std::string, int> per_model;  // model -> layers of this shape
  std::string name;                     // benchmark name stem
};

// A depthwise convolution and the 1x1 that reads it, which the engine runs as one kernel
// (depthwise_pointwise_rows), as `irtrack layers` named the pair in its fused_into column.
struct FusedPairShape {
  LayerShape dw, pw;
  std::string name;  // benchmark name stem
  bool has_after = false;
  LayerShape after;  // the second 1x1 in the same pass (has_after)
};

Activation parse_act(const std::string& a, bool* ok) {
  *ok = true;
  if (a == "silu") return Activation::kSilu;
  if (a == "sigmoid") return Activation::kSigmoid;
  *ok = a == "none";
  return Activation::kNone;
}

// Reads the CSV `irtrack layers` writes (22 columns, or 23 with fused_into); the distinct
// layer shapes into `out` and the distinct fused pairs into `pairs`; false (with a message
// naming the line) on a bad file.
bool read_layer_shapes(const std::string& path, std::vector<LayerShape>* out, std::vector<FusedPairShape>* pairs,
                       std::string* err) {
  std::ifstream f(path);
  if (!f) {
    *err = path + ": cannot open (generate it with bash bench/dump_layer_shapes.sh)";
    return false;
  }
  std::string line;
  std::getline(f, line);
  if (line.rfind("model,node,n,ic,", 0) != 0) {
    *err = path + ": not an `irtrack layers` CSV (header '" + line + "')";
    return false;
  }
  std::map<std::string, size_t> index;
  std::map<std::pair<std::string, std::string>, size_t> by_node;  // (model, node) -> out index
  struct PairRow {
    std::string model, dw, pw;
    int line;
  };
  std::vector<PairRow> pair_rows;
  for (int no = 2; std::getline(f, line); ++no) {
    if (line.empty()) continue;
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) c.push_back(cell);
    if (!line.empty() && line.back() == ',') c.emplace_back();  // an empty last column
    if (c.size() != 22 && c.size() != 23) {
      *err = path + ":" + std::to_string(no) + ": expected 22 or 23 columns, found " + std::to_string(c.size());
      return false;
    }
    if (c.size() == 23 && !c[22].empty()) pair_rows.push_back({c[0], c[1], c[22], no});
    int64_t v[16];
    for (int i = 0; i < 16; ++i) {
      char* end = nullptr;
      v[i] = std::strtoll(c[static_cast<size_t>(2 + i)].c_str(), &end, 10);
      if (end == c[static_cast<size_t>(2 + i)].c_str() || *end || v[i] < 0 || v[i] > (1 << 20)) {
        *err = path + ":" + std::to_string(no) + ": column " + std::to_string(3 + i) + " is not a size";
        return false;
      }
    }
    LayerShape l;
    Conv2dShape& s = l.s;
    s.n = v[0]; s.ic = v[1]; s.ih = v[2]; s.iw = v[3]; s.oc = v[4]; s.oh = v[5]; s.ow = v[6];
    s.kh = v[7]; s.kw = v[8]; s.stride_h = v[9]; s.stride_w = v[10]; s.dil_h = v[11]; s.dil_w = v[12];
    s.pad_top = v[13]; s.pad_left = v[14]; s.groups = v[15];
    bool ok = true;
    l.act = parse_act(c[18], &ok);
    if (!ok || s.n < 1 || s.ic < 1 || s.oc < 1 || s.groups < 1 || s.ic % s.groups || s.oc % s.groups || s.kh < 1 ||
        s.kw < 1 || s.stride_h < 1 || s.stride_w < 1 || s.dil_h < 1 || s.dil_w < 1 || s.oh < 1 || s.ow < 1 ||
        s.n * s.ic * s.ih * s.iw > (int64_t(1) << 28) || s.n * s.oc * s.oh * s.ow > (int64_t(1) << 28)) {
      *err = path + ":" + std::to_string(no) + ": inconsistent or oversized layer (activation, channels, sizes)";
      return false;
    }
    l.path = c[21];
    char key[256];
    std::snprintf(key, sizeof key, "%lldx%lldx%lld-%lld_k%lldx%llds%lldg%lld_p%lld_%s", static_cast<long long>(s.ic),
                  static_cast<long long>(s.ih), static_cast<long long>(s.iw), static_cast<long long>(s.oc),
                  static_cast<long long>(s.kh), static_cast<long long>(s.kw), static_cast<long long>(s.stride_h),
                  static_cast<long long>(s.groups), static_cast<long long>(s.pad_top), c[18].c_str());
    auto it = index.find(key);
    if (it == index.end()) {
      l.name = key;
      it = index.emplace(key, out->size()).first;
      out->push_back(l);
    }
    ++(*out)[it->second].per_model[c[0]];
    by_node[{c[0], c[1]}] = it->second;
  }
  // A 1x1 row's fused_into names the second 1x1 run in its pair's pass.
  std::map<std::pair<std::string, std::string>, size_t> after_of;  // (model, 1x1 node) -> out index
  for (const PairRow& r : pair_rows) {
    const auto first = by_node.find({r.model, r.dw}), second = by_node.find({r.model, r.pw});
    if (second == by_node.end()) {
      *err = path + ":" + std::to_string(r.line) + ": fused_into names '" + r.pw + "', no layer of model " + r.model;
      return false;
    }
    const LayerShape &a = (*out)[first->second], &b = (*out)[second->second];
    if (!conv2d_is_pointwise(a.s)) continue;
    if (!conv2d_is_pointwise(b.s) || b.s.ic != a.s.oc || b.s.ih != a.s.oh || b.s.iw != a.s.ow || b.s.n != a.s.n) {
      *err = path + ":" + std::to_string(r.line) + ": fused_into names a layer that is not a 1x1 reading this one";
      return false;
    }
    after_of[{r.model, r.dw}] = second->second;
  }
  std::set<std::string> pair_names;  // distinct pairs
  for (const PairRow& r : pair_rows) {
    const auto dw = by_node.find({r.model, r.dw}), pw = by_node.find({r.model, r.pw});
    const LayerShape &d = (*out)[dw->second], &q = (*out)[pw->second];
    if (conv2d_is_pointwise(d.s)) continue;  // a second 1x1 (above)
    if (!conv2d_is_depthwise(d.s) || !conv2d_is_pointwise(q.s) || q.s.ic != d.s.oc || q.s.ih != d.s.oh ||
        q.s.iw != d.s.ow || q.s.n != d.s.n) {
      *err = path + ":" + std::to_string(r.line) + ": fused_into pairs layers that are not a depthwise and its 1x1";
      return false;
    }
    FusedPairShape f;
    f.dw = d;
    f.pw = q;
    f.name = d.name + "+" + q.name;
    const auto after = after_of.find({r.model, r.pw});
    if (after != after_of.end()) {
      f.has_after = true;
      f.after = (*out)[after->second];
      f.name += "+" + f.after.name;
    }
    if (pair_names.insert(f.name).second) pairs->push_back(f);
  }
  return true;
}

// The measured FMA peak of the active ISA in GFLOP/s (best of a few short runs), 0 if unknown.
double measured_peak_gflops() {
  double (*run)(int64_t, float*) = nullptr;
#ifdef IRTRACK_HAVE_ISA_AVX512
  if (!run && active_isa() == Isa::kAvx512) run = fma_peak_run_avx512;
#endif
#ifdef IRTRACK_HAVE_ISA_AVX2
  if (!run && active_isa() == Isa::kAvx2) run = fma_peak_run_avx2;
#endif
#ifdef IRTRACK_HAVE_ISA_NEON
  if (!run && active_isa() == Isa::kNeon) run = fma_peak_run_neon;
#endif
  if (!run) return 0;
  float sink = 0;
  double best = 0;
  for (int i = 0; i < 20; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const double flops = run(int64_t(1) << 18, &sink);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::max(best, flops / dt * 1e-9);
  }
  benchmark::DoNotOptimize(sink);
  return best;
}

double g_peak_gflops = 0;

// GFLOP/s (direct-convolution FLOPs, also for Winograd, which does fewer) and peak%, the
// share of the measured FMA peak, from the loop's own clock (`seconds` over all iterations).
void set_rate_counters(benchmark::State& state, int64_t flops, double seconds) {
  const double gflop = static_cast<double>(flops) * 1e-9;
  state.counters["GFLOP/s"] = benchmark::Counter(gflop, benchmark::Counter::kIsIterationInvariantRate);
  if (g_peak_gflops > 0 && seconds > 0)
    state.counters["peak%"] = 100.0 * gflop * static_cast<double>(state.iterations()) / seconds / g_peak_gflops;
}

// Wall time of the benchmark loop body, summed (for peak%).
class LoopClock {
 public:
  void start() { t0_ = std::chrono::steady_clock::now(); }
  void stop() { total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  double seconds() const { return total_; }

 private:
  std::chrono::steady_clock::time_point t0_;
  double total_ = 0;
};

struct ConvData {
  std::vector<float> x, w, b, y;
  explicit ConvData(const Conv2dShape& s) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    x.resize(static_cast<size_t>(s.n * s.ic * s.ih * s.iw));
    w.resize(static_cast<size_t>(s.oc * (s.ic / s.groups) * s.kh * s.kw));
    b.resize(static_cast<size_t>(s.oc));
    y.resize(static_cast<size_t>(s.n * s.oc * s.oh * s.ow));
    for (auto& v : x) v = u(rng);
    for (auto& v : w) v = u(rng);
    for (auto& v : b) v = u(rng);
  }
};

// The direct / pointwise / depthwise fast kernels, or (fast = false) the scalar reference.
// With oc_vectors: the direct kernel vectorised over output channels (rows_oc).
void BM_Conv(benchmark::State& state, const LayerShape& l, bool fast, bool oc_vectors = false) {
  const Conv2dShape& s = l.s;
  ConvData d(s);
  const Conv2dFastTable* t = fast ? conv2d_fast_table(active_isa()) : nullptr;
  if (fast && (!t || !conv2d_fast_supported(s) || (oc_vectors && !conv2d_oc_supported(s)))) {
    state.SkipWithError("no fast convolution for this ISA or shape");
    return;
  }
  Conv2dFastArgs a;
  std::vector<float> packed, scratch;
  if (t) {
    a.s = s;
    a.x = d.x.data();
    packed = oc_vectors               ? conv2d_pack_weights_oc(s, d.w.data(), t->lanes)
             : conv2d_is_depthwise(s) ? d.w
                                      : conv2d_pack_weights(s, d.w.data(), t->mr);
    a.w = packed.data();
    a.bias = d.b.data();
    a.act = l.act;
    a.y = d.y.data();
    a.panel_len = conv2d_fast_panel_len(s, t->lanes);
    scratch.resize(static_cast<size_t>(conv2d_fast_scratch_floats(s, t->lanes)));
  }
  LoopClock clock;
  for (auto _ : state) {
    clock.start();
    for (int64_t n = 0; n < s.n; ++n) {
      if (!t) conv2d_reference(s, d.x.data(), d.w.data(), d.b.data(), l.act, d.y.data(), n * s.oc, (n + 1) * s.oc);
      else if (oc_vectors) t->rows_oc(a, n, 0, s.oh, scratch.data());
      else if (conv2d_is_pointwise(s)) t->pointwise(a, n, 0, s.oh * s.ow, scratch.data());
      else if (conv2d_is_depthwise(s)) t->depthwise_rows(a, n, 0, s.oh, scratch.data());
      else t->rows(a, n, 0, s.oh, scratch.data());
    }
    benchmark::DoNotOptimize(d.y.data());
    clock.stop();
  }
  set_rate_counters(state, conv2d_flops(s), clock.seconds());
  state.SetLabel(std::string(fast ? t->isa : "reference"));
}

// A depthwise + 1x1 pair as the engine runs it (one kernel, the depthwise rows of every
// channel into a row buffer, then the 1x1 over the buffer); GFLOP/s over both layers' FLOPs.
void BM_FusedPair(benchmark::State& state, const FusedPairShape& f) {
  const Conv2dFastTable* t = conv2d_fast_table(active_isa());
  if (!t || !conv2d_fast_supported(f.dw.s) || !conv2d_fast_supported(f.pw.s)) {
    state.SkipWithError("no fast convolution for this ISA or shape");
    return;
  }
  ConvData d(f.dw.s), p(f.pw.s), q(f.has_after ? f.after.s : f.pw.s);
  const std::vector<float> packed = conv2d_pack_weights(f.pw.s, p.w.data(), t->mr);
  const std::vector<float> packed_after = f.has_after ? conv2d_pack_weights(f.after.s, q.w.data(), t->mr) : std::vector<float>();
  std::vector<float> scratch(static_cast<size_t>(
      conv2d_fused_scratch_floats(f.dw.s, f.pw.s, t->lanes, f.has_after ? &f.after.s : nullptr)));
  Conv2dFastArgs da, pa;
  da.s = f.dw.s;
  da.x = d.x.data();
  da.w = d.w.data();
  da.bias = d.b.data();
  da.act = f.dw.act;
  da.panel_len = conv2d_fast_panel_len(f.dw.s, t->lanes);
  pa.s = f.pw.s;
  pa.w = packed.data();
  pa.bias = p.b.data();
  pa.act = f.pw.act;
  pa.y = p.y.data();
  Conv2dFastArgs aa;
  if (f.has_after) {
    aa.s = f.after.s;
    aa.w = packed_after.data();
    aa.bias = q.b.data();
    aa.act = f.after.act;
    aa.y = q.y.data();
  }
  LoopClock clock;
  for (auto _ : state) {
    clock.start();
    for (int64_t n = 0; n < f.dw.s.n; ++n)
      t->depthwise_pointwise_rows(da, pa, f.has_after ? &aa : nullptr, n, 0, f.dw.s.oh, scratch.data());
    benchmark::DoNotOptimize(f.has_after ? q.y.data() : p.y.data());
    clock.stop();
  }
  set_rate_counters(state, conv2d_flops(f.dw.s) + conv2d_flops(f.pw.s) + (f.has_after ? conv2d_flops(f.after.s) : 0),
                    clock.seconds());
  state.SetLabel(t->isa);
}

// Winograd F(m x m, 3 x 3); its GFLOP/s count the direct convolution's FLOPs.
void BM_Winograd(benchmark::State& state, const LayerShape& l, int m) {
  const Conv2dShape& s = l.s;
  const WinogradTable* t = winograd_fast_table(active_isa());
  if (!t || !winograd_applicable(s)) {
    state.SkipWithError("no Winograd for this ISA or shape");
    return;
  }
  ConvData d(s);
  const std::vector<float> packed = winograd_pack_weights(s, d.w.data(), m, t->mr);
  std::vector<float> scratch(static_cast<size_t>(winograd_scratch_floats(s, m, t->lanes, t->mr)));
  WinogradArgs a;
  a.s = s;
  a.x = d.x.data();
  a.u = packed.data();
  a.bias = d.b.data();
  a.act = l.act;
  a.y = d.y.data();
  LoopClock clock;
  for (auto _ : state) {
    clock.start();
    for (int64_t n = 0; n < s.n; ++n) t->rows_for(m)(a, n, 0, winograd_tile_rows(s, m), scratch.data());
    benchmark::DoNotOptimize(d.y.data());
    clock.stop();
  }
  set_rate_counters(state, conv2d_flops(s), clock.seconds());
  state.SetLabel(t->isa);
}

std::vector<LayerShape> g_layers;

// The packed GEMM's micro-kernel on its own: the 1x1 kernel (K = 256 input channels in
// order, 256 output channels in register blocks of mr, pixel blocks of up to 3 vectors) with
// no activation, on planes small enough that inputs, weights and outputs stay in L2 (48 and
// 192 pixels: one and four pixel blocks), so its GFLOP/s are the register-blocked loop's,
// not the memory's. Issue 5 asks for >= 80 % of the measured peak here.
std::vector<LayerShape> gemm_shapes() {
  std::vector<LayerShape> out;
  for (int64_t pixels : {48, 192}) {
    LayerShape l;
    l.s.n = 1;
    l.s.ic = 256;
    l.s.oc = 256;
    l.s.ih = l.s.oh = 1;
    l.s.iw = l.s.ow = pixels;
    l.s.kh = l.s.kw = 1;
    l.s.stride_h = l.s.stride_w = 1;
    l.s.dil_h = l.s.dil_w = 1;
    l.s.pad_top = l.s.pad_left = 0;
    l.s.groups = 1;
    l.path = "pointwise";
    l.name = "k256_m256_n" + std::to_string(pixels);
    out.push_back(l);
  }
  return out;
}
std::vector<LayerShape> g_gemm;
std::vector<FusedPairShape> g_pairs;

std::string bench_name(const LayerShape& l, const char* variant) { return "layer/" + l.name + "/" + variant; }

void register_all() {
#ifdef IRTRACK_HAVE_ISA_AVX512
  if (isa_available(Isa::kAvx512))
    benchmark::RegisterBenchmark("fma_peak/avx512", [](benchmark::State& s) { BM_FmaPeak(s, fma_peak_run_avx512); });
#endif
#ifdef IRTRACK_HAVE_ISA_AVX2
  if (isa_available(Isa::kAvx2))
    benchmark::RegisterBenchmark("fma_peak/avx2", [](benchmark::State& s) { BM_FmaPeak(s, fma_peak_run_avx2); });
#endif
#ifdef IRTRACK_HAVE_ISA_NEON
  benchmark::RegisterBenchmark("fma_peak/neon", [](benchmark::State& s) { BM_FmaPeak(s, fma_peak_run_neon); });
#endif
  for (Activation act : {Activation::kSilu, Activation::kSigmoid}) {
    const std::string a = act == Activation::kSilu ? "silu" : "sigmoid";
    benchmark::RegisterBenchmark(("activation/" + a + "/scalar").c_str(),
                                 [act](benchmark::State& s) { BM_Activation(s, act, nullptr); });
    for (Isa isa : available_isas())
      if (const ActivationFastTable* t = activation_fast_table(isa))
        benchmark::RegisterBenchmark(("activation/" + a + "/" + isa_name(isa)).c_str(),
                                     [act, t](benchmark::State& s) { BM_Activation(s, act, t); });
  }
  g_gemm = gemm_shapes();
  for (const LayerShape& l : g_gemm)
    benchmark::RegisterBenchmark(("gemm/" + l.name + "/fast").c_str(), [&l](benchmark::State& s) { BM_Conv(s, l, true); })
        ->Unit(benchmark::kMicrosecond);
  const char* ref_env = std::getenv("IRTRACK_BENCH_REFERENCE");
  const bool with_reference = ref_env && std::string(ref_env) == "1";
  for (const LayerShape& l : g_layers) {
    const auto add = [&l](const char* variant, auto fn) {
      return benchmark::RegisterBenchmark(bench_name(l, variant).c_str(), [&l, fn](benchmark::State& s) { fn(s, l); })
          ->Unit(benchmark::kMicrosecond);
    };
    const auto direct = [](benchmark::State& s, const LayerShape& x) { BM_Conv(s, x, true); };
    const auto f2 = [](benchmark::State& s, const LayerShape& x) { BM_Winograd(s, x, 2); };
    const auto f4 = [](benchmark::State& s, const LayerShape& x) { BM_Winograd(s, x, 4); };
    const auto f6 = [](benchmark::State& s, const LayerShape& x) { BM_Winograd(s, x, 6); };
    const auto oc = [](benchmark::State& s, const LayerShape& x) { BM_Conv(s, x, true, true); };
    const bool three = l.s.kh == 3 && l.s.kw == 3 && l.s.stride_h == 1 && l.s.stride_w == 1 && l.s.groups == 1;
    // The engine's path first ("fast"), then the alternatives a 3x3 stride-1 layer has.
    if (l.path == "winograd_f2") add("fast", f2);
    else if (l.path == "winograd_f4") add("fast", f4);
    else if (l.path == "direct_oc") add("fast", oc);
    else add("fast", direct);
    if (three) {
      if (l.path != "direct") add("direct", direct);
      if (l.path != "winograd_f2") add("winograd_f2", f2);
      if (l.path != "winograd_f4") add("winograd_f4", f4);
      add("winograd_f6", f6);  // measured beside F4, never chosen (docs/performance-log.md)
    }
    if (conv2d_oc_supported(l.s) && l.path != "direct_oc") add("direct_oc", oc);
    if (l.path == "direct_oc") add("direct", direct);
    if (with_reference) add("reference", [](benchmark::State& s, const LayerShape& x) { BM_Conv(s, x, false); })->Iterations(1);
  }
  for (const FusedPairShape& f : g_pairs)
    benchmark::RegisterBenchmark(("fused/" + f.name + "/fast").c_str(), [&f](benchmark::State& s) { BM_FusedPair(s, f); })
        ->Unit(benchmark::kMicrosecond);
}

// Per model: its layers' times summed (each shape's "fast" median or single run x its count).
void print_model_totals(const bench::PeerRatioReporter& r) {
  std::map<std::string, std::pair<double, double>> totals;  // model -> (ms, GFLOP)
  std::map<std::string, bool> complete;
  for (const LayerShape& l : g_layers) {
    const double ms = r.ms(bench_name(l, "fast"));
    for (const auto& kv : l.per_model) {
      if (!complete.count(kv.first)) complete[kv.first] = true;
      if (ms < 0) {
        complete[kv.first] = false;
        continue;
      }
      totals[kv.first].first += ms * kv.second;
      totals[kv.first].second += static_cast<double>(conv2d_flops(l.s)) * 1e-9 * kv.second;
    }
  }
  std::printf("\nconvolution layers per model, summed (one thread, %s, measured peak %.1f GFLOP/s;\n"
              "direct-convolution FLOPs, so Winograd layers can exceed the peak):\n",
              isa_name(active_isa()), g_peak_gflops);
  for (const auto& kv : totals) {
    const double gflops = kv.second.second / (kv.second.first * 1e-3);
    std::printf("  %-10s %8.2f ms for %.2f GFLOP: %.1f GFLOP/s, %.0f%% of peak%s\n", kv.first.c_str(), kv.second.first,
                kv.second.second, gflops, g_peak_gflops > 0 ? 100.0 * gflops / g_peak_gflops : 0.0,
                complete[kv.first] ? "" : " (some layers not run: filtered out)");
  }
}

}  // namespace
}  // namespace irtrack

int main(int argc, char** argv) {
  const char* env = std::getenv("IRTRACK_LAYER_SHAPES");
  const std::string path = env && *env ? env : IRTRACK_LAYER_SHAPES_CSV;
  std::string err;
  if (!irtrack::read_layer_shapes(path, &irtrack::g_layers, &irtrack::g_pairs, &err)) {
    std::fprintf(stderr, "bench_kernels: %s\n", err.c_str());
    return 1;
  }
  irtrack::g_peak_gflops = irtrack::measured_peak_gflops();
  irtrack::register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  irtrack::bench::PeerRatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  irtrack::print_model_totals(reporter);
  benchmark::Shutdown();
  return 0;
}

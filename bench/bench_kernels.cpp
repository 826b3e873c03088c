// Kernel benchmarks: the machine's fp32 FMA peak (one core, independent FMA chains in
// registers, per ISA) and the convolution kernels on layer shapes of the reference detectors
// (n-scale AFPN-P2345-C3k2 at 640x512, read off `irtrack infer --dump-all` of
// bench/models/*.irm), reference and fast, with GFLOP/s and the share of the measured peak.
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "kernels/common/isa.h"
#include "kernels/conv/conv2d_fast.h"
#include "kernels/conv/conv2d_reference.h"
#include "kernels/conv/winograd.h"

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

struct Layer {
  const char* name;
  int64_t ic, h, w, oc, k, stride, pad, groups;
};

// Representative layers (640x512 input): the v8 head's 3x3 on P2, P2 1x1s (AFPN 16->256 and the
// v11 head's 256->256), the v11 head's depthwise 3x3, an AFPN 2x2 stride-2 and 4x4 stride-4
// downsampling, a backbone 3x3 stride 2.
const Layer kLayers[] = {
    {"head_v8_3x3_256_P2", 256, 128, 160, 256, 3, 1, 1, 1},
    {"head_v11_3x3_256to64_P2", 256, 128, 160, 64, 3, 1, 1, 1},
    {"head_3x3_64_P2", 64, 128, 160, 64, 3, 1, 1, 1},
    {"afpn_1x1_16to256_P2", 16, 128, 160, 256, 1, 1, 0, 1},
    {"head_v11_1x1_256_P2", 256, 128, 160, 256, 1, 1, 0, 1},
    {"head_v11_dw3x3_256_P2", 256, 128, 160, 256, 3, 1, 1, 256},
    {"afpn_down2x2_32_P3", 16, 128, 160, 32, 2, 2, 0, 1},
    {"afpn_down4x4_64_P4", 16, 128, 160, 32, 4, 4, 0, 1},
    {"backbone_3x3s2_32to64", 32, 128, 160, 64, 3, 2, 1, 1},
};

Conv2dShape shape_of(const Layer& l) {
  Conv2dShape s;
  s.ic = l.ic; s.ih = l.h; s.iw = l.w; s.oc = l.oc; s.kh = s.kw = l.k; s.stride_h = s.stride_w = l.stride;
  s.pad_top = s.pad_left = l.pad; s.groups = l.groups;
  s.oh = conv_out_size(l.h, l.k, l.stride, l.pad, l.pad, 1);
  s.ow = conv_out_size(l.w, l.k, l.stride, l.pad, l.pad, 1);
  return s;
}

void BM_Conv(benchmark::State& state, const Layer& l, bool fast) {
  const Conv2dShape s = shape_of(l);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> x(static_cast<size_t>(s.ic * s.ih * s.iw)), w(static_cast<size_t>(s.oc * (s.ic / s.groups) * s.kh * s.kw)),
      b(static_cast<size_t>(s.oc)), y(static_cast<size_t>(s.oc * s.oh * s.ow));
  for (auto& v : x) v = u(rng);
  for (auto& v : w) v = u(rng);
  for (auto& v : b) v = u(rng);
  const Conv2dFastTable* t = fast ? conv2d_fast_table(active_isa()) : nullptr;
  if (fast && !t) {
    state.SkipWithError("no fast convolution on this ISA");
    return;
  }
  Conv2dFastArgs a;
  std::vector<float> packed, scratch;
  if (t) {
    a.s = s;
    a.x = x.data();
    packed = conv2d_is_depthwise(s) ? w : conv2d_pack_weights(s, w.data(), t->mr);
    a.w = packed.data();
    a.bias = b.data();
    a.act = Activation::kSilu;
    a.y = y.data();
    a.panel_len = conv2d_fast_panel_len(s, t->lanes);
    scratch.resize(static_cast<size_t>(conv2d_fast_scratch_floats(s, t->lanes)));
  }
  for (auto _ : state) {
    if (!t) conv2d_reference(s, x.data(), w.data(), b.data(), Activation::kSilu, y.data(), 0, s.oc);
    else if (conv2d_is_pointwise(s)) t->pointwise(a, 0, 0, s.oh * s.ow, scratch.data());
    else if (conv2d_is_depthwise(s)) t->depthwise_rows(a, 0, 0, s.oh, scratch.data());
    else t->rows(a, 0, 0, s.oh, scratch.data());
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(static_cast<double>(conv2d_flops(s)) * 1e-9,
                                                 benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(std::string(fast ? t->isa : "reference"));
}

// Winograd on the same layer shapes (3x3 stride 1 only); GFLOP/s counts the direct
// convolution's FLOPs, so it compares with the direct kernel's time.
void BM_Winograd(benchmark::State& state, const Layer& l, int m) {
  const Conv2dShape s = shape_of(l);
  const WinogradTable* t = winograd_fast_table(active_isa());
  if (!t || !winograd_applicable(s)) {
    state.SkipWithError("no Winograd for this ISA or shape");
    return;
  }
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> x(static_cast<size_t>(s.ic * s.ih * s.iw)), w(static_cast<size_t>(s.oc * s.ic * 9)),
      b(static_cast<size_t>(s.oc)), y(static_cast<size_t>(s.oc * s.oh * s.ow));
  for (auto& v : x) v = u(rng);
  for (auto& v : w) v = u(rng);
  for (auto& v : b) v = u(rng);
  const std::vector<float> packed = winograd_pack_weights(s, w.data(), m, t->mr);
  std::vector<float> scratch(static_cast<size_t>(winograd_scratch_floats(s, m, t->lanes, t->mr)));
  WinogradArgs a;
  a.s = s;
  a.x = x.data();
  a.u = packed.data();
  a.bias = b.data();
  a.act = Activation::kSilu;
  a.y = y.data();
  for (auto _ : state) {
    (m == 2 ? t->rows_f2 : t->rows_f4)(a, 0, 0, winograd_tile_rows(s, m), scratch.data());
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(static_cast<double>(conv2d_flops(s)) * 1e-9,
                                                 benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(t->isa);
}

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
  for (const Layer& l : kLayers) {
    benchmark::RegisterBenchmark((std::string("conv/") + l.name + "/fast").c_str(),
                                 [&l](benchmark::State& s) { BM_Conv(s, l, true); })->Unit(benchmark::kMillisecond);
    if (l.k == 3 && l.stride == 1 && l.groups == 1)
      for (int m : {2, 4})
        benchmark::RegisterBenchmark((std::string("conv/") + l.name + "/winograd_f" + std::to_string(m)).c_str(),
                                     [&l, m](benchmark::State& s) { BM_Winograd(s, l, m); })->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("conv/") + l.name + "/reference").c_str(),
                                 [&l](benchmark::State& s) { BM_Conv(s, l, false); })
        ->Unit(benchmark::kMillisecond)->Iterations(1);
  }
}

}  // namespace
}  // namespace irtrack

int main(int argc, char** argv) {
  irtrack::register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

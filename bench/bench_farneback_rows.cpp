// The Farneback flow's row kernels (kernels/flow/farneback_rows.h) one by one, on every ISA
// this CPU has: the whole-flow benchmarks (bench_frame_dynamics) vary by 5-10 % between runs
// on this VM, more than most changes to one kernel, so these time each kernel alone on a
// level-0 block of 640-wide rows small enough to stay in L2 (32 rows of 5 planes, 640 KB
// here): its compute, not the memory behind it. GB/s counts the bytes the kernel reads and
// writes once each (a row read by several taps counts once); MPix/s the output pixels.
// Inputs are random, except the flow the matrix update follows: real frames' flow is mostly
// within a pixel (the fast 3x3 taps path), so `small` draws it in (-0.9, 0.9), and `large`
// draws +-6 px, which sends most vectors to the gathers.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "kernels/common/aligned_vector.h"
#include "kernels/common/isa.h"
#include "kernels/flow/farneback_rows.h"

namespace irtrack {
namespace {

constexpr int kWidth = 640;  // the paper's frames
constexpr int kRows = 32;
constexpr int kPad = 64;  // readable floats around every plane (the SIMD variants read there)

// One plane of kRows x kWidth floats with kPad readable floats around it, rows on 64-byte
// boundaries (as FarnebackFlow's planes).
struct Rows {
  AlignedVector<float> data = AlignedVector<float>(static_cast<size_t>(kWidth) * kRows + 2 * kPad);
  float* row(int y) { return data.data() + kPad + static_cast<ptrdiff_t>(y) * kWidth; }
};

void fill(Rows* r, std::mt19937* rng, float lo, float hi) {
  std::uniform_real_distribution<float> d(lo, hi);
  for (float& v : r->data) v = d(*rng);
}

const FarnebackRowTable* table_or_skip(benchmark::State& state, Isa isa) {
  if (isa_available(isa)) return &farneback_rows_for(isa);
  state.SkipWithError("ISA not available on this CPU");
  return nullptr;
}

void set_counters(benchmark::State& state, int64_t bytes_per_call, int64_t pixels_per_call) {
  state.SetBytesProcessed(state.iterations() * bytes_per_call);
  state.counters["MPix/s"] =
      benchmark::Counter(static_cast<double>(pixels_per_call) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

// The paper's poly_n 5: the expansion's taps reach 5 pixels either side (11 in all, as
// OpenCV's). Its Gaussian weights are not needed for speed: any weights of that size do.
constexpr int kPolyN = 5;
const float kG[kPolyN + 1] = {0.30f, 0.22f, 0.09f, 0.03f, 0.01f, 0.002f};
const float kXg[kPolyN + 1] = {0.0f, 0.22f, 0.18f, 0.09f, 0.04f, 0.01f};
const float kXxg[kPolyN + 1] = {0.0f, 0.22f, 0.36f, 0.27f, 0.16f, 0.05f};
const double kIg[4] = {1.2, -0.3, 0.5, 0.9};

void BM_PolyVertical(benchmark::State& state, Isa isa) {
  const FarnebackRowTable* t = table_or_skip(state, isa);
  if (t == nullptr) return;
  std::mt19937 rng(1);
  Rows img, t0, t1, t2;
  fill(&img, &rng, 0.0f, 255.0f);
  const int pn = kPolyN;
  for (auto _ : state)
    for (int y = pn; y < kRows - pn; ++y) {
      const float* rows[2 * kPolyN + 1];
      for (int i = -pn; i <= pn; ++i) rows[i + pn] = img.row(y + i);
      t->poly_vertical(rows, kG, kXg, kXxg, pn, t0.row(y), t1.row(y), t2.row(y), kWidth);
      benchmark::DoNotOptimize(t2.row(y));
    }
  const int64_t rows = kRows - 2 * pn;
  set_counters(state, rows * kWidth * 4 * (1 + 3), rows * kWidth);  // one new input row, 3 outputs
}

void BM_PolyHorizontal(benchmark::State& state, Isa isa) {
  const FarnebackRowTable* t = table_or_skip(state, isa);
  if (t == nullptr) return;
  std::mt19937 rng(2);
  Rows t0, t1, t2, out[5];
  fill(&t0, &rng, -500.0f, 500.0f);
  fill(&t1, &rng, -500.0f, 500.0f);
  fill(&t2, &rng, -500.0f, 500.0f);
  const int pn = kPolyN;
  for (auto _ : state)
    for (int y = 0; y < kRows; ++y) {
      float* const o[5] = {out[0].row(y), out[1].row(y), out[2].row(y), out[3].row(y), out[4].row(y)};
      // The rows start pn floats in: their extended ends are readable.
      t->poly_horizontal(t0.row(y) + pn, t1.row(y) + pn, t2.row(y) + pn, kG, kXg, kXxg, pn, kIg, o, kWidth - 2 * pn);
      benchmark::DoNotOptimize(o[4]);
    }
  set_counters(state, int64_t{kRows} * (kWidth - 2 * pn) * 4 * (3 + 5), int64_t{kRows} * (kWidth - 2 * pn));
}

void BM_SymVertical(benchmark::State& state, Isa isa) {
  const FarnebackRowTable* t = table_or_skip(state, isa);
  if (t == nullptr) return;
  std::mt19937 rng(3);
  Rows img, out;
  fill(&img, &rng, 0.0f, 255.0f);
  const int r = 3;  // level 2's pyramid blur (sigma 1.5, 7 taps)
  const float k[r + 1] = {0.27f, 0.22f, 0.11f, 0.03f};
  for (auto _ : state)
    for (int y = r; y < kRows - r; ++y) {
      const float* rows[2 * r + 1];
      for (int i = -r; i <= r; ++i) rows[i + r] = img.row(y + i);
      t->sym_vertical(rows, k, r, out.row(y), kWidth);
      benchmark::DoNotOptimize(out.row(y));
    }
  const int64_t rows = kRows - 2 * r;
  set_counters(state, rows * kWidth * 4 * 2, rows * kWidth);
}

// R0, R1 and the flow of kRows rows; the matrix rows of the interior rows 1 .. kRows - 2 (an
// image's first and last rows take the slower paths, 2 rows of 512 at level 0 but 2 of 32
// here) into 5 rows reused.
void BM_UpdateMatrices(benchmark::State& state, Isa isa, float flow_range) {
  const FarnebackRowTable* t = table_or_skip(state, isa);
  if (t == nullptr) return;
  std::mt19937 rng(4);
  Rows r0[5], r1[5], u, v, m[5];
  for (int p = 0; p < 5; ++p) {
    fill(&r0[p], &rng, -1.0f, 1.0f);
    fill(&r1[p], &rng, -1.0f, 1.0f);
  }
  fill(&u, &rng, -flow_range, flow_range);
  fill(&v, &rng, -flow_range, flow_range);
  FlowMatricesRow row;
  for (int p = 0; p < 5; ++p) {
    row.r1[p] = r1[p].row(0);
    row.m[p] = m[p].row(0);
  }
  row.r1_stride = kWidth;
  row.width = kWidth;
  row.height = kRows;
  row.x_begin = 0;
  row.x_end = kWidth;
  for (auto _ : state)
    for (int y = 1; y + 1 < kRows; ++y) {
      for (int p = 0; p < 5; ++p) row.r0[p] = r0[p].row(y);
      row.u = u.row(y);
      row.v = v.row(y);
      row.y = y;
      t->update_matrices(row);
      benchmark::DoNotOptimize(row.m[4]);
    }
  // R0 (5 planes), R1 (5 planes, each row counted once), the flow (2), the matrices (5).
  set_counters(state, int64_t{kRows - 2} * kWidth * 4 * 17, int64_t{kRows - 2} * kWidth);
}

// OpenCV's running float64 box sums and solve (winsize 9: m = 4), batches of kBoxSolveRows
// rows over matrix rows in a ring as iterate_opencv_box uses it, whole rows.
void BM_BoxRowsF64(benchmark::State& state, Isa isa) {
  const FarnebackRowTable* t = table_or_skip(state, isa);
  if (t == nullptr) return;
  std::mt19937 rng(5);
  const int m = 4;
  Rows mat[5], u, v;
  for (auto& p : mat) fill(&p, &rng, 0.0f, 2.0f);
  std::vector<double> vsum_store(5 * kWidth, 0.0);
  double* const vsum[5] = {&vsum_store[0], &vsum_store[kWidth], &vsum_store[2 * kWidth], &vsum_store[3 * kWidth],
                           &vsum_store[4 * kWidth]};
  std::vector<double> scratch(box_rows_scratch(m));
  const BoxSpan span{0, kWidth, nullptr};
  const int batches = (kRows - 2 * m - 2) / kBoxSolveRows;
  for (auto _ : state)
    for (int j = 0; j < batches; ++j) {
      const int y0 = m + 1 + j * kBoxSolveRows;
      const float* add[5 * kBoxSolveRows];
      const float* sub[5 * kBoxSolveRows];
      float* bu[kBoxSolveRows];
      float* bv[kBoxSolveRows];
      for (int i = 0; i < kBoxSolveRows; ++i) {
        for (int p = 0; p < 5; ++p) {
          add[p * kBoxSolveRows + i] = mat[p].row(y0 + i + m);
          sub[p * kBoxSolveRows + i] = mat[p].row(y0 + i - m - 1);
        }
        bu[i] = u.row(y0 + i);
        bv[i] = v.row(y0 + i);
      }
      t->box_rows_f64(vsum, add, sub, kBoxSolveRows, m, 1.0 / 81, bu, bv, kWidth, span, scratch.data());
      benchmark::DoNotOptimize(bv[kBoxSolveRows - 1]);
    }
  // Per row: the added and the subtracted matrix row (5 planes each), the flow (2).
  const int64_t rows = int64_t{batches} * kBoxSolveRows;
  set_counters(state, rows * kWidth * 4 * 12, rows * kWidth);
}

void register_all() {
  for (Isa isa : {Isa::kScalar, Isa::kSse4, Isa::kAvx2, Isa::kAvx512, Isa::kNeon}) {
    if (!isa_available(isa)) continue;
    const std::string s = std::string("/") + isa_name(isa);
    benchmark::RegisterBenchmark(("farneback_rows/poly_vertical" + s).c_str(), BM_PolyVertical, isa);
    benchmark::RegisterBenchmark(("farneback_rows/poly_horizontal" + s).c_str(), BM_PolyHorizontal, isa);
    benchmark::RegisterBenchmark(("farneback_rows/sym_vertical" + s).c_str(), BM_SymVertical, isa);
    benchmark::RegisterBenchmark(("farneback_rows/update_matrices/small" + s).c_str(), BM_UpdateMatrices, isa, 0.9f);
    benchmark::RegisterBenchmark(("farneback_rows/update_matrices/large" + s).c_str(), BM_UpdateMatrices, isa, 6.0f);
    benchmark::RegisterBenchmark(("farneback_rows/box_rows_f64" + s).c_str(), BM_BoxRowsF64, isa);
  }
}

}  // namespace
}  // namespace irtrack

int main(int argc, char** argv) {
  irtrack::register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

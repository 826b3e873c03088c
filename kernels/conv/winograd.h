// Winograd F(2x2, 3x3), F(4x4, 3x3) and F(6x6, 3x3) for 3x3 stride-1 convolutions (NCHW
// float32, groups 1, any padding). The algorithm is written once (winograd_impl.h); the scalar
// reference table and the per-ISA SIMD tables give the same bits. Against direct convolution
// the result differs by rounding: tests/engine/test_winograd.cpp asserts max |diff| <= 1e-5
// (F2) and 2e-4 (F4, F6) times rms(output). The engine uses F(4x4) where bench_kernels
// measured it faster (engine/ops/ops_conv.cpp: winograd_f4_wins — every layer of the bench
// models) and F(2x2), ~10x more accurate, on planes of a few columns. F(6x6) needs 21 % fewer
// products than F(4x4) but, as written, costs more on the input side (8 x 8 patches, 6 phases,
// a 64-point V per block); bench_kernels times it beside F(4x4) on every 3x3 layer
// (`winograd_f6`) and it was not faster on any layer the models have, so the engine never
// chooses it.
#pragma once

#include <cstdint>
#include <vector>

#include "kernels/common/isa.h"
#include "kernels/conv/conv2d_reference.h"

namespace irtrack {

struct WinogradArgs {
  Conv2dShape s;
  const float* x = nullptr;
  const float* u = nullptr;  // winograd_pack_weights for this tile size and table's mr
  const float* bias = nullptr;
  Activation act = Activation::kNone;
  float* y = nullptr;
};

struct WinogradTable {
  const char* isa;
  int mr, lanes;
  // Output tile rows [ty_begin, ty_end) (tile rows of m output rows) of image n.
  void (*rows_f2)(const WinogradArgs& a, int64_t n, int64_t ty_begin, int64_t ty_end, float* scratch);
  void (*rows_f4)(const WinogradArgs& a, int64_t n, int64_t ty_begin, int64_t ty_end, float* scratch);
  void (*rows_f6)(const WinogradArgs& a, int64_t n, int64_t ty_begin, int64_t ty_end, float* scratch);
  // The rows function of F(m x m), m = 2, 4 or 6.
  auto rows_for(int m) const { return m == 6 ? rows_f6 : m == 4 ? rows_f4 : rows_f2; }
};

const WinogradTable& winograd_reference_table();
// The ISA's SIMD table; null where there is none (scalar, SSE4.2 without FMA).
const WinogradTable* winograd_fast_table(Isa isa);

bool winograd_applicable(const Conv2dShape& s);
// U[xi][oc block][ic][mr] = (G g G^T)[xi] per (oc, ic), computed in float64, stored float32.
std::vector<float> winograd_pack_weights(const Conv2dShape& s, const float* w, int m, int mr);
int64_t winograd_scratch_floats(const Conv2dShape& s, int m, int lanes, int mr);
// The share of the lanes winograd_rows computes that hold stored tiles.
double winograd_lane_use(const Conv2dShape& s, int m);
inline int64_t winograd_tile_rows(const Conv2dShape& s, int m) { return (s.oh + m - 1) / m; }

}  // namespace irtrack

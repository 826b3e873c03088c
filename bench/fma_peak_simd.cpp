// The FMA peak loop, compiled once per ISA (IRTRACK_ARCH): 16 independent accumulator chains
// (enough to hide the FMA latency on every core here), all in registers.
#include <xsimd/xsimd.hpp>

#include <cstdint>

#include "kernels/common/simd_convert.h"

namespace irtrack {

// Returns the FLOPs done (2 per lane per FMA); `sink` keeps the chains alive.
double IRTRACK_ISA_FN(fma_peak_run)(int64_t iters, float* sink) {
  using Arch = IRTRACK_ARCH;
  using F = xsimd::batch<float, Arch>;
  F acc[16];
  for (int i = 0; i < 16; ++i) acc[i] = F(static_cast<float>(i) * 1e-3f);
  const F a(0.999999f), b(1e-7f);
  for (int64_t r = 0; r < iters; ++r)
    for (int i = 0; i < 16; ++i) acc[i] = simd::fma_exact<Arch>(acc[i], a, b);
  F s = acc[0];
  for (int i = 1; i < 16; ++i) s = s + acc[i];
  *sink = xsimd::hadd(s);
  return static_cast<double>(iters) * 16 * 2 * static_cast<double>(F::size);
}

}  // namespace irtrack

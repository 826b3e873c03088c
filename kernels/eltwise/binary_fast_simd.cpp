// Float32 binary rows with xsimd, compiled once per ISA (IRTRACK_ARCH); see binary_fast.h.
#include <xsimd/xsimd.hpp>

#include "kernels/common/simd_convert.h"
#include "kernels/eltwise/binary_fast.h"

namespace irtrack {
namespace {

using Arch = IRTRACK_ARCH;
using F = xsimd::batch<float, Arch>;
constexpr int64_t kW = static_cast<int64_t>(F::size);

template <BinaryOp kOp>
inline F apply(const F& x, const F& y) {
  if constexpr (kOp == BinaryOp::kAdd) return x + y;
  if constexpr (kOp == BinaryOp::kSub) return x - y;
  if constexpr (kOp == BinaryOp::kMul) return x * y;
  return simd::div_exact<Arch>(x, y);
}

template <BinaryOp kOp>
inline float apply(float x, float y) {
  if constexpr (kOp == BinaryOp::kAdd) return x + y;
  if constexpr (kOp == BinaryOp::kSub) return x - y;
  if constexpr (kOp == BinaryOp::kMul) return x * y;
  return x / y;
}

// kA / kB: the operand is contiguous (true) or one broadcast value (false).
template <BinaryOp kOp, bool kA, bool kB>
void row(int64_t n, const float* a, const float* b, float* o) {
  if (n <= 0) return;
  const F va(a[0]), vb(b[0]);
  int64_t i = 0;
  for (; i + 2 * kW <= n; i += 2 * kW) {  // two vectors per step: loads of both in flight
    const F x0 = kA ? F::load_unaligned(a + i) : va, x1 = kA ? F::load_unaligned(a + i + kW) : va;
    const F y0 = kB ? F::load_unaligned(b + i) : vb, y1 = kB ? F::load_unaligned(b + i + kW) : vb;
    apply<kOp>(x0, y0).store_unaligned(o + i);
    apply<kOp>(x1, y1).store_unaligned(o + i + kW);
  }
  for (; i + kW <= n; i += kW)
    apply<kOp>(kA ? F::load_unaligned(a + i) : va, kB ? F::load_unaligned(b + i) : vb).store_unaligned(o + i);
  for (; i < n; ++i) o[i] = apply<kOp>(kA ? a[i] : a[0], kB ? b[i] : b[0]);
}

template <BinaryOp kOp>
bool row_of(int64_t n, const float* a, int64_t sa, const float* b, int64_t sb, float* o) {
  if (sa == 1 && sb == 1) row<kOp, true, true>(n, a, b, o);
  else if (sa == 1 && sb == 0) row<kOp, true, false>(n, a, b, o);
  else if (sa == 0 && sb == 1) row<kOp, false, true>(n, a, b, o);
  else return false;
  return true;
}

bool row_f32(BinaryOp op, int64_t n, const float* a, int64_t sa, const float* b, int64_t sb, float* o) {
  switch (op) {
    case BinaryOp::kAdd: return row_of<BinaryOp::kAdd>(n, a, sa, b, sb, o);
    case BinaryOp::kSub: return row_of<BinaryOp::kSub>(n, a, sa, b, sb, o);
    case BinaryOp::kMul: return row_of<BinaryOp::kMul>(n, a, sa, b, sb, o);
    case BinaryOp::kDiv: return row_of<BinaryOp::kDiv>(n, a, sa, b, sb, o);
  }
  return false;
}

}  // namespace

const BinaryFastTable* IRTRACK_ISA_FN(binary_fast_isa_table)() {
  static const BinaryFastTable t{IRTRACK_ISA_NAME, &row_f32};
  return &t;
}

}  // namespace irtrack

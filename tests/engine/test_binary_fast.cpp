// Fast float32 binary ops against binary_reference<float>, bit for bit, on every ISA this
// machine runs: Add, Sub, Mul, Div; both operands contiguous, either one broadcast as a scalar
// per row, and strided patterns (the reference path); row lengths around the vector width;
// NaN, infinities, signed zeros, subnormals and division by zero; guard values after the output.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "kernels/common/isa.h"
#include "kernels/eltwise/binary_fast.h"

namespace irtrack {
namespace {

constexpr float kGuard = 12345.0f;

std::vector<float> values(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-4.0f, 4.0f);
  const float special[] = {0.0f, -0.0f, std::numeric_limits<float>::infinity(),
                           -std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN(),
                           std::numeric_limits<float>::denorm_min(), 1e-39f, 3e38f};
  std::vector<float> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = (i % 7 == 3) ? special[(i / 7) % 8] : u(rng);
  return v;
}

// [rows, n] op b, where b is [rows, n] (b_mode 0), [rows, 1] (1), [1, n] (2) or a is [rows, 1] (3).
void check(const BinaryFastTable& t, BinaryOp op, int64_t rows, int64_t n, int b_mode, uint32_t seed) {
  NdShape out;
  out.rank = 2;
  out.d[0] = rows;
  out.d[1] = n;
  int64_t as[2] = {n, 1}, bs[2] = {n, 1};
  if (b_mode == 1) bs[0] = 1, bs[1] = 0;
  if (b_mode == 2) bs[0] = 0, bs[1] = 1;
  if (b_mode == 3) as[0] = 1, as[1] = 0;
  const auto a = values(static_cast<size_t>(rows * n), seed), b = values(static_cast<size_t>(rows * n), seed + 1);
  std::vector<float> want(static_cast<size_t>(rows * n)), got(want.size() + 16, kGuard);
  binary_reference<float>(op, out, a.data(), as, b.data(), bs, want.data(), 0, rows);
  binary_fast_f32(t, op, out, a.data(), as, b.data(), bs, got.data(), 0, rows);
  ASSERT_EQ(0, std::memcmp(want.data(), got.data(), want.size() * sizeof(float)));
  for (size_t i = want.size(); i < got.size(); ++i) ASSERT_EQ(got[i], kGuard);
  // The formula itself, on one contiguous element.
  if (b_mode == 0 && n > 0) {
    const float x = a[0], y = b[0];
    const float e = op == BinaryOp::kAdd ? x + y : op == BinaryOp::kSub ? x - y : op == BinaryOp::kMul ? x * y : x / y;
    EXPECT_EQ(0, std::memcmp(&e, &got[0], sizeof(float)));
  }
}

TEST(BinaryFast, BitIdenticalToTheReferenceOnEveryIsa) {
  int tested = 0;
  for (Isa isa : available_isas()) {
    const BinaryFastTable* t = binary_fast_table(isa);
    if (!t) continue;
    ++tested;
    uint32_t seed = 1;
    for (BinaryOp op : {BinaryOp::kAdd, BinaryOp::kSub, BinaryOp::kMul, BinaryOp::kDiv})
      for (int64_t n : {1, 3, 7, 8, 15, 16, 17, 31, 32, 33, 48, 63, 64, 65, 100})
        for (int mode = 0; mode < 4; ++mode) {
          SCOPED_TRACE(::testing::Message() << t->isa << " op " << static_cast<int>(op) << " n " << n << " mode " << mode);
          check(*t, op, 3, n, mode, seed++);
          if (HasFatalFailure()) return;
        }
  }
  EXPECT_GT(tested, 0) << "no SIMD ISA available";
}

TEST(BinaryFast, StridedRowsFallBackToTheReference) {
  for (Isa isa : available_isas()) {
    const BinaryFastTable* t = binary_fast_table(isa);
    if (!t) continue;
    float o[4] = {kGuard, kGuard, kGuard, kGuard};
    const float a[8] = {1, 2, 3, 4, 5, 6, 7, 8}, b[4] = {1, 1, 1, 1};
    EXPECT_FALSE(t->row_f32(BinaryOp::kAdd, 4, a, 2, b, 1, o));  // a every other element
    EXPECT_EQ(o[0], kGuard);
    NdShape out;
    out.rank = 1;
    out.d[0] = 4;
    const int64_t as[1] = {2}, bs[1] = {1};
    binary_fast_f32(*t, BinaryOp::kAdd, out, a, as, b, bs, o, 0, 1);
    EXPECT_EQ(o[0], 2.0f);
    EXPECT_EQ(o[3], 8.0f);
  }
}

}  // namespace
}  // namespace irtrack

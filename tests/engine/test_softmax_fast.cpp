// Fast softmax and matmul against their references, bit for bit, on every ISA this machine
// runs: inner strides 1, below, at and above the vector width; axes of 1 to 320; NaN, huge and
// tiny inputs; uneven work splits; misaligned pointers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "kernels/common/isa.h"
#include "kernels/gemm/matmul_reference.h"
#include "kernels/softmax/softmax_fast.h"
#include "kernels/softmax/softmax_reference.h"

namespace irtrack {
namespace {

std::vector<float> random_vec(size_t n, uint32_t seed, float scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(-scale, scale);
  std::vector<float> v(n + 1);  // [0] unused: data starts misaligned at +1
  for (float& x : v) x = d(rng);
  return v;
}

void expect_same_bits(const float* got, const float* want, size_t n, const char* what) {
  for (size_t i = 0; i < n; ++i) {
    uint32_t a, b;
    std::memcpy(&a, got + i, 4);
    std::memcpy(&b, want + i, 4);
    ASSERT_EQ(a, b) << what << " element " << i << ": " << got[i] << " vs " << want[i];
  }
}

std::vector<const SoftmaxFastTable*> tables() {
  std::vector<const SoftmaxFastTable*> t;
  for (Isa isa : available_isas())
    if (const SoftmaxFastTable* f = softmax_fast_table(isa)) t.push_back(f);
  return t;
}

TEST(SoftmaxFast, BitIdenticalToTheReference) {
  const auto ts = tables();
  ASSERT_FALSE(ts.empty());
  for (const SoftmaxFastTable* t : ts) {
    const int64_t w = t->lanes;
    for (int64_t inner : {int64_t(1), int64_t(3), w - 1, w, w + 1, 3 * w + 2})
      for (int64_t axis : {int64_t(1), int64_t(4), int64_t(16), w + 3, int64_t(320)}) {
        if (inner < 1) continue;
        const int64_t outer = 3, n = outer * axis * inner;
        SCOPED_TRACE(::testing::Message() << t->isa << " axis=" << axis << " inner=" << inner);
        auto x = random_vec(static_cast<size_t>(n), static_cast<uint32_t>(axis * 31 + inner), 30.0f);
        x[1] = std::numeric_limits<float>::quiet_NaN();
        x[static_cast<size_t>(n / 2)] = 1e30f;
        x[static_cast<size_t>(n - 1)] = -1e30f;
        std::vector<float> want(static_cast<size_t>(n)), got(static_cast<size_t>(n) + 1);
        softmax_reference(x.data() + 1, want.data(), outer, axis, inner, 0, outer * inner);
        const int64_t items = softmax_fast_items(outer, inner, t->lanes), cut = items / 3;
        t->softmax(x.data() + 1, got.data() + 1, outer, axis, inner, 0, cut);
        t->softmax(x.data() + 1, got.data() + 1, outer, axis, inner, cut, items);
        expect_same_bits(got.data() + 1, want.data(), want.size(), "softmax");
        if (HasFatalFailure()) return;
      }
  }
}

TEST(MatMulFast, BitIdenticalToTheReference) {
  for (const SoftmaxFastTable* t : tables()) {
    const int64_t w = t->lanes;
    for (int64_t n : {int64_t(1), w - 1, w, w + 1, 4 * w, 4 * w + 3, int64_t(320)})
      for (int64_t k : {int64_t(1), int64_t(17), int64_t(64)})
      for (int64_t m : {int64_t(5), int64_t(15)}) {  // 15: blocks of rows, then single rows
        SCOPED_TRACE(::testing::Message() << t->isa << " n=" << n << " k=" << k << " m=" << m);
        const auto a = random_vec(static_cast<size_t>(m * k), 3, 1.0f), b = random_vec(static_cast<size_t>(k * n), 4, 1.0f);
        std::vector<float> want(static_cast<size_t>(m * n)), got(static_cast<size_t>(m * n) + 1);
        matmul_reference(a.data() + 1, b.data() + 1, want.data(), m, k, n, 0, m);
        t->matmul(a.data() + 1, b.data() + 1, got.data() + 1, m, k, n, 0, 2);
        t->matmul(a.data() + 1, b.data() + 1, got.data() + 1, m, k, n, 2, m);
        expect_same_bits(got.data() + 1, want.data(), want.size(), "matmul");
        if (HasFatalFailure()) return;
      }
  }
}

}  // namespace
}  // namespace irtrack

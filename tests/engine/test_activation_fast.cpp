// Standalone Sigmoid and SiLU (activation_fast.h) against activation_reference, bit for bit,
// on every ISA with a table: a dense sweep over and past exp_poly's clamping range, values
// whose x * log2 e lies near a tie, the special values (NaNs also alone among ordinary lanes),
// every length around the vector width at misaligned starts, in place; and a Sigmoid node
// with fast kernels gives the reference kernels' bits. A NaN result only has to be a NaN, as
// in the convolution epilogues' test: its sign is not kept (GCC may turn 1 + -x into 1 - x,
// which flips a NaN's sign, and does so in one inlining context and not in another).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "engine/runtime/session.h"
#include "kernels/common/isa.h"
#include "kernels/eltwise/activation_fast.h"
#include "tests/engine/graph_builder.h"

namespace irtrack {
namespace {

// The first index where `got` differs from `want` (bits; any NaN for a NaN), or n.
size_t first_difference(const float* want, const float* got, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (std::isnan(want[i]) && std::isnan(got[i])) continue;
    if (std::memcmp(want + i, got + i, sizeof(float)) != 0) return i;
  }
  return n;
}

std::vector<float> hard_values() {
  std::vector<float> x;
  for (float v = -110.0f; v <= 110.0f; v += 0.0317f) x.push_back(v);
  for (int k = -130; k <= 130; ++k) {  // x * log2 e = k + 1/2, and the floats around it
    const float t = static_cast<float>((k + 0.5) / 1.4426950408889634);
    x.insert(x.end(), {t, std::nextafter(t, 1e9f), std::nextafter(t, -1e9f), -t});
  }
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  x.insert(x.end(), {0.0f, -0.0f, 1e-30f, -1e-30f, std::numeric_limits<float>::min(),
                     std::numeric_limits<float>::denorm_min(), 87.3f, 88.3f, 88.72f, 88.73f, -87.3f, -87.31f, -88.72f,
                     -88.73f, inf, -inf, nan, std::numeric_limits<float>::max(), -std::numeric_limits<float>::max()});
  const size_t near_zero = static_cast<size_t>(110.0f / 0.0317f);  // NaNs among ordinary lanes
  x[near_zero] = nan;
  x[near_zero + 37] = -nan;
  return x;
}

TEST(ActivationFast, EveryIsaGivesTheReferenceBits) {
  const std::vector<float> x = hard_values();
  int tested = 0;
  for (Isa isa : available_isas()) {
    const ActivationFastTable* t = activation_fast_table(isa);
    if (t == nullptr) continue;
    ++tested;
    for (Activation act : {Activation::kSigmoid, Activation::kSilu}) {
      std::vector<float> want(x.size()), got(x.size() + 1, 12345.0f);
      activation_reference(act, x.data(), want.data(), x.size());
      t->rows(act, x.data(), got.data(), x.size());
      ASSERT_EQ(first_difference(want.data(), got.data(), x.size()), x.size()) << t->isa;
      EXPECT_EQ(got[x.size()], 12345.0f) << t->isa << ": wrote past the end";
      std::vector<float> in_place = x;
      t->rows(act, in_place.data(), in_place.data(), in_place.size());
      ASSERT_EQ(first_difference(want.data(), in_place.data(), x.size()), x.size()) << t->isa << " in place";
      for (size_t offset : {1u, 3u})
        for (size_t n = 0; n <= 70; ++n) {
          std::vector<float> o(n + 1, 12345.0f);
          t->rows(act, x.data() + offset, o.data(), n);
          ASSERT_EQ(first_difference(want.data() + offset, o.data(), n), n) << t->isa << " n " << n;
          ASSERT_EQ(o[n], 12345.0f) << t->isa << " n " << n;
        }
    }
  }
  if (isa_available(Isa::kAvx2) || isa_available(Isa::kNeon)) {
    EXPECT_GT(tested, 0);
  }
}

TEST(ActivationFast, SigmoidNodeGivesTheReferenceKernelsBits) {
  using namespace testing_graph;
  const std::vector<float> x = hard_values();
  const int64_t n = static_cast<int64_t>(x.size());
  std::vector<std::vector<float>> outs;
  for (KernelSet k : {KernelSet::kReference, KernelSet::kFast}) {
    Graph g;
    const int32_t in = input(&g, "x", {1, 1, n});
    const int32_t y = activation(&g, "y");
    node(&g, "Sigmoid", {in}, {y});
    output(&g, y, {1, 1, n});
    Session s;
    SessionOptions o;
    o.kernels = k;
    o.threads = 2;
    ASSERT_TRUE(s.load_graph(std::move(g), o).ok());
    std::memcpy(s.input_data(0), x.data(), x.size() * sizeof(float));
    ASSERT_TRUE(s.run().ok());
    const float* p = static_cast<const float*>(s.output_data(0));
    outs.emplace_back(p, p + n);
  }
  EXPECT_EQ(first_difference(outs[0].data(), outs[1].data(), x.size()), x.size());
  EXPECT_EQ(outs[0][0], 1.0f / (1.0f + std::exp(110.0f)));  // sigmoid(-110): 0
}

}  // namespace
}  // namespace irtrack

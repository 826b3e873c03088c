// The DFL decoding fusion: the kernel against the separate reference kernels it replaces
// (transpose, softmax_reference, conv2d_reference) bit for bit on every ISA (NaN, inf and
// large logits included), which graphs it fuses (only private intermediates, the DFL's perm
// and axis, a Conv without activation), and sessions with fusion give the reference kernels'
// bits at 1 and 2 threads with a smaller arena.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "engine/runtime/dfl_fusion.h"
#include "engine/runtime/session.h"
#include "kernels/common/isa.h"
#include "kernels/conv/conv2d_fast.h"
#include "kernels/conv/conv2d_reference.h"
#include "kernels/softmax/dfl_expectation.h"
#include "kernels/softmax/softmax_reference.h"
#include "tests/engine/graph_builder.h"
#include "tests/engine/random_data.h"

namespace irtrack {
namespace {

using namespace testing_graph;
using testing_data::random_vec;

// The unfused chain with the reference kernels: x [B][S * R][A] transposed to [B][R][S][A],
// softmax over R, 1x1 convolution R -> 1.
std::vector<float> separate_nodes(const std::vector<float>& x, const std::vector<float>& w, const float* bias,
                                  int64_t b, int64_t s, int64_t r, int64_t a) {
  std::vector<float> t(x.size()), p(x.size()), out(static_cast<size_t>(b * s * a));
  for (int64_t i = 0; i < b; ++i)
    for (int64_t j = 0; j < s; ++j)
      for (int64_t k = 0; k < r; ++k)
        for (int64_t q = 0; q < a; ++q)
          t[static_cast<size_t>(((i * r + k) * s + j) * a + q)] = x[static_cast<size_t>(((i * s + j) * r + k) * a + q)];
  softmax_reference(t.data(), p.data(), b, r, s * a, 0, b * s * a);
  Conv2dShape c;
  c.n = b; c.ic = r; c.ih = c.oh = s; c.iw = c.ow = a; c.oc = 1; c.kh = c.kw = 1;
  c.stride_h = c.stride_w = c.dil_h = c.dil_w = 1; c.pad_top = c.pad_left = 0; c.groups = 1;
  conv2d_reference(c, p.data(), w.data(), bias, Activation::kNone, out.data(), 0, b);
  return out;
}

TEST(DflExpectation, SimdAndReferenceEqualTheSeparateNodesOnEveryIsa) {
  uint32_t seed = 7;
  int tested = 0;
  for (Isa isa : available_isas()) {
    const DflTable* t = dfl_table(isa);
    if (isa != Isa::kScalar && !t) continue;
    ++tested;
    for (int64_t r : {16, 5})
      for (int64_t a : {1, 7, 16, 17, 33, 100})
        for (bool with_bias : {false, true}) {
          const int64_t b = 2, s = 4;
          std::vector<float> x = random_vec(static_cast<size_t>(b * s * r * a), seed++, 8.0f);
          const std::vector<float> w = random_vec(static_cast<size_t>(r), seed++);
          const float bias = 0.375f;
          x[0] = std::numeric_limits<float>::quiet_NaN();                  // one bin of anchor 0, side 0
          x[static_cast<size_t>(a * r)] = std::numeric_limits<float>::infinity();  // side 1
          x[static_cast<size_t>(2 * a * r + (a - 1))] = 95.0f;              // a large logit: exp only after - max
          const std::vector<float> want = separate_nodes(x, w, with_bias ? &bias : nullptr, b, s, r, a);
          DflArgs d;
          d.x = x.data();
          d.w = w.data();
          d.bias = with_bias ? &bias : nullptr;
          d.bins = r;
          d.anchors = a;
          std::vector<float> got(want.size() + 16, 12345.0f);
          d.out = got.data();
          if (t) {
            t->rows(d, 0, 3);  // split as threads split rows
            t->rows(d, 3, b * s);
          } else {
            dfl_reference(d, 0, b * s);
          }
          ASSERT_EQ(0, std::memcmp(want.data(), got.data(), want.size() * sizeof(float)))
              << isa_name(isa) << " bins " << r << " anchors " << a << " bias " << with_bias;
          EXPECT_EQ(got[want.size()], 12345.0f);
          // The same rows as a piece of a wider output (rows a + 5 apart): the gaps untouched.
          d.out_stride = a + 5;
          std::vector<float> wide(static_cast<size_t>(b * s * (a + 5)), 12345.0f);
          d.out = wide.data();
          if (t) t->rows(d, 0, b * s);
          else dfl_reference(d, 0, b * s);
          for (int64_t row = 0; row < b * s; ++row) {
            ASSERT_EQ(0, std::memcmp(&want[static_cast<size_t>(row * a)], &wide[static_cast<size_t>(row * (a + 5))],
                                     static_cast<size_t>(a) * sizeof(float)))
                << isa_name(isa) << " strided row " << row;
            for (int64_t q = a; q < a + 5; ++q) ASSERT_EQ(wide[static_cast<size_t>(row * (a + 5) + q)], 12345.0f);
          }
        }
  }
  EXPECT_GT(tested, 1) << "no SIMD ISA available";
}

constexpr int64_t kAnchors = 37;

// x [1, 64, A] -> Reshape [1, 4, 16, A] (bins_first: [1, 16, 4, A]) -> Transpose perm ->
// Softmax(axis) -> Conv 1x1 16 -> 1 (activation act) -> Reshape [1, 4, A], the output.
// `store_softmax` also makes the softmax a graph output.
Graph dfl_graph(std::vector<int64_t> perm, int64_t axis, const std::string& act, bool store_softmax,
                bool bins_first = false) {
  Graph g;
  const int32_t x = input(&g, "x", {1, 64, kAnchors});
  const int32_t r = activation(&g, "r"), t = activation(&g, "t"), s = activation(&g, "s"), c = activation(&g, "c"),
                y = activation(&g, "y");
  const std::vector<int64_t> shape4 = bins_first ? std::vector<int64_t>{1, 16, 4, kAnchors} : std::vector<int64_t>{1, 4, 16, kAnchors};
  node(&g, "Reshape", {x, iconst(&g, "shape4", {4}, shape4)}, {r}, "/dfl/Reshape");
  node(&g, "Transpose", {r}, {t}, "/dfl/Transpose").attributes["perm"] = ints(perm);
  node(&g, "Softmax", {t}, {s}, "/dfl/Softmax").attributes["axis"] = integer(axis);
  std::vector<float> w(16);
  for (int i = 0; i < 16; ++i) w[static_cast<size_t>(i)] = static_cast<float>(i);
  Node& conv = node(&g, "Conv", {s, fconst(&g, "w", {1, 16, 1, 1}, w)}, {c}, "/dfl/conv/Conv");
  if (!act.empty()) conv.attributes["activation"] = text(act);
  node(&g, "Reshape", {c, iconst(&g, "shape3", {3}, {1, 4, kAnchors})}, {y}, "/dfl/Reshape_1");
  output(&g, y, {1, 4, kAnchors});
  if (store_softmax) output(&g, s, {1, 16, 4, kAnchors});
  return g;
}

size_t chains_in(Graph g) {
  Session ref;
  EXPECT_TRUE(ref.load_graph(std::move(g), SessionOptions()).ok());
  KernelOptions fast;
  fast.set = KernelSet::kFast;
  return find_dfl_chains(ref.graph(), fast).size();
}

TEST(DflFusion, FusesOnlyThePrivateDflChain) {
  if (!conv2d_fast_table(active_isa())) GTEST_SKIP() << "no fast 1x1 convolution on this ISA";
  EXPECT_EQ(1u, chains_in(dfl_graph({0, 2, 1, 3}, 1, "", false)));
  EXPECT_EQ(1u, chains_in(dfl_graph({0, 2, 1, 3}, -3, "", false)));     // the same axis
  EXPECT_EQ(0u, chains_in(dfl_graph({0, 2, 1, 3}, 1, "", true)));       // the softmax is also stored
  EXPECT_EQ(0u, chains_in(dfl_graph({0, 2, 1, 3}, 1, "sigmoid", false)));  // not a plain expectation
  EXPECT_EQ(0u, chains_in(dfl_graph({0, 2, 1, 3}, 2, "", false)));      // a softmax over the sides
  EXPECT_EQ(0u, chains_in(dfl_graph({0, 1, 2, 3}, 1, "", false, true)));  // bins already outer: another layout
}

TEST(DflFusion, SessionsKeepTheReferenceBits) {
  std::vector<float> in = random_vec(64 * kAnchors, 61, 6.0f);
  std::vector<float> want;
  size_t ref_arena = 0;
  {
    Session ref;
    ASSERT_TRUE(ref.load_graph(dfl_graph({0, 2, 1, 3}, 1, "", false), SessionOptions()).ok());
    ASSERT_TRUE(ref.set_input(0, DType::kFloat32, {1, 64, kAnchors}, in.data()).ok());
    ASSERT_TRUE(ref.run().ok());
    const auto* p = static_cast<const float*>(ref.output_data(0));
    want.assign(p, p + 4 * kAnchors);
    ref_arena = ref.arena_bytes();
  }
  for (int threads : {1, 2}) {
    Session s;
    SessionOptions o;
    o.kernels = KernelSet::kFast;
    o.threads = threads;
    ASSERT_TRUE(s.load_graph(dfl_graph({0, 2, 1, 3}, 1, "", false), o).ok());
    ASSERT_TRUE(s.set_input(0, DType::kFloat32, {1, 64, kAnchors}, in.data()).ok());
    for (int run = 0; run < 2; ++run) {
      ASSERT_TRUE(s.run().ok());
      ASSERT_EQ(0, std::memcmp(s.output_data(0), want.data(), want.size() * sizeof(float)))
          << threads << " threads, run " << run;
    }
    EXPECT_LT(s.arena_bytes(), ref_arena);  // reshape, transpose and softmax unstored
  }
}

}  // namespace
}  // namespace irtrack

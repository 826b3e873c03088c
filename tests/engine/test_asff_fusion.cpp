// The ASFF weighted-sum fusion: the kernel against its reference and formula on every ISA
// (NaN, inf, signed zeros included), which graphs it fuses (only private slices, products and
// partial sums; a chain cut where a partial sum is also a graph output), and sessions with
// fusion give the reference kernels' bits at 1 and 2 threads with a smaller arena.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "engine/runtime/asff_fusion.h"
#include "engine/runtime/session.h"
#include "kernels/common/isa.h"
#include "kernels/eltwise/weighted_sum.h"
#include "tests/engine/graph_builder.h"
#include "tests/engine/random_data.h"

namespace irtrack {
namespace {

using namespace testing_graph;
using testing_data::random_vec;

TEST(WeightedSum, SimdEqualsTheReferenceAndTheFormulaOnEveryIsa) {
  int tested = 0;
  for (Isa isa : available_isas()) {
    const WeightedSumTable* t = weighted_sum_table(isa);
    if (!t) continue;
    ++tested;
    uint32_t seed = 3;
    for (int terms : {2, 3, 4})
      for (int64_t p : {1, 7, 16, 17, 33, 64, 100}) {
        const int64_t b = 2, c = 3, k = terms + 1;
        std::vector<std::vector<float>> x;
        for (int i = 0; i < terms; ++i) x.push_back(random_vec(static_cast<size_t>(b * c * p), seed++, 3.0f));
        std::vector<float> w = random_vec(static_cast<size_t>(b * k * p), seed++);
        x[0][0] = std::numeric_limits<float>::quiet_NaN();
        x[1][1 % x[1].size()] = std::numeric_limits<float>::infinity();
        w[0] = -0.0f;
        WeightedSumArgs a;
        a.terms = terms;
        for (int i = 0; i < terms; ++i) {
          a.x[i] = x[static_cast<size_t>(i)].data();
          a.channel[i] = (i * 2 + 1) % k;  // not in order, not all used
        }
        a.w = w.data();
        a.k = k;
        a.c = c;
        a.p = p;
        std::vector<float> want(static_cast<size_t>(b * c * p)), got(want.size() + 16, 12345.0f);
        a.out = want.data();
        weighted_sum_reference(a, 0, b * c);
        a.out = got.data();
        t->rows(a, 0, 2);  // split as threads split rows
        t->rows(a, 2, b * c);
        ASSERT_EQ(0, std::memcmp(want.data(), got.data(), want.size() * sizeof(float)))
            << t->isa << " terms " << terms << " p " << p;
        EXPECT_EQ(got[want.size()], 12345.0f);
        // Row 4 (image 1, channel 1), pixel p - 1, by hand.
        const size_t e = static_cast<size_t>(4 * p + p - 1);
        float s = x[0][e] * w[static_cast<size_t>((k + a.channel[0]) * p + p - 1)];
        for (int i = 1; i < terms; ++i) s = s + x[static_cast<size_t>(i)][e] * w[static_cast<size_t>((k + a.channel[i]) * p + p - 1)];
        EXPECT_EQ(0, std::memcmp(&s, &want[e], sizeof(float)));
      }
  }
  EXPECT_GT(tested, 0) << "no SIMD ISA available";
}

// One ASFF over `levels` maps of [1, 5, 7, 19] with weights from a softmax over `wl`. Returns
// the final sum; `*partial` gets the first Add's output.
int32_t asff(Graph* g, const std::string& tag, const std::vector<int32_t>& maps, int32_t wl, int32_t* partial) {
  const int32_t s = activation(g, tag + "softmax");
  node(g, "Softmax", {wl}, {s}, "/" + tag + "Softmax").attributes["axis"] = integer(1);
  std::vector<int32_t> terms;
  for (size_t i = 0; i < maps.size(); ++i) {
    const std::string k = tag + std::to_string(i);
    const int64_t c = static_cast<int64_t>(i);
    const int32_t sl = activation(g, "slice" + k), m = activation(g, "mul" + k);
    node(g, "Slice", {s, iconst(g, "st" + k, {1}, {c}), iconst(g, "en" + k, {1}, {c + 1}), iconst(g, "ax" + k, {1}, {1}),
                      iconst(g, "sp" + k, {1}, {1})},
         {sl}, "/" + tag + "Slice" + std::to_string(i));
    // Operand orders vary: the kernel's bits do not depend on them.
    if (i % 2) node(g, "Mul", {sl, maps[i]}, {m}, "/" + tag + "Mul" + std::to_string(i));
    else node(g, "Mul", {maps[i], sl}, {m}, "/" + tag + "Mul" + std::to_string(i));
    terms.push_back(m);
  }
  int32_t sum = terms[0];
  for (size_t i = 1; i < terms.size(); ++i) {
    const int32_t a = activation(g, tag + "add" + std::to_string(i));
    if (i % 2) node(g, "Add", {sum, terms[i]}, {a}, "/" + tag + "Add" + std::to_string(i));
    else node(g, "Add", {terms[i], sum}, {a}, "/" + tag + "Add" + std::to_string(i));
    if (i == 1) *partial = a;
    sum = a;
  }
  return sum;
}

const std::vector<int64_t> kMap = {1, 5, 7, 19};

int32_t tensor_named(const Graph& g, const std::string& name) {
  for (size_t t = 0; t < g.tensors.size(); ++t)
    if (g.tensors[t].name == name) return static_cast<int32_t>(t);
  return -1;
}

// A: 3 levels, fused whole. B: 2 levels whose first product is also a graph output: not
// fused. C: 3 levels whose first partial sum is a graph output: fused up to it.
Graph asff_graph() {
  Graph g;
  std::vector<int32_t> maps;
  for (int i = 0; i < 3; ++i) maps.push_back(input(&g, "x" + std::to_string(i), kMap));
  const int32_t wl3 = input(&g, "wl3", {1, 3, 7, 19}), wl2 = input(&g, "wl2", {1, 2, 7, 19});
  int32_t partial = -1;
  output(&g, asff(&g, "a", maps, wl3, &partial), kMap);
  output(&g, asff(&g, "b", {maps[1], maps[2]}, wl2, &partial), kMap);
  output(&g, tensor_named(g, "mulb0"), kMap);
  output(&g, asff(&g, "c", maps, wl3, &partial), kMap);
  output(&g, partial, kMap);
  return g;
}

TEST(AsffFusion, FusesPrivateChainsAndKeepsTheBits) {
  std::vector<std::vector<float>> in;
  for (int i = 0; i < 3; ++i) in.push_back(random_vec(5 * 7 * 19, 40 + i, 4.0f));
  in.push_back(random_vec(3 * 7 * 19, 50, 3.0f));
  in.push_back(random_vec(2 * 7 * 19, 51, 3.0f));
  const std::vector<std::vector<int64_t>> shapes = {kMap, kMap, kMap, {1, 3, 7, 19}, {1, 2, 7, 19}};
  const auto feed = [&](Session* s) {
    for (size_t i = 0; i < in.size(); ++i) ASSERT_TRUE(s->set_input(i, DType::kFloat32, shapes[i], in[i].data()).ok());
  };
  std::vector<std::vector<float>> want;
  size_t ref_arena = 0;
  {
    Session ref;
    ASSERT_TRUE(ref.load_graph(asff_graph(), SessionOptions()).ok());
    feed(&ref);
    ASSERT_TRUE(ref.run().ok());
    for (size_t i = 0; i < ref.output_count(); ++i) {
      const auto* p = static_cast<const float*>(ref.output_data(i));
      want.emplace_back(p, p + ref.output_info(i).count());
    }
    ref_arena = ref.arena_bytes();
    const Graph& g0 = ref.graph();  // with inferred shapes
    const std::vector<FusedWeightedSum> sums = find_weighted_sums(g0);
    ASSERT_EQ(2u, sums.size());
    EXPECT_EQ("/aAdd2", g0.nodes[static_cast<size_t>(sums[0].run_at)].name);
    EXPECT_EQ(3u, sums[0].x.size());
    EXPECT_EQ((std::vector<int64_t>{0, 1, 2}), sums[0].channel);
    EXPECT_EQ(7u, sums[0].silent.size());  // 3 slices, 3 products, the first Add
    EXPECT_EQ("/cAdd1", g0.nodes[static_cast<size_t>(sums[1].run_at)].name);  // cut at the stored partial sum
    EXPECT_EQ(2u, sums[1].x.size());
  }
  for (int threads : {1, 2}) {
    Session s;
    SessionOptions o;
    o.kernels = KernelSet::kFast;
    o.threads = threads;
    ASSERT_TRUE(s.load_graph(asff_graph(), o).ok());
    feed(&s);
    for (int run = 0; run < 2; ++run) {
      ASSERT_TRUE(s.run().ok());
      for (size_t i = 0; i < want.size(); ++i)
        ASSERT_EQ(0, std::memcmp(s.output_data(i), want[i].data(), want[i].size() * sizeof(float)))
            << "output " << i << " at " << threads << " threads, run " << run;
    }
    EXPECT_LT(s.arena_bytes(), ref_arena);  // slices, products and partial sums unstored
  }
}

TEST(AsffFusion, LeavesOtherSoftmaxesAlone) {
  const auto groups = [](int64_t axis) {
    Graph g;
    const int32_t x = input(&g, "x", kMap), wl = input(&g, "wl", {1, 2, 7, 19});
    const int32_t s = activation(&g, "s"), s0 = activation(&g, "s0"), s1 = activation(&g, "s1");
    const int32_t m0 = activation(&g, "m0"), m1 = activation(&g, "m1"), a = activation(&g, "a");
    node(&g, "Softmax", {wl}, {s}, "/Softmax").attributes["axis"] = integer(axis);
    for (int64_t i = 0; i < 2; ++i)
      node(&g, "Slice", {s, iconst(&g, "st" + std::to_string(i), {1}, {i}), iconst(&g, "en" + std::to_string(i), {1}, {i + 1}),
                         iconst(&g, "ax" + std::to_string(i), {1}, {1})},
           {i ? s1 : s0});
    node(&g, "Mul", {x, s0}, {m0});
    node(&g, "Mul", {x, s1}, {m1});
    node(&g, "Add", {m0, m1}, {a});
    output(&g, a, kMap);
    Session ref;
    EXPECT_TRUE(ref.load_graph(std::move(g), SessionOptions()).ok());
    return find_weighted_sums(ref.graph()).size();
  };
  EXPECT_EQ(1u, groups(1));   // over the levels: an ASFF
  EXPECT_EQ(1u, groups(-3));  // the same axis
  EXPECT_EQ(0u, groups(-1));  // over W: something else
}

}  // namespace
}  // namespace irtrack

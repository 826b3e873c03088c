// The arena plan: tensors whose lifetimes overlap never share bytes; disjoint ones do.
#include <gtest/gtest.h>

#include "engine/runtime/memory_plan.h"
#include "tests/engine/graph_builder.h"

namespace irtrack {
namespace {

using namespace testing_graph;

// x -> Sigmoid -> t1 -> Sigmoid -> t2 -> Sigmoid -> t3 -> Sigmoid -> y, all [1, 16] float32.
Graph chain() {
  Graph g;
  int32_t prev = input(&g, "x", {1, 16});
  for (int i = 1; i <= 3; ++i) {
    const int32_t t = activation(&g, "t" + std::to_string(i));
    g.tensors[static_cast<size_t>(t)].shape = {1, 16};
    node(&g, "Sigmoid", {prev}, {t});
    prev = t;
  }
  const int32_t y = activation(&g, "y");
  g.tensors[static_cast<size_t>(y)].shape = {1, 16};
  node(&g, "Sigmoid", {prev}, {y});
  output(&g, y, {1, 16});
  return g;
}

TEST(MemoryPlan, ChainSharesDisjointLifetimes) {
  const Graph g = chain();
  const MemoryPlan p = plan_memory(g, true);
  // Each tensor is 64 bytes. Steps: x [-1, end], t1 [0, 1], t2 [1, 2], t3 [2, 3], y [3, end]:
  // t1 and t3 share, t2 and y share — 3 blocks, not 5.
  EXPECT_EQ(p.unshared_bytes, 5u * 64);
  EXPECT_EQ(p.arena_bytes, 3u * 64);
  EXPECT_EQ(p.offset[1], p.offset[3]);  // t1 and t3
  EXPECT_EQ(p.offset[2], p.offset[4]);  // t2 and y
  EXPECT_NE(p.offset[0], p.offset[1]);
  const MemoryPlan u = plan_memory(g, false);
  EXPECT_EQ(u.arena_bytes, u.unshared_bytes);
  for (size_t i = 0; i < g.tensors.size(); ++i)
    for (size_t j = 0; j < i; ++j) EXPECT_NE(u.offset[i], u.offset[j]);
}

TEST(MemoryPlan, OverlappingLifetimesNeverShareOnABranchyGraph) {
  // A diamond with a long skip: x -> a -> b -> c ; d = a + c ; y = d + x.
  Graph g;
  const int32_t x = input(&g, "x", {1, 1000});
  auto act = [&](const char* n, int64_t w) {
    const int32_t t = activation(&g, n);
    g.tensors[static_cast<size_t>(t)].shape = {1, w};
    return t;
  };
  const int32_t a = act("a", 1000), b = act("b", 1000), c = act("c", 1000), d = act("d", 1000), y = act("y", 1000);
  node(&g, "Sigmoid", {x}, {a});
  node(&g, "Sigmoid", {a}, {b});
  node(&g, "Sigmoid", {b}, {c});
  node(&g, "Add", {a, c}, {d});
  node(&g, "Add", {d, x}, {y});
  output(&g, y, {1, 1000});
  const MemoryPlan p = plan_memory(g, true);
  // a lives [0, 3]: it overlaps b, c and d, so it shares with none of them.
  const size_t bytes = 4000;
  auto overlap = [&](int32_t i, int32_t j) {
    const int64_t oi = p.offset[static_cast<size_t>(i)], oj = p.offset[static_cast<size_t>(j)];
    return oi < oj + static_cast<int64_t>(bytes) && oj < oi + static_cast<int64_t>(bytes);
  };
  EXPECT_FALSE(overlap(a, b));
  EXPECT_FALSE(overlap(a, c));
  EXPECT_FALSE(overlap(a, d));
  EXPECT_FALSE(overlap(x, y));
  EXPECT_FALSE(overlap(c, d));
  EXPECT_TRUE(overlap(b, d) || overlap(b, y) || overlap(c, y));  // something is reused
  EXPECT_LT(p.arena_bytes, p.unshared_bytes);
  for (int64_t o : p.offset)
    if (o >= 0) {
      EXPECT_EQ(o % static_cast<int64_t>(kArenaAlignment), 0);
    }
}

}  // namespace
}  // namespace irtrack

// The arena plan: tensors whose lifetimes overlap never share bytes; disjoint ones do; an
// in-place op's output takes over the input that dies at it, never a graph input's bytes.
#include <gtest/gtest.h>

#include <cstdint>

#include "engine/runtime/memory_plan.h"
#include "tests/engine/graph_builder.h"

namespace irtrack {
namespace {

using namespace testing_graph;

// x -> op -> t1 -> op -> t2 -> op -> t3 -> op -> y, all [1, 16] float32.
Graph chain(const char* op) {
  Graph g;
  int32_t prev = input(&g, "x", {1, 16});
  for (int i = 1; i <= 3; ++i) {
    const int32_t t = activation(&g, "t" + std::to_string(i));
    g.tensors[static_cast<size_t>(t)].shape = {1, 16};
    node(&g, op, {prev}, {t});
    prev = t;
  }
  const int32_t y = activation(&g, "y");
  g.tensors[static_cast<size_t>(y)].shape = {1, 16};
  node(&g, op, {prev}, {y});
  output(&g, y, {1, 16});
  return g;
}

TEST(MemoryPlan, ChainSharesDisjointLifetimes) {
  const Graph g = chain("Softmax");  // not an in-place op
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
  // a lives [0, 3]: it overlaps b and c, so it shares with neither; the Adds and the second
  // Sigmoid are in place (c takes b's bytes, d a's, y d's), x is a graph input and kept.
  const size_t bytes = 4000;
  auto overlap = [&](int32_t i, int32_t j) {
    const int64_t oi = p.offset[static_cast<size_t>(i)], oj = p.offset[static_cast<size_t>(j)];
    return oi < oj + static_cast<int64_t>(bytes) && oj < oi + static_cast<int64_t>(bytes);
  };
  EXPECT_FALSE(overlap(a, b));
  EXPECT_FALSE(overlap(a, c));
  EXPECT_FALSE(overlap(x, y));
  EXPECT_FALSE(overlap(c, d));
  EXPECT_FALSE(overlap(x, a));
  EXPECT_EQ(p.offset[static_cast<size_t>(b)], p.offset[static_cast<size_t>(c)]);
  EXPECT_EQ(p.offset[static_cast<size_t>(a)], p.offset[static_cast<size_t>(d)]);
  EXPECT_EQ(p.offset[static_cast<size_t>(d)], p.offset[static_cast<size_t>(y)]);
  EXPECT_EQ(3, p.in_place);
  const size_t block = 4032;  // 4000 rounded up to the 64-byte alignment
  EXPECT_EQ(3u * block, p.arena_bytes);  // x, {a, d, y}, {b, c}
  EXPECT_EQ(3u * block, p.live_peak_bytes);
  for (int64_t o : p.offset)
    if (o >= 0) {
      EXPECT_EQ(o % static_cast<int64_t>(kArenaAlignment), 0);
    }
}

TEST(MemoryPlan, InPlaceChainIsOneBlockButNeverTakesTheGraphInput) {
  const Graph g = chain("Sigmoid");
  const MemoryPlan p = plan_memory(g, true);
  // t1 = sigmoid(x) cannot overwrite x (the next run reads it again); t2, t3 and y each take
  // over the tensor that dies at their node: two 64-byte blocks.
  EXPECT_EQ(3, p.in_place);
  EXPECT_EQ(2u * 64, p.arena_bytes);
  EXPECT_NE(p.offset[0], p.offset[1]);
  EXPECT_EQ(p.offset[1], p.offset[2]);
  EXPECT_EQ(p.offset[2], p.offset[3]);
  EXPECT_EQ(p.offset[3], p.offset[4]);
  // Without sharing (--dump-all) nothing is in place.
  const MemoryPlan u = plan_memory(g, false);
  EXPECT_EQ(0, u.in_place);
  EXPECT_EQ(u.arena_bytes, u.unshared_bytes);
}

TEST(MemoryPlan, InPlaceOnlyOverAFullShapeInputThatDiesThere) {
  Graph g;
  const int32_t x = input(&g, "x", {4, 16});
  auto act = [&](const char* n, std::vector<int64_t> shape) {
    const int32_t t = activation(&g, n);
    g.tensors[static_cast<size_t>(t)].shape = std::move(shape);
    return t;
  };
  const int32_t r = act("row", {1, 16}), a = act("a", {4, 16}), b = act("b", {4, 16}), c = act("c", {4, 16});
  const int32_t y = act("y", {4, 16});
  // (The planner reads the shapes as given; no shape inference runs here.)
  node(&g, "Softmax", {x}, {a});  // 0
  node(&g, "Slice", {x}, {r});    // 1: a [1, 16] row
  node(&g, "Add", {r, a}, {b});   // 2: in place over a (input 1), not over the broadcast row
  node(&g, "Mul", {b, b}, {c});   // 3: b is read again at node 4, so c cannot take it...
  node(&g, "Add", {c, b}, {y});   // 4: both die here: y takes input 0's (c's) bytes
  output(&g, y, {4, 16});
  const MemoryPlan p = plan_memory(g, true);
  auto off = [&](int32_t t) { return p.offset[static_cast<size_t>(t)]; };
  EXPECT_EQ(off(a), off(b));
  EXPECT_NE(off(b), off(c));
  EXPECT_EQ(off(c), off(y));
  EXPECT_NE(off(r), off(b));
  EXPECT_EQ(2, p.in_place);
}

// Builds tensors with given shapes (the planner reads them; no inference runs here).
struct PlanGraph {
  Graph g;
  int32_t t(const char* name, std::vector<int64_t> shape) {
    const int32_t id = activation(&g, name);
    g.tensors[static_cast<size_t>(id)].shape = std::move(shape);
    return id;
  }
};

// Slice(x, starts, ends, axes[, steps]) with constant index inputs.
Node& slice(PlanGraph* p, int32_t x, int32_t y, std::vector<int64_t> starts, std::vector<int64_t> ends,
            std::vector<int64_t> axes, std::vector<int64_t> steps = {}) {
  const std::string k = std::to_string(p->g.tensors.size());
  const auto n = static_cast<int64_t>(starts.size());
  std::vector<int32_t> in{x, iconst(&p->g, "s" + k, {n}, starts), iconst(&p->g, "e" + k, {n}, ends),
                          iconst(&p->g, "a" + k, {n}, axes)};
  if (!steps.empty()) in.push_back(iconst(&p->g, "p" + k, {n}, steps));
  return node(&p->g, "Slice", in, {y});
}

// The C3k2 pattern: y = cv1(x); a, b = the halves of y (one Split, or two Slices as some
// exports write it); m = f(b); out = Concat(a, b, m); z = g(out). Every piece lands inside
// one block.
void expect_halves_and_concat_are_views(bool slices) {
  PlanGraph p;
  const int32_t x = input(&p.g, "x", {1, 4, 8});
  const int32_t y = p.t("y", {1, 4, 8}), a = p.t("a", {1, 2, 8}), b = p.t("b", {1, 2, 8}), m = p.t("m", {1, 2, 8});
  const int32_t out = p.t("out", {1, 6, 8}), z = p.t("z", {1, 6, 8});
  node(&p.g, "Softmax", {x}, {y});
  if (slices) {
    slice(&p, y, a, {0}, {2}, {1});
    slice(&p, y, b, {2}, {INT64_MAX}, {-2});  // clamped end, negative axis
  } else {
    node(&p.g, "Split", {y}, {a, b}).attributes["axis"] = integer(1);
  }
  node(&p.g, "Softmax", {b}, {m});
  node(&p.g, "Concat", {a, b, m}, {out}).attributes["axis"] = integer(1);
  node(&p.g, "Softmax", {out}, {z});
  output(&p.g, z, {1, 6, 8});
  const MemoryPlan plan = plan_memory(p.g, true);
  auto off = [&](int32_t id) { return plan.offset[static_cast<size_t>(id)]; };
  // 2 x 8 floats = 64 bytes per piece: y = out[0, 128), a = y[0, 64), b = y[64, 128), m = out[128, 192).
  EXPECT_EQ(off(y), off(out));
  EXPECT_EQ(off(a), off(out));
  EXPECT_EQ(off(b), off(out) + 64);
  EXPECT_EQ(off(m), off(out) + 128);
  EXPECT_EQ(5, plan.views);  // a, b (Split or Slices) and the three Concat inputs
  // x and z overlap the group's lifetime ends, so they live outside its 192 bytes.
  EXPECT_TRUE(off(x) >= off(out) + 192 || off(x) + 64 * 2 <= off(out));
  EXPECT_TRUE(off(z) >= off(out) + 192 || off(z) + 192 <= off(out));
  // No views without sharing.
  EXPECT_EQ(0, plan_memory(p.g, false).views);
}

TEST(MemoryPlan, SplitAndConcatPiecesAreViewsOfOneBlock) { expect_halves_and_concat_are_views(false); }

TEST(MemoryPlan, ContiguousSlicesAreViewsOfTheirInput) { expect_halves_and_concat_are_views(true); }

TEST(MemoryPlan, SlicesThatAreNotOneRangeKeepTheirOwnBytes) {
  struct Case {
    const char* what;
    std::vector<int64_t> in_shape, out_shape, starts, ends, axes, steps;
  };
  const Case cases[] = {
      {"batch 2, cut on axis 1", {2, 4, 8}, {2, 2, 8}, {0}, {2}, {1}, {}},
      {"cut on the last axis", {1, 4, 8}, {1, 4, 4}, {2}, {6}, {2}, {}},
      {"step 2", {1, 4, 8}, {1, 2, 8}, {0}, {4}, {1}, {2}},
      {"reversed", {1, 4, 8}, {1, 4, 8}, {-1}, {INT64_MIN}, {1}, {-1}},
      {"empty", {1, 4, 8}, {1, 0, 8}, {3}, {1}, {1}, {}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    PlanGraph p;
    const int32_t x = input(&p.g, "x", c.in_shape);
    const int32_t y = p.t("y", c.in_shape), s = p.t("s", c.out_shape), z = p.t("z", c.out_shape);
    node(&p.g, "Softmax", {x}, {y});
    slice(&p, y, s, c.starts, c.ends, c.axes, c.steps);
    node(&p.g, "Softmax", {s}, {z});
    output(&p.g, z, c.out_shape);
    EXPECT_EQ(0, plan_memory(p.g, true).views);
  }
  {
    // One row of a batch-2 tensor, the rest whole: a single range at an offset.
    PlanGraph p;
    const int32_t x = input(&p.g, "x", {2, 4, 8});
    const int32_t y = p.t("y", {2, 4, 8}), s = p.t("s", {1, 4, 8}), z = p.t("z", {1, 4, 8});
    node(&p.g, "Softmax", {x}, {y});
    slice(&p, y, s, {1}, {2}, {0});
    node(&p.g, "Softmax", {s}, {z});
    output(&p.g, z, {1, 4, 8});
    const MemoryPlan plan = plan_memory(p.g, true);
    EXPECT_EQ(1, plan.views);
    EXPECT_EQ(plan.offset[static_cast<size_t>(y)] + 4 * 8 * 4, plan.offset[static_cast<size_t>(s)]);
  }
}

TEST(MemoryPlan, ConcatStaysACopyWhenPiecesCannotBeViews) {
  {
    // Batch 2: the pieces of axis 1 are not contiguous in the output.
    PlanGraph p;
    const int32_t x = input(&p.g, "x", {2, 2, 4});
    const int32_t a = p.t("a", {2, 2, 4}), b = p.t("b", {2, 2, 4}), out = p.t("out", {2, 4, 4});
    node(&p.g, "Softmax", {x}, {a});
    node(&p.g, "Softmax", {x}, {b});
    node(&p.g, "Concat", {a, b}, {out}).attributes["axis"] = integer(1);
    output(&p.g, out, {2, 4, 4});
    EXPECT_EQ(0, plan_memory(p.g, true).views);
  }
  {
    // A graph input as a piece: it is written by set_input, not by a node.
    PlanGraph p;
    const int32_t x = input(&p.g, "x", {1, 2, 4});
    const int32_t a = p.t("a", {1, 2, 4}), out = p.t("out", {1, 4, 4});
    node(&p.g, "Softmax", {x}, {a});
    node(&p.g, "Concat", {x, a}, {out}).attributes["axis"] = integer(1);
    output(&p.g, out, {1, 4, 4});
    EXPECT_EQ(0, plan_memory(p.g, true).views);
  }
  {
    // y is split in two, but only its first half goes into the Concat, next to m: placing y
    // there would overlap m's slice, so the Concat copies (the Split views stay).
    PlanGraph p;
    const int32_t x = input(&p.g, "x", {1, 4, 4});
    const int32_t y = p.t("y", {1, 4, 4}), a = p.t("a", {1, 2, 4}), b = p.t("b", {1, 2, 4}), m = p.t("m", {1, 2, 4});
    const int32_t out = p.t("out", {1, 4, 4}), z = p.t("z", {1, 2, 4});
    node(&p.g, "Softmax", {x}, {y});
    node(&p.g, "Split", {y}, {a, b}).attributes["axis"] = integer(1);
    node(&p.g, "Softmax", {b}, {m});
    node(&p.g, "Softmax", {b}, {z});
    node(&p.g, "Concat", {a, m}, {out}).attributes["axis"] = integer(1);
    output(&p.g, out, {1, 4, 4});
    output(&p.g, z, {1, 2, 4});
    const MemoryPlan plan = plan_memory(p.g, true);
    EXPECT_EQ(2, plan.views);
    EXPECT_NE(plan.offset[static_cast<size_t>(y)], plan.offset[static_cast<size_t>(out)]);
  }
}

TEST(MemoryPlan, InPlaceNeverWritesIntoAViewThatIsStillRead) {
  // a is a piece of out (a view); it dies at the Sigmoid, but out lives on: s must not take
  // a's bytes.
  PlanGraph p;
  const int32_t x = input(&p.g, "x", {1, 2, 4});
  const int32_t a = p.t("a", {1, 2, 4}), b = p.t("b", {1, 2, 4}), out = p.t("out", {1, 4, 4}), s = p.t("s", {1, 2, 4});
  const int32_t z = p.t("z", {1, 4, 4});
  node(&p.g, "Softmax", {x}, {a});
  node(&p.g, "Softmax", {x}, {b});
  node(&p.g, "Concat", {a, b}, {out}).attributes["axis"] = integer(1);
  node(&p.g, "Sigmoid", {a}, {s});
  node(&p.g, "Softmax", {out}, {z});
  output(&p.g, s, {1, 2, 4});
  output(&p.g, z, {1, 4, 4});
  const MemoryPlan plan = plan_memory(p.g, true);
  EXPECT_EQ(2, plan.views);
  EXPECT_EQ(0, plan.in_place);
  const int64_t so = plan.offset[static_cast<size_t>(s)], oo = plan.offset[static_cast<size_t>(out)];
  EXPECT_TRUE(so >= oo + 64 || so + 32 <= oo);
}

TEST(MemoryPlan, InPlaceOverAConcatOutputOnlyOnceItsPiecesAreDead) {
  // out = Concat(a, b) holds a and b as views; r = Reshape(out) may take out's bytes when a
  // and b are dead by then, but not when b is still read at the Reshape's node or later.
  for (bool b_read_later : {false, true}) {
    PlanGraph p;
    const int32_t x = input(&p.g, "x", {1, 2, 4});
    const int32_t a = p.t("a", {1, 2, 4}), b = p.t("b", {1, 2, 4}), out = p.t("out", {1, 4, 4});
    const int32_t r = p.t("r", {4, 4}), z = p.t("z", {1, 2, 4});
    node(&p.g, "Softmax", {x}, {a});
    node(&p.g, "Softmax", {x}, {b});
    node(&p.g, "Concat", {a, b}, {out}).attributes["axis"] = integer(1);
    node(&p.g, "Reshape", {out}, {r});
    node(&p.g, "Softmax", {b_read_later ? b : x}, {z});
    output(&p.g, r, {4, 4});
    output(&p.g, z, {1, 2, 4});
    const MemoryPlan plan = plan_memory(p.g, true);
    SCOPED_TRACE(b_read_later ? "b read after the Reshape" : "a and b dead");
    EXPECT_EQ(2, plan.views);
    EXPECT_EQ(b_read_later ? 0 : 1, plan.in_place);
    EXPECT_EQ(!b_read_later, plan.offset[static_cast<size_t>(r)] == plan.offset[static_cast<size_t>(out)]);
  }
}

}  // namespace
}  // namespace irtrack

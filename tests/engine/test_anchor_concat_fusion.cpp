// The head's anchor concatenation fused into the DFL chain: which graphs it takes (the boxes
// read only by a DFL chain, private level Concats and Reshapes), the chain then reading the
// levels' box maps with the anchor Concat and the boxes never stored, and sessions with the
// fusion giving the reference kernels' bits at 1 and 2 threads.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "engine/runtime/anchor_concat_fusion.h"
#include "engine/runtime/dfl_fusion.h"
#include "engine/runtime/session.h"
#include "kernels/conv/conv2d_fast.h"
#include "tests/engine/graph_builder.h"
#include "tests/engine/random_data.h"

namespace irtrack {
namespace {

using namespace testing_graph;
using testing_data::random_vec;

constexpr int64_t kAnchors = 8 * 10 + 4 * 5;  // the two levels' H * W

struct HeadOptions {
  bool boxes_also_output = false;       // the Split's boxes are a graph output too
  bool level_concat_also_output = false;  // level 0's Concat output is a graph output too
};

// x [1, 4, 8, 10] -> level 0: 1x1 Convs to a box map [1, 64, 8, 10] and a class map
// [1, 1, 8, 10]; level 1 the same after a 2x2 max pool ([.., 4, 5]). Per level Concat along
// the channels and Reshape to [1, 65, H * W]; Concat along the anchors; Split into boxes
// [1, 64, A] and classes [1, 1, A]; boxes through the DFL chain (Reshape [1, 4, 16, A],
// Transpose, Softmax over the bins, 1x1 Conv 16 -> 1, Reshape [1, 4, A]), classes through a
// Sigmoid. Outputs: the decoded distances and the class scores.
Graph head_graph(const HeadOptions& opt) {
  Graph g;
  const int32_t x = input(&g, "x", {1, 4, 8, 10});
  const int32_t pooled = activation(&g, "pooled");
  Node& pool = node(&g, "MaxPool", {x}, {pooled}, "/pool");
  pool.attributes["kernel_shape"] = ints({2, 2});
  pool.attributes["strides"] = ints({2, 2});
  std::vector<int32_t> levels;
  int32_t level0_joined = -1;
  for (int l = 0; l < 2; ++l) {
    const std::string s = std::to_string(l);
    const int32_t in = l == 0 ? x : pooled;
    const int32_t box = activation(&g, "box" + s), cls = activation(&g, "cls" + s), joined = activation(&g, "joined" + s),
                  flat = activation(&g, "flat" + s);
    node(&g, "Conv", {in, fconst(&g, "wb" + s, {64, 4, 1, 1}, random_vec(64 * 4, 10 + l)),
                      fconst(&g, "bb" + s, {64}, random_vec(64, 20 + l))},
         {box}, "/box" + s);
    node(&g, "Conv", {in, fconst(&g, "wc" + s, {1, 4, 1, 1}, random_vec(4, 30 + l))}, {cls}, "/cls" + s);
    node(&g, "Concat", {box, cls}, {joined}, "/concat" + s).attributes["axis"] = integer(1);
    const int64_t hw = l == 0 ? 80 : 20;
    node(&g, "Reshape", {joined, iconst(&g, "shape" + s, {3}, {1, 65, hw})}, {flat}, "/reshape" + s);
    levels.push_back(flat);
    if (l == 0) level0_joined = joined;
  }
  const int32_t all = activation(&g, "all"), boxes = activation(&g, "boxes"), classes = activation(&g, "classes");
  node(&g, "Concat", levels, {all}, "/anchors").attributes["axis"] = integer(2);
  node(&g, "Split", {all, iconst(&g, "parts", {2}, {64, 1})}, {boxes, classes}, "/split").attributes["axis"] = integer(1);
  const int32_t r = activation(&g, "r"), t = activation(&g, "t"), p = activation(&g, "p"), c = activation(&g, "c"),
                dist = activation(&g, "dist"), score = activation(&g, "score");
  node(&g, "Reshape", {boxes, iconst(&g, "shape4", {4}, {1, 4, 16, kAnchors})}, {r}, "/dfl/Reshape");
  node(&g, "Transpose", {r}, {t}, "/dfl/Transpose").attributes["perm"] = ints({0, 2, 1, 3});
  node(&g, "Softmax", {t}, {p}, "/dfl/Softmax").attributes["axis"] = integer(1);
  std::vector<float> bins(16);
  for (int i = 0; i < 16; ++i) bins[static_cast<size_t>(i)] = static_cast<float>(i);
  node(&g, "Conv", {p, fconst(&g, "wdfl", {1, 16, 1, 1}, bins)}, {c}, "/dfl/conv/Conv");
  node(&g, "Reshape", {c, iconst(&g, "shape3", {3}, {1, 4, kAnchors})}, {dist}, "/dfl/Reshape_1");
  node(&g, "Sigmoid", {classes}, {score}, "/sigmoid");
  output(&g, dist, {1, 4, kAnchors});
  output(&g, score, {1, 1, kAnchors});
  if (opt.boxes_also_output) output(&g, boxes, {1, 64, kAnchors});
  if (opt.level_concat_also_output) output(&g, level0_joined, {1, 65, 8, 10});
  return g;
}

// The patterns found in `g` after shape inference, and how many pieces their chain reads.
std::vector<size_t> found_in(Graph g) {
  Session ref;
  EXPECT_TRUE(ref.load_graph(std::move(g), SessionOptions()).ok());
  KernelOptions fast;
  fast.set = KernelSet::kFast;
  std::vector<FusedDfl> dfl = find_dfl_chains(ref.graph(), fast);
  std::vector<size_t> pieces;
  for (const FusedAnchorConcat& f : find_anchor_concats(ref.graph(), &dfl)) pieces.push_back(dfl[f.dfl].pieces.size());
  return pieces;
}

TEST(AnchorConcatFusion, FusesOnlyWhenTheBoxesAndLevelsArePrivate) {
  if (!conv2d_fast_table(active_isa())) GTEST_SKIP() << "no fast 1x1 convolution on this ISA";
  EXPECT_EQ(std::vector<size_t>{2}, found_in(head_graph({})));
  HeadOptions boxes_out;
  boxes_out.boxes_also_output = true;  // the boxes must be stored (the DFL chain still fuses)
  EXPECT_TRUE(found_in(head_graph(boxes_out)).empty());
  HeadOptions level_out;
  level_out.level_concat_also_output = true;  // a level's Concat must be stored
  EXPECT_TRUE(found_in(head_graph(level_out)).empty());
}

TEST(AnchorConcatFusion, SessionsKeepTheReferenceBitsWithoutStoringTheConcat) {
  const std::vector<float> in = random_vec(4 * 8 * 10, 71, 3.0f);
  std::vector<float> want_dist, want_score;
  {
    Session ref;
    ASSERT_TRUE(ref.load_graph(head_graph({}), SessionOptions()).ok());
    ASSERT_TRUE(ref.set_input(0, DType::kFloat32, {1, 4, 8, 10}, in.data()).ok());
    ASSERT_TRUE(ref.run().ok());
    const auto* d = static_cast<const float*>(ref.output_data(0));
    const auto* s = static_cast<const float*>(ref.output_data(1));
    want_dist.assign(d, d + 4 * kAnchors);
    want_score.assign(s, s + kAnchors);
  }
  for (int threads : {1, 2}) {
    Session s;
    SessionOptions o;
    o.kernels = KernelSet::kFast;
    o.threads = threads;
    ASSERT_TRUE(s.load_graph(head_graph({}), o).ok());
    // The anchor Concat's output and the boxes get no bytes (where the fast 1x1, and so the
    // DFL fusion, exists).
    const Graph& g = s.graph();
    const bool fused = conv2d_fast_table(active_isa()) != nullptr;
    for (size_t t = 0; t < g.tensors.size(); ++t) {
      if (fused && (g.tensors[t].name == "all" || g.tensors[t].name == "boxes")) {
        EXPECT_EQ(s.memory_plan().offset[t], -1) << g.tensors[t].name;
      }
    }
    ASSERT_TRUE(s.set_input(0, DType::kFloat32, {1, 4, 8, 10}, in.data()).ok());
    for (int run = 0; run < 2; ++run) {
      ASSERT_TRUE(s.run().ok());
      ASSERT_EQ(0, std::memcmp(s.output_data(0), want_dist.data(), want_dist.size() * sizeof(float)))
          << threads << " threads, run " << run;
      ASSERT_EQ(0, std::memcmp(s.output_data(1), want_score.data(), want_score.size() * sizeof(float)))
          << threads << " threads, run " << run;
    }
  }
}

}  // namespace
}  // namespace irtrack

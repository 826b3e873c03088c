// node_graph: each node of a small model, run alone on the inputs a full run gave it, makes
// the full run's bits for that node; constants are the node graph's own; bad indices are
// errors.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "engine/graph/node_graph.h"
#include "engine/runtime/session.h"
#include "tests/engine/graph_builder.h"
#include "tests/engine/random_data.h"

namespace irtrack {
namespace {

using namespace testing_graph;

// x - c (the order of the inputs matters), a 3x3 max pooling, a softmax over channels.
Graph three_nodes() {
  Graph g;
  const int32_t x = input(&g, "x", {1, 4, 6, 8});
  const int32_t c = fconst(&g, "c", {1, 4, 1, 1}, {0.5f, -1.25f, 2.0f, 0.0f});
  const int32_t a = activation(&g, "a"), b = activation(&g, "b"), y = activation(&g, "y");
  node(&g, "Sub", {x, c}, {a}, "/sub");
  Node& pool = node(&g, "MaxPool", {a}, {b}, "/pool");
  pool.attributes["kernel_shape"] = ints({3, 3});
  pool.attributes["pads"] = ints({1, 1, 1, 1});
  node(&g, "Softmax", {b}, {y}, "/softmax").attributes["axis"] = integer(1);
  output(&g, y, {1, 4, 6, 8});
  return g;
}

std::vector<uint8_t> bytes_of(const void* p, size_t n) {
  const uint8_t* b = static_cast<const uint8_t*>(p);
  return std::vector<uint8_t>(b, b + n);
}

TEST(NodeGraph, EachNodeAloneGivesTheFullRunsBits) {
  struct Replay {
    Graph g;
    std::vector<std::vector<uint8_t>> inputs;
    std::vector<uint8_t> want;
  };
  std::vector<Replay> replays;
  {  // the full run's session and graph end here: the node graphs must not need them
    Session full;
    SessionOptions o;
    o.kernels = KernelSet::kFast;
    o.keep_intermediates = true;
    ASSERT_TRUE(full.load_graph(three_nodes(), o).ok());
    const std::vector<float> x = testing_data::random_vec(4 * 6 * 8, 7, 3.0f);
    std::memcpy(full.input_data(0), x.data(), x.size() * sizeof(float));
    ASSERT_TRUE(full.run().ok());
    const Graph& g = full.graph();
    for (size_t k = 0; k < g.nodes.size(); ++k) {
      Replay r;
      const Status st = node_graph(g, k, &r.g);
      ASSERT_TRUE(st.ok()) << st.message();
      ASSERT_EQ(r.g.nodes.size(), 1u);
      EXPECT_EQ(r.g.nodes[0].op, g.nodes[k].op);
      for (int32_t t : g.nodes[k].inputs) {
        const TensorInfo& ti = g.tensors[static_cast<size_t>(t)];
        if (ti.kind == TensorKind::kConstant) continue;
        r.inputs.push_back(bytes_of(full.tensor_bytes(t), static_cast<size_t>(ti.count()) * sizeof(float)));
      }
      const int32_t o_id = g.nodes[k].outputs[0];
      r.want = bytes_of(full.tensor_bytes(o_id), static_cast<size_t>(g.tensors[static_cast<size_t>(o_id)].count()) * sizeof(float));
      replays.push_back(std::move(r));
    }
  }
  ASSERT_EQ(replays.size(), 3u);
  EXPECT_EQ(replays[0].g.inputs.size(), 1u);  // x; c is a constant of the node graph
  EXPECT_EQ(replays[0].g.tensors.size(), 3u);
  for (size_t k = 0; k < replays.size(); ++k) {
    Replay& r = replays[k];
    Session s;
    SessionOptions o;
    o.kernels = KernelSet::kFast;
    const Status st = s.load_graph(std::move(r.g), o);
    ASSERT_TRUE(st.ok()) << "node " << k << ": " << st.message();
    ASSERT_EQ(s.input_count(), r.inputs.size());
    for (size_t i = 0; i < r.inputs.size(); ++i) std::memcpy(s.input_data(i), r.inputs[i].data(), r.inputs[i].size());
    ASSERT_TRUE(s.run().ok());
    ASSERT_EQ(s.output_count(), 1u);
    EXPECT_EQ(0, std::memcmp(s.output_data(0), r.want.data(), r.want.size())) << "node " << k;
  }
}

TEST(NodeGraph, BadIndexIsAnError) {
  Session full;
  ASSERT_TRUE(full.load_graph(three_nodes(), SessionOptions()).ok());
  Graph out;
  const Status st = node_graph(full.graph(), 3, &out);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("out of range"), std::string::npos) << st.message();
}

}  // namespace
}  // namespace irtrack

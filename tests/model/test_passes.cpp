// Converter rewrites: BatchNorm folding into Conv and SiLU fusion, with the cases they must
// leave alone.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "engine/graph/passes.h"

namespace irtrack {
namespace {

int32_t add_const(Graph* g, const std::string& name, std::vector<int64_t> shape, const std::vector<float>& v) {
  TensorInfo t;
  t.name = name;
  t.kind = TensorKind::kConstant;
  t.shape = std::move(shape);
  t.owned.resize(v.size() * 4);
  std::memcpy(t.owned.data(), v.data(), t.owned.size());
  t.data = t.owned.data();
  t.bytes = t.owned.size();
  return g->add_tensor(std::move(t));
}

int32_t add_act(Graph* g, const std::string& name, TensorKind kind = TensorKind::kActivation) {
  TensorInfo t;
  t.name = name;
  t.kind = kind;
  return g->add_tensor(std::move(t));
}

float f(const Graph& g, int32_t id, int i) {
  float v;
  std::memcpy(&v, g.tensors[static_cast<size_t>(id)].data + 4 * i, 4);
  return v;
}

// x -> Conv(W[2,1,1,1], b) -> BN -> y
Graph conv_bn(bool with_bias, bool conv_output_also_used) {
  Graph g;
  const int32_t x = add_act(&g, "x", TensorKind::kInput);
  const int32_t w = add_const(&g, "w", {2, 1, 1, 1}, {2.0f, -1.0f});
  const int32_t b = add_const(&g, "b", {2}, {0.5f, 1.0f});
  const int32_t c = add_act(&g, "c"), y = add_act(&g, "y", TensorKind::kOutput);
  const int32_t gamma = add_const(&g, "gamma", {2}, {1.5f, 0.5f}), beta = add_const(&g, "beta", {2}, {0.1f, -0.2f});
  const int32_t mean = add_const(&g, "mean", {2}, {0.25f, -0.75f}), var = add_const(&g, "var", {2}, {4.0f, 0.25f});
  g.nodes.push_back({"Conv", "conv", with_bias ? std::vector<int32_t>{x, w, b} : std::vector<int32_t>{x, w}, {c}, {}});
  Attribute eps;
  eps.kind = Attribute::kFloat;
  eps.f = 0.0;
  g.nodes.push_back({"BatchNormalization", "bn", {c, gamma, beta, mean, var}, {y}, {{"epsilon", eps}}});
  g.inputs = {x};
  g.outputs = {y};
  if (conv_output_also_used) g.outputs.push_back(c);
  return g;
}

TEST(Passes, FoldsBatchNormIntoTheConv) {
  for (bool with_bias : {true, false}) {
    Graph g = conv_bn(with_bias, false);
    int n = 0;
    ASSERT_TRUE(fold_batchnorm(&g, &n).ok());
    EXPECT_EQ(n, 1);
    ASSERT_EQ(g.nodes.size(), 1u);
    const Node& conv = g.nodes[0];
    EXPECT_EQ(conv.op, "Conv");
    EXPECT_EQ(conv.outputs[0], g.outputs[0]);
    // s = gamma / sqrt(var): 0.75 and 1.0 -> W' = (1.5, -1.0); b' = (b - mean) * s + beta.
    EXPECT_EQ(f(g, conv.inputs[1], 0), 1.5f);
    EXPECT_EQ(f(g, conv.inputs[1], 1), -1.0f);
    const float b0 = with_bias ? 0.5f : 0.0f, b1 = with_bias ? 1.0f : 0.0f;
    EXPECT_FLOAT_EQ(f(g, conv.inputs[2], 0), static_cast<float>((b0 - 0.25) * 0.75 + 0.1));
    EXPECT_FLOAT_EQ(f(g, conv.inputs[2], 1), static_cast<float>((b1 + 0.75) * 1.0 - 0.2));
    // The original weights are untouched (they could be shared).
    EXPECT_EQ(f(g, 1, 0), 2.0f);
  }
}

TEST(Passes, LeavesBatchNormWhenTheConvOutputIsUsedElsewhere) {
  Graph g = conv_bn(true, true);
  int n = 0;
  ASSERT_TRUE(fold_batchnorm(&g, &n).ok());
  EXPECT_EQ(n, 0);
  EXPECT_EQ(g.nodes.size(), 2u);
}

TEST(Passes, FusesMulOfSigmoidIntoSiLU) {
  for (int order = 0; order < 2; ++order) {
    Graph g;
    const int32_t x = add_act(&g, "x", TensorKind::kInput), s = add_act(&g, "s"), y = add_act(&g, "y", TensorKind::kOutput);
    g.nodes.push_back({"Sigmoid", "sig", {x}, {s}, {}});
    g.nodes.push_back({"Mul", "mul", order ? std::vector<int32_t>{s, x} : std::vector<int32_t>{x, s}, {y}, {}});
    g.inputs = {x};
    g.outputs = {y};
    int n = 0;
    ASSERT_TRUE(fuse_silu(&g, &n).ok());
    EXPECT_EQ(n, 1);
    ASSERT_EQ(g.nodes.size(), 1u);
    EXPECT_EQ(g.nodes[0].op, "SiLU");
    EXPECT_EQ(g.nodes[0].inputs, (std::vector<int32_t>{x}));
    EXPECT_EQ(g.nodes[0].outputs, (std::vector<int32_t>{y}));
  }
}

TEST(Passes, LeavesSigmoidsThatAreUsedElsewhereOrOfOtherInputs) {
  Graph g;
  const int32_t x = add_act(&g, "x", TensorKind::kInput), z = add_act(&g, "z", TensorKind::kInput);
  const int32_t s = add_act(&g, "s"), y = add_act(&g, "y", TensorKind::kOutput), y2 = add_act(&g, "y2", TensorKind::kOutput);
  g.nodes.push_back({"Sigmoid", "sig", {x}, {s}, {}});
  g.nodes.push_back({"Mul", "mul", {z, s}, {y}, {}});   // sigmoid of another tensor: not SiLU
  g.nodes.push_back({"Mul", "mul2", {x, s}, {y2}, {}}); // SiLU shape, but s has two readers
  g.inputs = {x, z};
  g.outputs = {y, y2};
  int n = 0;
  ASSERT_TRUE(fuse_silu(&g, &n).ok());
  EXPECT_EQ(n, 0);
  EXPECT_EQ(g.nodes.size(), 3u);
}

}  // namespace
}  // namespace irtrack

// ONNX import on small committed models (tests/fixtures/onnx/make_onnx_fixtures.py).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "engine/model/model_file.h"
#include "tools/converter/onnx_import.h"

namespace irtrack {
namespace {

std::string fixture(const char* name) { return std::string(IRTRACK_SOURCE_DIR) + "/tests/fixtures/onnx/" + name; }

const TensorInfo* find(const Graph& g, const std::string& name) {
  for (const auto& t : g.tensors)
    if (t.name == name) return &t;
  return nullptr;
}

TEST(OnnxImport, MapsTensorsNodesAttributesAndMetadata) {
  Graph g;
  const Status st = import_onnx_file(fixture("conv_silu.onnx"), &g);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(g.inputs.size(), 1u);
  const TensorInfo& in = g.tensors[static_cast<size_t>(g.inputs[0])];
  EXPECT_EQ(in.name, "images");
  EXPECT_EQ(in.shape, (std::vector<int64_t>{1, 3, 8, 8}));
  EXPECT_EQ(in.kind, TensorKind::kInput);
  const TensorInfo* w = find(g, "conv.weight");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->kind, TensorKind::kConstant);
  ASSERT_EQ(w->bytes, 54u * 4);
  for (int i = 0; i < 54; ++i) {
    float v;
    std::memcpy(&v, w->data + 4 * i, 4);
    ASSERT_EQ(v, static_cast<float>(i) * 0.01f - 0.2f) << i;  // numpy computed it in float32
  }
  // The Constant node became a scalar constant, not a node.
  const TensorInfo* two = find(g, "two");
  ASSERT_NE(two, nullptr);
  EXPECT_EQ(two->kind, TensorKind::kConstant);
  EXPECT_TRUE(two->shape.empty());
  float v2;
  std::memcpy(&v2, two->data, 4);
  EXPECT_EQ(v2, 2.0f);
  ASSERT_EQ(g.nodes.size(), 4u);
  EXPECT_EQ(g.nodes[0].op, "Conv");
  EXPECT_EQ(g.nodes[0].name, "/conv/Conv");
  EXPECT_EQ(g.nodes[0].attributes.at("pads").ints, (std::vector<int64_t>{1, 1, 1, 1}));
  EXPECT_EQ(g.nodes[0].attributes.at("kernel_shape").ints, (std::vector<int64_t>{3, 3}));
  EXPECT_EQ(g.nodes[2].op, "Mul");
  EXPECT_EQ(g.nodes[2].inputs[0], g.nodes[0].outputs[0]);  // x * sigmoid(x) reads the conv output
  ASSERT_EQ(g.outputs.size(), 1u);
  EXPECT_EQ(g.tensors[static_cast<size_t>(g.outputs[0])].kind, TensorKind::kOutput);
  EXPECT_EQ(g.metadata.at("stride"), "4");
  EXPECT_EQ(g.metadata.at("onnx.opset"), "13");
  // Through the model file and back, unchanged.
  std::string img;
  ASSERT_TRUE(serialize_model(g, &img).ok());
  ModelFile m;
  ASSERT_TRUE(m.open_bytes(reinterpret_cast<const uint8_t*>(img.data()), img.size(), "m").ok());
  EXPECT_EQ(m.graph().nodes.size(), 4u);
  EXPECT_EQ(0, std::memcmp(find(m.graph(), "conv.weight")->data, w->data, w->bytes));
}

void expect_error(const std::string& path, const std::string& fragment) {
  Graph g;
  const Status st = import_onnx_file(path, &g);
  ASSERT_FALSE(st.ok()) << path;
  EXPECT_NE(st.message().find(fragment), std::string::npos) << st.message();
}

TEST(OnnxImport, RejectsWhatTheEngineCannotRun) {
  expect_error(fixture("unsupported.onnx"), "unsupported op 'Einsum' in node '/weird/Einsum'");
  expect_error(fixture("dynamic.onnx"), "dynamic dimension 'batch'");
  expect_error(std::string(IRTRACK_SOURCE_DIR) + "/README.md", "not an ONNX model");
  expect_error("/nonexistent.onnx", "cannot open");
  EXPECT_TRUE(onnx_op_supported("Resize"));
  EXPECT_FALSE(onnx_op_supported("LSTM"));
}

}  // namespace
}  // namespace irtrack

// The conversion pipeline on committed ONNX files: Shape/Gather/Cast(double) chains fold to
// constants, the remaining ops run and match NumPy; bad graphs are errors naming the node.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>

#include "engine/formats/npy.h"
#include "engine/runtime/session.h"
#include "tools/converter/convert_pipeline.h"

namespace irtrack {
namespace {

std::string fixture(const char* name) { return std::string(IRTRACK_SOURCE_DIR) + "/tests/fixtures/onnx/" + name; }

TEST(ConvertPipeline, ShapeChainFoldsAndTheRestMatchesNumPy) {
  Graph g;
  ConvertReport r;
  Status st = convert_onnx_file(fixture("shape_chain.onnx"), &g, &r);
  ASSERT_TRUE(st.ok()) << st.message();
  // Shape, Gather, Cast, Mul (float64), Cast, Unsqueeze, Concat: folded; the Reshape target is
  // now a constant [1, 4, 3, -1].
  EXPECT_EQ(r.folded_constants, 7);
  std::multiset<std::string> ops;
  for (const Node& n : g.nodes) ops.insert(n.op);
  EXPECT_EQ(ops, (std::multiset<std::string>{"Reshape", "Transpose", "Softmax", "Split", "Slice", "MaxPool", "Resize",
                                             "Sigmoid", "Concat"}));
  for (const TensorInfo& t : g.tensors)
    if (t.kind != TensorKind::kConstant) {
      EXPECT_EQ(t.dtype, DType::kFloat32) << t.name;
    }
  NpyArray x, want;
  ASSERT_TRUE(read_npy(fixture("shape_chain_input.npy"), &x).ok());
  ASSERT_TRUE(read_npy(fixture("shape_chain_output.npy"), &want).ok());
  Session s;
  st = s.load_graph(std::move(g), SessionOptions());
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_TRUE(s.set_input(0, DType::kFloat32, x.shape, x.data.data()).ok());
  ASSERT_TRUE(s.run().ok());
  ASSERT_EQ(s.output_info(0).shape, want.shape);
  const float* y = static_cast<const float*>(s.output_data(0));
  const float* w = reinterpret_cast<const float*>(want.data.data());
  for (size_t i = 0; i < want.count(); ++i) EXPECT_NEAR(y[i], w[i], 1e-6) << i;
}

TEST(ConvertPipeline, ConvSiluFusesIntoOneConv) {
  Graph g;
  ConvertReport r;
  ASSERT_TRUE(convert_onnx_file(fixture("conv_silu.onnx"), &g, &r).ok());
  EXPECT_EQ(r.fused_silus, 1);
  EXPECT_EQ(r.fused_activations, 1);
  ASSERT_EQ(g.nodes.size(), 2u);
  EXPECT_EQ(g.nodes[0].op, "Conv");
  EXPECT_EQ(g.nodes[0].attributes.at("activation").s, "silu");
  EXPECT_EQ(g.nodes[1].op, "Mul");
}

TEST(ConvertPipeline, ErrorsNameTheProblem) {
  Graph g;
  Status st = convert_onnx_file(fixture("unsupported.onnx"), &g, nullptr);
  EXPECT_NE(st.message().find("unsupported op 'Einsum' in node '/weird/Einsum'"), std::string::npos) << st.message();
  st = convert_onnx_file(fixture("dynamic.onnx"), &g, nullptr);
  EXPECT_NE(st.message().find("dynamic dimension 'batch'"), std::string::npos) << st.message();
  st = convert_onnx_file(fixture("missing.onnx"), &g, nullptr);
  EXPECT_FALSE(st.ok());
}

}  // namespace
}  // namespace irtrack

namespace irtrack {
namespace {

TEST(ConvertPipeline, MetadataNeededToRunIsCompleted) {
  Graph g;
  ASSERT_TRUE(convert_onnx_file(fixture("conv_silu.onnx"), &g, nullptr).ok());
  // conv_silu.onnx carries ultralytics-style keys only (imgsz, names, stride).
  EXPECT_EQ(g.metadata.at("irtrack.input_size"), "8x8");
  EXPECT_EQ(g.metadata.at("irtrack.strides"), "4");
  EXPECT_EQ(g.metadata.at("irtrack.names"), "{0: 'drone'}");
  EXPECT_EQ(g.metadata.at("irtrack.std"), "255,255,255");
  Graph h;
  ASSERT_TRUE(convert_onnx_file(std::string(IRTRACK_SOURCE_DIR) + "/tests/fixtures/models/yolo11t-p2345-v11/model.onnx", &h, nullptr).ok());
  EXPECT_EQ(h.metadata.at("irtrack.strides"), "4,8,16,32");  // as the exporter wrote it
  EXPECT_EQ(h.metadata.at("irtrack.input_size"), "160x128");
  EXPECT_EQ(h.metadata.at("irtrack.config"), "yolo11t-p2345-v11");
}

}  // namespace
}  // namespace irtrack

// Model file round trip and every kind of damaged file.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <random>

#include "engine/formats/json_file.h"
#include "engine/model/model_file.h"

namespace irtrack {
namespace {

// A small conv-like graph: input -> Conv(weights, bias) -> Sigmoid -> output.
Graph sample_graph(std::vector<float>* weights, std::vector<float>* bias) {
  Graph g;
  weights->resize(2 * 3 * 3 * 3);
  for (size_t i = 0; i < weights->size(); ++i) (*weights)[i] = 0.01f * static_cast<float>(i) - 0.2f;
  *bias = {0.5f, -0.25f};
  TensorInfo in{"images", DType::kFloat32, TensorKind::kInput, {1, 3, 8, 8}, {}, nullptr, 0};
  TensorInfo w{"model.0.conv.weight", DType::kFloat32, TensorKind::kConstant, {2, 3, 3, 3}, {}, nullptr, 0};
  w.data = reinterpret_cast<const uint8_t*>(weights->data());
  w.bytes = weights->size() * 4;
  TensorInfo b{"model.0.conv.bias", DType::kFloat32, TensorKind::kConstant, {2}, {}, nullptr, 0};
  b.data = reinterpret_cast<const uint8_t*>(bias->data());
  b.bytes = 8;
  TensorInfo mid{"conv_out", DType::kFloat32, TensorKind::kActivation, {1, 2, 8, 8}, {}, nullptr, 0};
  TensorInfo out{"output0", DType::kFloat32, TensorKind::kOutput, {1, 2, 8, 8}, {}, nullptr, 0};
  const int32_t ti = g.add_tensor(in), tw = g.add_tensor(w), tb = g.add_tensor(b), tm = g.add_tensor(mid),
                to = g.add_tensor(out);
  Node conv{"Conv", "/model.0/conv/Conv", {ti, tw, tb}, {tm}, {}};
  Attribute pads;
  pads.kind = Attribute::kInts;
  pads.ints = {1, 1, 1, 1};
  conv.attributes["pads"] = pads;
  Attribute group;
  group.kind = Attribute::kInt;
  group.i = 1;
  conv.attributes["group"] = group;
  Attribute alpha;
  alpha.kind = Attribute::kFloat;
  alpha.f = 0.125;
  Attribute mode;
  mode.kind = Attribute::kString;
  mode.s = "half_pixel";
  Attribute scales;
  scales.kind = Attribute::kFloats;
  scales.floats = {1.0, 2.0};
  Node act{"Sigmoid", "/model.0/act/Sigmoid", {tm, -1}, {to}, {{"alpha", alpha}, {"mode", mode}, {"scales", scales}}};
  g.nodes = {conv, act};
  g.inputs = {ti};
  g.outputs = {to};
  g.metadata = {{"imgsz", "512,640"}, {"names", "{0: 'drone'}"}, {"stride", "4,8,16,32"}};
  return g;
}

std::string tmp_path(const char* name) {
  return (std::filesystem::temp_directory_path() / (std::string("irtrack_model_") + name)).string();
}

TEST(ModelFile, RoundTripKeepsEverythingAndAlignsConstants) {
  std::vector<float> w, b;
  const Graph g = sample_graph(&w, &b);
  const std::string p = tmp_path("rt.irm");
  ASSERT_TRUE(write_model_file(g, p).ok());
  ModelFile m;
  const Status st = m.open(p);
  ASSERT_TRUE(st.ok()) << st.message();
  const Graph& r = m.graph();
  ASSERT_EQ(r.tensors.size(), 5u);
  EXPECT_EQ(r.tensors[1].name, "model.0.conv.weight");
  EXPECT_EQ(r.tensors[1].shape, (std::vector<int64_t>{2, 3, 3, 3}));
  ASSERT_EQ(r.tensors[1].bytes, w.size() * 4);
  EXPECT_EQ(0, std::memcmp(r.tensors[1].data, w.data(), r.tensors[1].bytes));
  EXPECT_EQ(0, std::memcmp(r.tensors[2].data, b.data(), 8));
  for (int i : {1, 2}) EXPECT_EQ(reinterpret_cast<uintptr_t>(r.tensors[i].data) % kModelAlignment, 0u) << i;
  EXPECT_EQ(r.tensors[0].kind, TensorKind::kInput);
  EXPECT_EQ(r.tensors[0].data, nullptr);
  ASSERT_EQ(r.nodes.size(), 2u);
  EXPECT_EQ(r.nodes[0].op, "Conv");
  EXPECT_EQ(r.nodes[0].attributes.at("pads").ints, (std::vector<int64_t>{1, 1, 1, 1}));
  EXPECT_EQ(r.nodes[0].attributes.at("group").i, 1);
  EXPECT_EQ(r.nodes[1].inputs, (std::vector<int32_t>{3, -1}));
  EXPECT_EQ(r.nodes[1].attributes.at("alpha").f, 0.125);
  EXPECT_EQ(r.nodes[1].attributes.at("mode").s, "half_pixel");
  EXPECT_EQ(r.nodes[1].attributes.at("scales").floats, (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(r.inputs, (std::vector<int32_t>{0}));
  EXPECT_EQ(r.outputs, (std::vector<int32_t>{4}));
  EXPECT_EQ(r.metadata.at("stride"), "4,8,16,32");
  std::filesystem::remove(p);
}

std::string image_of_sample() {
  std::vector<float> w, b;
  const Graph g = sample_graph(&w, &b);
  std::string img;
  EXPECT_TRUE(serialize_model(g, &img).ok());
  return img;
}

Status open_image(const std::string& img) {
  ModelFile m;
  return m.open_bytes(reinterpret_cast<const uint8_t*>(img.data()), img.size(), "m.irm");
}

void expect_error(const std::string& img, const std::string& fragment) {
  const Status st = open_image(img);
  ASSERT_FALSE(st.ok()) << fragment;
  EXPECT_NE(st.message().find(fragment), std::string::npos) << st.message();
}

// Re-seals a damaged image so it passes the checksum and reaches the parser.
std::string reseal(std::string img) {
  const uint64_t c = fnv1a64(reinterpret_cast<const uint8_t*>(img.data()) + 64, img.size() - 64);
  std::memcpy(&img[24], &c, 8);
  return img;
}

TEST(ModelFile, DamagedFilesAreClearErrors) {
  const std::string good = image_of_sample();
  ASSERT_TRUE(open_image(good).ok());
  expect_error(good.substr(0, 10), "truncated model file");
  expect_error(good.substr(0, good.size() - 1), "header says");
  std::string bad = good;
  bad[0] = 'X';
  expect_error(bad, "bad magic");
  bad = good;
  bad[8] = 2;  // version 2
  expect_error(bad, "model format version 2, this build reads version 1");
  // Every single-bit flip after the header is caught by the checksum.
  std::mt19937 rng(9);
  for (int trial = 0; trial < 200; ++trial) {
    bad = good;
    const size_t at = 64 + rng() % (good.size() - 64);
    bad[at] = static_cast<char>(bad[at] ^ (1 << (rng() % 8)));
    expect_error(bad, "checksum mismatch");
  }
  // Damage that passes the checksum is caught by the parser's bounds checks.
  bad = good;
  const uint32_t huge = 0xFFFFFFF0u;
  std::memcpy(&bad[64], &huge, 4);  // tensor count
  expect_error(reseal(bad), "malformed graph section");
  bad = good;
  bad[64 + 4 + 4 + 6] = 99;  // first tensor's dtype ("images" is 6 bytes)
  expect_error(reseal(bad), "tensor header");
  const uint64_t wrong_data = 7;
  bad = good;
  std::memcpy(&bad[56], &wrong_data, 8);  // data bytes
  expect_error(reseal(bad), "inconsistent section table");
  ModelFile m;
  EXPECT_FALSE(m.open("/nonexistent/model.irm").ok());
}

TEST(ModelFile, CountsLargerThanTheBytesLeftAreErrorsNotAllocations) {
  // An empty graph: after the header come the tensor count (0), the node count, the input,
  // output and metadata counts. A node count of 2^24 - 1 (under the format's cap) would ask
  // for ~2 GB of nodes before the first read failed — what fuzzing found.
  std::string img;
  ASSERT_TRUE(serialize_model(Graph(), &img).ok());
  ASSERT_TRUE(open_image(img).ok());
  const uint32_t huge = 0x00FFFFFFu;
  std::string bad = img;
  std::memcpy(&bad[68], &huge, 4);
  expect_error(reseal(bad), "node count");
  bad = img;
  std::memcpy(&bad[72], &huge, 4);
  expect_error(reseal(bad), "graph inputs");
}

TEST(ModelFile, RejectsConstantsWhoseBytesDoNotMatchTheShape) {
  std::vector<float> w, b;
  Graph g = sample_graph(&w, &b);
  g.tensors[2].bytes = 4;
  std::string img;
  const Status st = serialize_model(g, &img);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("model.0.conv.bias"), std::string::npos);
}

}  // namespace
}  // namespace irtrack

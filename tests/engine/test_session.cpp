// The Session API on hand-built graphs: results, errors on bad graphs and bad inputs (each a
// message naming the problem), determinism across runs and thread counts, and model files
// that are corrupt.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "engine/graph/shape_inference.h"
#include "engine/model/model_file.h"
#include "engine/ops/conv_layers.h"
#include "kernels/conv/conv2d_fast.h"
#include "kernels/conv/winograd.h"
#include "engine/runtime/conv_fusion.h"
#include "engine/runtime/residual_fusion.h"
#include "engine/runtime/session.h"
#include "tests/engine/graph_builder.h"
#include "tests/engine/random_data.h"

namespace irtrack {
namespace {

using namespace testing_graph;

using testing_data::random_vec;

// images [1, 4, 12, 10] -> Conv 3x3 (SiLU) -> Conv 3x3 stride 2 depthwise -> Add bias row -> y
Graph conv_graph() {
  Graph g;
  const int32_t x = input(&g, "images", {1, 4, 12, 10});
  const int32_t w1 = fconst(&g, "w1", {8, 4, 3, 3}, random_vec(8 * 4 * 9, 1));
  const int32_t b1 = fconst(&g, "b1", {8}, random_vec(8, 2));
  const int32_t w2 = fconst(&g, "w2", {8, 1, 3, 3}, random_vec(8 * 9, 3));
  const int32_t row = fconst(&g, "row", {5}, random_vec(5, 4));
  const int32_t c1 = activation(&g, "c1"), c2 = activation(&g, "c2"), y = activation(&g, "y");
  Node& n1 = node(&g, "Conv", {x, w1, b1}, {c1}, "/conv1");
  n1.attributes["pads"] = ints({1, 1, 1, 1});
  n1.attributes["activation"] = text("silu");
  Node& n2 = node(&g, "Conv", {c1, w2}, {c2}, "/dw");
  n2.attributes["pads"] = ints({1, 1, 1, 1});
  n2.attributes["strides"] = ints({2, 2});
  n2.attributes["group"] = integer(8);
  node(&g, "Add", {c2, row}, {y}, "/add");
  output(&g, y, {1, 8, 6, 5});
  return g;
}

std::vector<float> run(Graph g, int threads, const std::vector<float>& x, Session* keep = nullptr) {
  Session local;
  Session& s = keep ? *keep : local;
  SessionOptions o;
  o.threads = threads;
  Status st = s.load_graph(std::move(g), o);
  EXPECT_TRUE(st.ok()) << st.message();
  if (!st.ok()) return {};
  st = s.set_input(0, DType::kFloat32, {1, 4, 12, 10}, x.data());
  EXPECT_TRUE(st.ok()) << st.message();
  EXPECT_TRUE(s.run().ok());
  const TensorInfo& t = s.output_info(0);
  std::vector<float> y(static_cast<size_t>(t.count()));
  std::memcpy(y.data(), s.output_data(0), y.size() * 4);
  return y;
}

// The profile at several threads: per node, each thread's busy time lies within the node's
// wall time, the workers did some of the work, and the outputs keep their bits.
TEST(Session, ProfileSplitsEachNodesTimeByThread) {
  const auto x = random_vec(4 * 12 * 10, 9);
  const std::vector<float> want = run(conv_graph(), 1, x);
  Session s;
  SessionOptions o;
  o.threads = 3;
  ASSERT_TRUE(s.load_graph(conv_graph(), o).ok());
  ASSERT_TRUE(s.set_input(0, DType::kFloat32, {1, 4, 12, 10}, x.data()).ok());
  s.set_profiling(true);
  for (int r = 0; r < 3; ++r) ASSERT_TRUE(s.run().ok());
  ASSERT_EQ(0, std::memcmp(s.output_data(0), want.data(), want.size() * 4));
  ASSERT_EQ(s.threads(), 3);
  double workers = 0;
  for (size_t k = 0; k < s.graph().nodes.size(); ++k)
    for (int t = 0; t < 3; ++t) {
      const double busy = s.node_thread_ms(k)[t];
      EXPECT_GE(busy, 0.0);
      EXPECT_LE(busy, s.node_ms()[k] + 1e-6) << "node " << k << " thread " << t;
      if (t > 0) workers += busy;
    }
  EXPECT_GT(workers, 0.0);
  s.reset_profile();
  for (size_t k = 0; k < s.graph().nodes.size(); ++k) EXPECT_EQ(s.node_thread_ms(k)[1], 0.0);
}

TEST(Session, RunsAConvGraphAndIsBitIdenticalAcrossThreadsAndRuns) {
  const auto x = random_vec(4 * 12 * 10, 9);
  Session s;
  const std::vector<float> y1 = run(conv_graph(), 1, x, &s);
  ASSERT_EQ(y1.size(), 8u * 6 * 5);
  EXPECT_EQ(s.output_info(0).shape, (std::vector<int64_t>{1, 8, 6, 5}));
  // Spot-check one output against the formula: SiLU conv then depthwise conv then + row.
  {
    Graph g = conv_graph();
    auto f = [&](int32_t id, size_t i) {
      float v;
      std::memcpy(&v, g.tensors[static_cast<size_t>(id)].data + 4 * i, 4);
      return static_cast<double>(v);
    };
    auto c1 = [&](int64_t oc, int64_t r, int64_t q) {
      double acc = f(2, static_cast<size_t>(oc));
      for (int64_t ic = 0; ic < 4; ++ic)
        for (int64_t u = 0; u < 3; ++u)
          for (int64_t v = 0; v < 3; ++v) {
            const int64_t rr = r + u - 1, qq = q + v - 1;
            if (rr < 0 || rr >= 12 || qq < 0 || qq >= 10) continue;
            acc += x[static_cast<size_t>((ic * 12 + rr) * 10 + qq)] * f(1, static_cast<size_t>(((oc * 4 + ic) * 3 + u) * 3 + v));
          }
      return acc / (1 + std::exp(-acc));
    };
    const int64_t oc = 5, r = 2, q = 3;
    double acc = 0;
    for (int64_t u = 0; u < 3; ++u)
      for (int64_t v = 0; v < 3; ++v) {
        const int64_t rr = 2 * r + u - 1, qq = 2 * q + v - 1;
        if (rr < 0 || rr >= 12 || qq < 0 || qq >= 10) continue;
        acc += c1(oc, rr, qq) * f(3, static_cast<size_t>((oc * 3 + u) * 3 + v));
      }
    acc += f(4, static_cast<size_t>(q));
    EXPECT_NEAR(y1[static_cast<size_t>((oc * 6 + r) * 5 + q)], acc, 1e-5);
  }
  ASSERT_TRUE(s.run().ok());  // the input survives a run
  EXPECT_EQ(0, std::memcmp(s.output_data(0), y1.data(), y1.size() * 4));
  for (int threads : {2, 3, 4}) EXPECT_EQ(run(conv_graph(), threads, x), y1) << threads << " threads";
  EXPECT_GT(s.flops(), 2 * 8 * 4 * 9 * 120);
  EXPECT_GT(s.arena_bytes(), 0u);
}

// x [1, 4, 12, 10] -> Sigmoid -> t; a = t[:, 1:3] (a view of t in the plan); w = t[:, :, ::2]
// (a copy); y = Concat(Sigmoid(a), a) along the channels, z = w + 1.
TEST(Session, SliceViewsGiveTheSlicedValues) {
  Graph g;
  const int32_t x = input(&g, "images", {1, 4, 12, 10});
  const int32_t t = activation(&g, "t"), a = activation(&g, "a"), w = activation(&g, "w"), sa = activation(&g, "sa");
  const int32_t y = activation(&g, "y"), z = activation(&g, "z"), one = fconst(&g, "one", {1}, {1.0f});
  node(&g, "Sigmoid", {x}, {t});
  node(&g, "Slice", {t, iconst(&g, "s1", {1}, {1}), iconst(&g, "e1", {1}, {3}), iconst(&g, "a1", {1}, {1})}, {a});
  node(&g, "Slice",
       {t, iconst(&g, "s2", {1}, {0}), iconst(&g, "e2", {1}, {10}), iconst(&g, "a2", {1}, {3}),
        iconst(&g, "p2", {1}, {2})},
       {w});
  node(&g, "Sigmoid", {a}, {sa});
  node(&g, "Concat", {sa, a}, {y}).attributes["axis"] = integer(1);
  node(&g, "Add", {w, one}, {z});
  output(&g, y, {1, 4, 12, 10});
  output(&g, z, {1, 4, 12, 5});
  const auto xv = random_vec(4 * 12 * 10, 21);
  for (int threads : {1, 2}) {
    Session s;
    SessionOptions o;
    o.threads = threads;
    ASSERT_TRUE(s.load_graph(g, o).ok());
    EXPECT_GE(s.memory_plan().views, 1);  // a inside t (and Concat's inputs inside y)
    ASSERT_TRUE(s.set_input(0, DType::kFloat32, {1, 4, 12, 10}, xv.data()).ok());
    ASSERT_TRUE(s.run().ok());
    const float* yv = static_cast<const float*>(s.output_data(0));
    const float* zv = static_cast<const float*>(s.output_data(1));
    const auto sig = [](float v) { return 1.0f / (1.0f + std::exp(-v)); };
    for (int64_t c = 0; c < 4; ++c)
      for (int64_t i = 0; i < 120; ++i) {
        const float tv = sig(xv[static_cast<size_t>((1 + c % 2) * 120 + i)]);
        // Sigmoid's kernel is not std::exp: compare to within a few ulps.
        EXPECT_NEAR(yv[c * 120 + i], c < 2 ? sig(tv) : tv, 1e-6f) << c << " " << i;
      }
    for (int64_t c = 0; c < 4; ++c)
      for (int64_t r = 0; r < 12; ++r)
        for (int64_t q = 0; q < 5; ++q)
          EXPECT_NEAR(zv[(c * 12 + r) * 5 + q], sig(xv[static_cast<size_t>((c * 12 + r) * 10 + 2 * q)]) + 1.0f, 1e-6f);
  }
}

TEST(Session, ArenaLimitIsAnError) {
  Session s;
  SessionOptions o;
  o.max_arena_bytes = 1024;
  const Status st = s.load_graph(conv_graph(), o);
  EXPECT_NE(st.message().find("arena, above the limit of 1024"), std::string::npos) << st.message();
}

TEST(Session, InputMismatchesAreErrorsNamingTheInput) {
  Session s;
  ASSERT_TRUE(s.load_graph(conv_graph(), SessionOptions()).ok());
  const std::vector<float> x(480, 0.0f);
  Status st = s.set_input(0, DType::kFloat32, {1, 4, 10, 12}, x.data());
  EXPECT_NE(st.message().find("input 'images' has shape [1,4,12,10], given [1,4,10,12]"), std::string::npos) << st.message();
  st = s.set_input(0, DType::kFloat64, {1, 4, 12, 10}, x.data());
  EXPECT_NE(st.message().find("input 'images' is float32, given float64"), std::string::npos) << st.message();
  st = s.set_input(1, DType::kFloat32, {1, 4, 12, 10}, x.data());
  EXPECT_NE(st.message().find("input 1 does not exist"), std::string::npos) << st.message();
}

void expect_load_error(Graph g, const std::string& fragment) {
  Session s;
  const Status st = s.load_graph(std::move(g), SessionOptions());
  ASSERT_FALSE(st.ok()) << "expected: " << fragment;
  EXPECT_NE(st.message().find(fragment), std::string::npos) << st.message();
}

TEST(Session, BadGraphsAreErrorsNamingTheNode) {
  {
    Graph g = conv_graph();
    g.nodes[0].op = "Einsum";
    expect_load_error(std::move(g), "unsupported op 'Einsum' in node '/conv1'");
  }
  {
    Graph g = conv_graph();
    g.nodes[1].attributes["group"] = integer(3);
    expect_load_error(std::move(g), "node '/dw' (Conv): channels");
  }
  {
    Graph g = conv_graph();
    std::swap(g.nodes[0], g.nodes[1]);
    expect_load_error(std::move(g), "node '/dw' (Conv): reads 'c1' before any node writes it");
  }
  {
    Graph g = conv_graph();
    g.tensors[static_cast<size_t>(g.outputs[0])].shape = {1, 8, 6, 6};
    expect_load_error(std::move(g), "output 'y' is declared float32[1,8,6,6] but computes to float32[1,8,6,5]");
  }
  {
    Graph g = conv_graph();
    g.nodes[0].attributes["pads"] = ints({1, 1});
    expect_load_error(std::move(g), "node '/conv1' (Conv): strides, dilations or pads have the wrong length");
  }
  {
    Graph g = conv_graph();
    g.nodes[0].attributes["activation"] = text("gelu");
    expect_load_error(std::move(g), "activation 'gelu' is not supported");
  }
  {
    Graph g = conv_graph();
    g.nodes[0].attributes["mystery"] = integer(1);
    expect_load_error(std::move(g), "attribute 'mystery' is not supported");
  }
  {
    Graph g = conv_graph();
    g.inputs.push_back(1);  // a constant listed as an input
    expect_load_error(std::move(g), "graph input 'w1' is a constant");
  }
  {
    Graph g;
    const int32_t x = input(&g, "x", {1, 1 << 20, 1 << 20, 16});
    const int32_t y = activation(&g, "y");
    node(&g, "Sigmoid", {x}, {y});
    output(&g, y, {1, 1 << 20, 1 << 20, 16});
    expect_load_error(std::move(g), "tensor 'x' [1,1048576,1048576,16] is larger than 64 GiB");
  }
}

TEST(Session, CorruptModelFilesAreErrors) {
  // A model file holds every tensor's shape (the converter infers them); the loader checks it.
  Graph g = conv_graph();
  ASSERT_TRUE(infer_shapes(&g).ok());
  std::string image;
  ASSERT_TRUE(serialize_model(g, &image).ok());
  {
    std::string no_shapes;
    ASSERT_TRUE(serialize_model(conv_graph(), &no_shapes).ok());
    Session s;
    const Status st = s.load_image(reinterpret_cast<const uint8_t*>(no_shapes.data()), no_shapes.size(), "bare", SessionOptions());
    EXPECT_NE(st.message().find("tensor 'c1' is stored as [] but computes to [1,8,12,10]"), std::string::npos) << st.message();
  }
  {
    Session s;
    const Status st = s.load_image(reinterpret_cast<const uint8_t*>(image.data()), image.size(), "good", SessionOptions());
    ASSERT_TRUE(st.ok()) << st.message();
  }
  std::string flipped = image;
  flipped[image.size() / 2] ^= 0x10;
  Session s1;
  Status st = s1.load_image(reinterpret_cast<const uint8_t*>(flipped.data()), flipped.size(), "flipped", SessionOptions());
  EXPECT_NE(st.message().find("checksum mismatch"), std::string::npos) << st.message();
  Session s2;
  st = s2.load_image(reinterpret_cast<const uint8_t*>(image.data()), image.size() - 100, "cut", SessionOptions());
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("cut"), std::string::npos) << st.message();
  std::string v2 = image;
  v2[8] = 2;
  Session s3;
  st = s3.load_image(reinterpret_cast<const uint8_t*>(v2.data()), v2.size(), "v2", SessionOptions());
  EXPECT_NE(st.message().find("model format version 2"), std::string::npos) << st.message();
}

TEST(Session, ShapeChainOpsFoldAndRunOnIntegers) {
  // Gather of an int64 constant by a runtime index is legal at run time; an index out of range
  // is a run-time error naming the node, not a crash.
  Graph g;
  const int32_t idx = input(&g, "idx", {2}, DType::kInt64);
  const int32_t table = iconst(&g, "table", {4}, {10, 20, 30, 40});
  const int32_t y = activation(&g, "y");
  node(&g, "Gather", {table, idx}, {y}, "/gather");
  g.tensors[static_cast<size_t>(y)].dtype = DType::kInt64;
  output(&g, y, {2});
  Session s;
  ASSERT_TRUE(s.load_graph(std::move(g), SessionOptions()).ok());
  const int64_t good[2] = {3, -4};
  ASSERT_TRUE(s.set_input(0, DType::kInt64, {2}, good).ok());
  ASSERT_TRUE(s.run().ok());
  const int64_t* out = static_cast<const int64_t*>(s.output_data(0));
  EXPECT_EQ(out[0], 40);
  EXPECT_EQ(out[1], 10);
  const int64_t bad[2] = {0, 4};
  ASSERT_TRUE(s.set_input(0, DType::kInt64, {2}, bad).ok());
  const Status st = s.run();
  EXPECT_NE(st.message().find("node '/gather' (Gather): index 4 out of range [-4, 4)"), std::string::npos) << st.message();
}

// Loads g into s and lists its Conv layers with the paths the fast kernels choose.
void load_and_list_fast_layers(Graph g, Session* s, std::vector<ConvLayer>* layers) {
  ASSERT_TRUE(s->load_graph(std::move(g), SessionOptions()).ok());
  KernelOptions fast;
  fast.set = KernelSet::kFast;
  ASSERT_TRUE(conv_layers(s->graph(), fast, layers).ok());
}

// `irtrack layers` / bench_kernels: every Conv node with its shape and the kernel path each
// kernel set picks — the same choice the session's kernels make.
TEST(ConvLayers, ListsEveryConvWithItsShapeAndPath) {
  Graph g;
  const int32_t x = input(&g, "images", {1, 32, 10, 12});
  const int32_t w1 = fconst(&g, "w1", {40, 32, 3, 3}, random_vec(40 * 32 * 9, 1));
  const int32_t w2 = fconst(&g, "w2", {40, 1, 3, 3}, random_vec(40 * 9, 2));
  const int32_t w3 = fconst(&g, "w3", {8, 40, 1, 1}, random_vec(8 * 40, 3));
  const int32_t b3 = fconst(&g, "b3", {8}, random_vec(8, 4));
  const int32_t c1 = activation(&g, "c1"), c2 = activation(&g, "c2"), y = activation(&g, "y");
  Node& n1 = node(&g, "Conv", {x, w1}, {c1}, "/wide3x3");
  n1.attributes["pads"] = ints({1, 1, 1, 1});
  n1.attributes["activation"] = text("silu");
  Node& n2 = node(&g, "Conv", {c1, w2}, {c2}, "/dw");
  n2.attributes["pads"] = ints({1, 1, 1, 1});
  n2.attributes["strides"] = ints({2, 2});
  n2.attributes["group"] = integer(40);
  node(&g, "Conv", {c2, w3, b3}, {y}, "/pw");
  output(&g, y, {1, 8, 5, 6});
  Session s;
  std::vector<ConvLayer> layers;
  ASSERT_NO_FATAL_FAILURE(load_and_list_fast_layers(std::move(g), &s, &layers));
  KernelOptions fast;
  fast.set = KernelSet::kFast;
  ASSERT_EQ(3u, layers.size());
  EXPECT_EQ("/wide3x3", layers[0].node);
  EXPECT_EQ(32, layers[0].s.ic);
  EXPECT_EQ(40, layers[0].s.oc);
  EXPECT_EQ(10, layers[0].s.oh);
  EXPECT_EQ(12, layers[0].s.ow);
  EXPECT_EQ(Activation::kSilu, layers[0].act);
  EXPECT_FALSE(layers[0].bias);
  EXPECT_EQ(40, layers[1].s.groups);
  EXPECT_EQ(5, layers[1].s.oh);
  EXPECT_EQ(2, layers[1].s.stride_w);
  EXPECT_TRUE(layers[2].bias);
  EXPECT_EQ(Activation::kNone, layers[2].act);
  const bool simd_conv = conv2d_fast_table(active_isa()) != nullptr;
  const bool simd_wino = winograd_fast_table(active_isa()) != nullptr;
  // 12 columns: 3 F4 tiles per row (a spare lane each), within winograd_f4_wins.
  EXPECT_EQ(simd_wino ? ConvPath::kWinogradF4 : (simd_conv ? ConvPath::kDirect : ConvPath::kReference), layers[0].path);
  EXPECT_EQ(simd_conv ? ConvPath::kDepthwise : ConvPath::kReference, layers[1].path);
  EXPECT_EQ(simd_conv ? ConvPath::kPointwise : ConvPath::kReference, layers[2].path);
  fast.winograd = false;
  ASSERT_TRUE(conv_layers(s.graph(), fast, &layers).ok());
  EXPECT_EQ(simd_conv ? ConvPath::kDirect : ConvPath::kReference, layers[0].path);
  ASSERT_TRUE(conv_layers(s.graph(), KernelOptions(), &layers).ok());
  for (const ConvLayer& l : layers) EXPECT_EQ(ConvPath::kReference, l.path) << l.node;
  for (ConvPath p : {ConvPath::kReference, ConvPath::kDirect, ConvPath::kPointwise, ConvPath::kDepthwise,
                     ConvPath::kWinogradF2, ConvPath::kWinogradF4, ConvPath::kDirectOc}) {
    ConvPath back;
    ASSERT_TRUE(parse_conv_path(conv_path_name(p), &back));
    EXPECT_EQ(p, back);
  }
  ConvPath unused;
  EXPECT_FALSE(parse_conv_path("im2col", &unused));
}

// The direct kernel vectorised over output channels (direct_oc) takes strided layers with
// more than one vector of output channels — on AVX-512 and AVX2 at any width, on NEON none
// (ops_conv.cpp: direct_oc_wins); stride 1 keeps the pixel kernel.
TEST(ConvLayers, StridedLayersWithManyOutputChannelsTakeTheOutputChannelKernel) {
  Graph g;
  const int32_t x = input(&g, "images", {1, 8, 12, 200});
  const int32_t w1 = fconst(&g, "w1", {40, 8, 3, 3}, random_vec(40 * 8 * 9, 1));
  const int32_t w2 = fconst(&g, "w2", {40, 8, 3, 3}, random_vec(40 * 8 * 9, 2));
  const int32_t w3 = fconst(&g, "w3", {8, 8, 3, 3}, random_vec(8 * 8 * 9, 3));
  const int32_t w4 = fconst(&g, "w4", {40, 8, 2, 2}, random_vec(40 * 8 * 4, 4));
  const int32_t y1 = activation(&g, "y1"), y2 = activation(&g, "y2"), y3 = activation(&g, "y3");
  const int32_t y4 = activation(&g, "y4"), xs = input(&g, "narrow", {1, 8, 12, 40});
  Node& n1 = node(&g, "Conv", {x, w1}, {y1}, "/s2_wide");  // 12x200 -> 6x100
  n1.attributes["pads"] = ints({1, 1, 1, 1});
  n1.attributes["strides"] = ints({2, 2});
  Node& n2 = node(&g, "Conv", {x, w2}, {y2}, "/s1");  // 8 channels in: no Winograd
  n2.attributes["pads"] = ints({1, 1, 1, 1});
  Node& n3 = node(&g, "Conv", {x, w3}, {y3}, "/s2_few_out");  // 8 output channels
  n3.attributes["pads"] = ints({1, 1, 1, 1});
  n3.attributes["strides"] = ints({2, 2});
  Node& n4 = node(&g, "Conv", {xs, w4}, {y4}, "/s2_narrow");  // 12x40 -> 6x20
  n4.attributes["strides"] = ints({2, 2});
  output(&g, y1, {1, 40, 6, 100});
  output(&g, y2, {1, 40, 12, 200});
  output(&g, y3, {1, 8, 6, 100});
  output(&g, y4, {1, 40, 6, 20});
  Session s;
  std::vector<ConvLayer> layers;
  ASSERT_NO_FATAL_FAILURE(load_and_list_fast_layers(std::move(g), &s, &layers));
  ASSERT_EQ(4u, layers.size());
  const Conv2dFastTable* t = conv2d_fast_table(active_isa());
  const int lanes = t ? t->lanes : 0;
  const ConvPath oc_or_direct = lanes == 8 || lanes == 16 ? ConvPath::kDirectOc : ConvPath::kDirect;
  if (!t) {
    for (const ConvLayer& l : layers) EXPECT_EQ(ConvPath::kReference, l.path) << l.node;
    return;
  }
  EXPECT_EQ(oc_or_direct, layers[0].path);  // 100 wide: 6+ vectors
  EXPECT_EQ(ConvPath::kDirect, layers[1].path);
  EXPECT_EQ(ConvPath::kDirect, layers[2].path);
  EXPECT_EQ(oc_or_direct, layers[3].path);  // 20 wide
}

// Run-time depthwise + 1x1 fusion: only a pair whose middle tensor nothing else reads (and
// that is no graph output) fuses; the fused session gives the reference kernels' bits at 1 and
// 2 threads, and the middle tensor takes no arena bytes.
// /cls, a 1x1 to one channel, reads /pw's output y: with y private it runs in the pair's pass
// (conv_fusion's `after`); with y also a graph output (keep_y) it stays a node of its own.
Graph dw_pw_graph(bool keep_y = false) {
  Graph g;
  const int32_t x = input(&g, "x", {1, 16, 9, 21});
  const int32_t wd = fconst(&g, "wd", {16, 1, 3, 3}, random_vec(16 * 9, 11));
  const int32_t bd = fconst(&g, "bd", {16}, random_vec(16, 12));
  const int32_t wp = fconst(&g, "wp", {10, 16, 1, 1}, random_vec(10 * 16, 13));
  const int32_t wd2 = fconst(&g, "wd2", {16, 1, 3, 3}, random_vec(16 * 9, 14));
  const int32_t wp2 = fconst(&g, "wp2", {6, 16, 1, 1}, random_vec(6 * 16, 15));
  const int32_t bp2 = fconst(&g, "bp2", {6}, random_vec(6, 16));
  const int32_t m = activation(&g, "m"), y = activation(&g, "y"), m2 = activation(&g, "m2"), y2 = activation(&g, "y2");
  for (auto* spec : {"/dw", "/dw2"}) {
    const bool first = std::string(spec) == "/dw";
    Node& d = first ? node(&g, "Conv", {x, wd, bd}, {m}, spec) : node(&g, "Conv", {x, wd2}, {m2}, spec);
    d.attributes["pads"] = ints({1, 1, 1, 1});
    d.attributes["group"] = integer(16);
    d.attributes["activation"] = text("silu");
  }
  node(&g, "Conv", {m, wp}, {y}, "/pw").attributes["activation"] = text("sigmoid");
  node(&g, "Conv", {m2, wp2, bp2}, {y2}, "/pw2");
  const int32_t wc = fconst(&g, "wc", {1, 10, 1, 1}, random_vec(10, 18));
  const int32_t bc = fconst(&g, "bc", {1}, random_vec(1, 19));
  const int32_t z = activation(&g, "z");
  node(&g, "Conv", {y, wc, bc}, {z}, "/cls");
  output(&g, z, {1, 1, 9, 21});
  if (keep_y) output(&g, y, {1, 10, 9, 21});
  output(&g, y2, {1, 6, 9, 21});
  output(&g, m2, {1, 16, 9, 21});  // read by /pw2 and a graph output: must stay stored
  return g;
}

TEST(ConvFusion, FusesOnlyPrivateDepthwisePointwisePairsAndKeepsTheBits) {
  const auto x = random_vec(16 * 9 * 21, 17);
  std::vector<std::vector<float>> want;
  size_t ref_arena = 0;
  {
    Session ref;
    ASSERT_TRUE(ref.load_graph(dw_pw_graph(), SessionOptions()).ok());
    ASSERT_TRUE(ref.set_input(0, DType::kFloat32, {1, 16, 9, 21}, x.data()).ok());
    ASSERT_TRUE(ref.run().ok());
    for (size_t i = 0; i < ref.output_count(); ++i) {
      const auto* p = static_cast<const float*>(ref.output_data(i));
      want.emplace_back(p, p + ref.output_info(i).count());
    }
    ref_arena = ref.arena_bytes();
    KernelOptions fast;
    fast.set = KernelSet::kFast;
    const std::vector<FusedConvPair> pairs = find_depthwise_pointwise_pairs(ref.graph(), fast);
    if (conv2d_fast_table(active_isa()) == nullptr) {
      EXPECT_TRUE(pairs.empty());
      return;  // no fast convolution here: nothing to fuse
    }
    ASSERT_EQ(1u, pairs.size());
    EXPECT_EQ("/dw", ref.graph().nodes[static_cast<size_t>(pairs[0].dw)].name);
    EXPECT_EQ("/pw", ref.graph().nodes[static_cast<size_t>(pairs[0].pw)].name);
    ASSERT_GE(pairs[0].after, 0);
    EXPECT_EQ("/cls", ref.graph().nodes[static_cast<size_t>(pairs[0].after)].name);
    EXPECT_TRUE(find_depthwise_pointwise_pairs(ref.graph(), KernelOptions()).empty());  // reference kernels
    Session kept;
    ASSERT_TRUE(kept.load_graph(dw_pw_graph(true), SessionOptions()).ok());
    const std::vector<FusedConvPair> kept_pairs = find_depthwise_pointwise_pairs(kept.graph(), fast);
    ASSERT_EQ(1u, kept_pairs.size());
    EXPECT_EQ(-1, kept_pairs[0].after) << "y is a graph output: /cls must not take it over";
  }
  for (int threads : {1, 2}) {
    Session s;
    SessionOptions o;
    o.kernels = KernelSet::kFast;
    o.threads = threads;
    ASSERT_TRUE(s.load_graph(dw_pw_graph(), o).ok());
    ASSERT_TRUE(s.set_input(0, DType::kFloat32, {1, 16, 9, 21}, x.data()).ok());
    for (int run = 0; run < 2; ++run) {
      ASSERT_TRUE(s.run().ok());
      for (size_t i = 0; i < want.size(); ++i)
        ASSERT_EQ(0, std::memcmp(s.output_data(i), want[i].data(), want[i].size() * sizeof(float)))
            << "output " << i << " at " << threads << " threads, run " << run;
    }
    // m (16 x 9 x 21 floats) and y (10 x 9 x 21) have no bytes of their own any more.
    EXPECT_LT(s.arena_bytes(), ref_arena);
    for (const char* name : {"m", "y"}) {
      int32_t id = -1;
      for (size_t t = 0; t < s.graph().tensors.size(); ++t)
        if (s.graph().tensors[t].name == name) id = static_cast<int32_t>(t);
      ASSERT_GE(id, 0) << name;
      EXPECT_EQ(-1, s.memory_plan().offset[static_cast<size_t>(id)]) << name << " was given arena bytes";
    }
  }
}

// Residual Adds fused into the Conv before them (residual_fusion.h). /add1 (residual second,
// 3x3: Winograd, or direct with Winograd off), /add2 (residual first, 1x1), /add3 (two Convs:
// into the later, the depthwise /c4, the 1x1 /c3's output the residual) fuse; /add5 does not
// (/c5's output is also a graph output) and neither does /add6 (its residual is made after
// /c6 runs). Against the same fast kernels unfused (keep_intermediates turns fusion off): the
// same bits at 1, 2 and 3 threads, and the fused Convs' own outputs get no arena bytes.
constexpr int64_t kResC = 16, kResH = 20, kResW = 36;

Graph residual_graph() {
  Graph g;
  const std::vector<int64_t> shape = {1, kResC, kResH, kResW};
  const int32_t x = input(&g, "x", shape);
  const int32_t y1 = activation(&g, "y1"), a1 = activation(&g, "a1"), y2 = activation(&g, "y2"), a2 = activation(&g, "a2");
  const int32_t y3 = activation(&g, "y3"), y4 = activation(&g, "y4"), a3 = activation(&g, "a3"), y5 = activation(&g, "y5");
  const int32_t a5 = activation(&g, "a5"), y6 = activation(&g, "y6"), r = activation(&g, "r"), z = activation(&g, "z");
  const auto conv = [&](const char* name, int32_t in, int32_t out, int64_t k, int64_t group, uint32_t seed) {
    const int64_t wn = kResC * (kResC / group) * k * k;
    const int32_t w = fconst(&g, std::string(name) + ".w", {kResC, kResC / group, k, k}, random_vec(static_cast<size_t>(wn), seed));
    const int32_t b = fconst(&g, std::string(name) + ".b", {kResC}, random_vec(kResC, seed + 1));
    Node& n = node(&g, "Conv", {in, w, b}, {out}, name);
    n.attributes["pads"] = ints({k / 2, k / 2, k / 2, k / 2});
    if (group > 1) n.attributes["group"] = integer(group);
    n.attributes["activation"] = text("silu");
  };
  conv("/c1", x, y1, 3, 1, 31);
  node(&g, "Add", {y1, x}, {a1}, "/add1");
  conv("/c2", a1, y2, 1, 1, 33);
  node(&g, "Add", {a1, y2}, {a2}, "/add2");
  conv("/c3", a2, y3, 1, 1, 35);
  conv("/c4", a2, y4, 3, kResC, 37);
  node(&g, "Add", {y3, y4}, {a3}, "/add3");
  conv("/c5", a3, y5, 3, 1, 39);
  node(&g, "Add", {y5, a3}, {a5}, "/add5");
  conv("/c6", a5, y6, 1, 1, 41);
  node(&g, "Sub", {a5, fconst(&g, "shift", {1}, {0.25f})}, {r}, "/late");
  node(&g, "Add", {y6, r}, {z}, "/add6");
  output(&g, z, shape);
  output(&g, y5, shape);
  return g;
}

TEST(ResidualFusion, FusesResidualAddsIntoTheirConvAndKeepsTheBits) {
  const std::vector<int64_t> shape = {1, kResC, kResH, kResW};
  const auto x = random_vec(static_cast<size_t>(kResC * kResH * kResW), 30);
  for (bool winograd : {true, false}) {
    SessionOptions unfused;
    unfused.kernels = KernelSet::kFast;
    unfused.winograd = winograd;
    unfused.keep_intermediates = true;
    Session ref;
    ASSERT_TRUE(ref.load_graph(residual_graph(), unfused).ok());
    ASSERT_TRUE(ref.set_input(0, DType::kFloat32, shape, x.data()).ok());
    ASSERT_TRUE(ref.run().ok());
    KernelOptions fast;
    fast.set = KernelSet::kFast;
    fast.winograd = winograd;
    const Graph& g = ref.graph();
    std::vector<NodeIo> io(g.nodes.size());
    for (size_t k = 0; k < g.nodes.size(); ++k) io[k] = NodeIo{g.nodes[k].inputs, g.nodes[k].outputs};
    const std::vector<FusedResidualAdd> adds = find_residual_adds(g, fast, io);
    EXPECT_TRUE(find_residual_adds(g, KernelOptions(), io).empty());  // reference kernels: nothing fuses
    if (conv2d_fast_table(active_isa()) == nullptr) {
      EXPECT_TRUE(adds.empty());
      return;  // no fast convolution here
    }
    std::vector<ConvLayer> layers;
    ASSERT_TRUE(conv_layers(g, fast, &layers).ok());
    const bool wino = winograd_fast_table(active_isa()) != nullptr && winograd;
    EXPECT_EQ(wino ? ConvPath::kWinogradF4 : ConvPath::kDirect, layers[0].path) << "/c1";
    EXPECT_EQ(ConvPath::kDepthwise, layers[3].path) << "/c4";
    ASSERT_EQ(3u, adds.size());
    const auto name = [&](int k) { return g.nodes[static_cast<size_t>(k)].name; };
    EXPECT_EQ("/c1", name(adds[0].conv));
    EXPECT_EQ("/add1", name(adds[0].add));
    EXPECT_FALSE(adds[0].residual_first);
    EXPECT_EQ("/c2", name(adds[1].conv));
    EXPECT_TRUE(adds[1].residual_first);
    EXPECT_EQ("/c4", name(adds[2].conv)) << "two Convs: the later one takes the Add";
    EXPECT_TRUE(adds[2].residual_first);
    for (int threads : {1, 2, 3}) {
      Session s;
      SessionOptions o;
      o.kernels = KernelSet::kFast;
      o.winograd = winograd;
      o.threads = threads;
      ASSERT_TRUE(s.load_graph(residual_graph(), o).ok());
      ASSERT_TRUE(s.set_input(0, DType::kFloat32, shape, x.data()).ok());
      for (int run = 0; run < 2; ++run) {
        ASSERT_TRUE(s.run().ok());
        for (size_t i = 0; i < ref.output_count(); ++i)
          ASSERT_EQ(0, std::memcmp(s.output_data(i), ref.output_data(i), static_cast<size_t>(ref.output_info(i).count()) * 4))
              << "output " << i << " at " << threads << " threads, run " << run << ", winograd " << winograd;
      }
      for (const char* t : {"y1", "y2", "y4"}) {
        int32_t id = -1;
        for (size_t k = 0; k < s.graph().tensors.size(); ++k)
          if (s.graph().tensors[k].name == t) id = static_cast<int32_t>(k);
        ASSERT_GE(id, 0) << t;
        EXPECT_EQ(-1, s.memory_plan().offset[static_cast<size_t>(id)]) << t << " was given arena bytes";
      }
    }
  }
}

}  // namespace
}  // namespace irtrack

// The engine against PyTorch on every reference detector configuration
// (tests/fixtures/models/, made by tests/fixtures/make_model_fixtures.py): ONNX -> convert ->
// model file bytes -> load -> run, then boxes within 1e-3 px, scores within 1e-4, the same
// detections after NMS, and bit-identical outputs across runs, 1, 2 and 4 threads and the
// reference and fast kernel sets; with Winograd on, the same bounds and detections.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "engine/formats/npy.h"
#include "engine/model/model_file.h"
#include "engine/runtime/session.h"
#include "kernels/boxes/decode.h"
#include "tools/converter/convert_pipeline.h"

namespace irtrack {
namespace {

std::string fixture_dir(const std::string& name) { return std::string(IRTRACK_SOURCE_DIR) + "/tests/fixtures/models/" + name; }

struct Loaded {
  std::string name;
  std::string image;  // the model file bytes (the session's ModelFile points into them)
  NpyArray input, golden;
};

void load_fixture(const std::string& name, Loaded* l) {
  l->name = name;
  Graph g;
  ConvertReport r;
  const Status st = convert_onnx_file(fixture_dir(name) + "/model.onnx", &g, &r);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_TRUE(serialize_model(g, &l->image).ok());
  ASSERT_TRUE(read_npy(fixture_dir(name) + "/input.npy", &l->input).ok());
  ASSERT_TRUE(read_npy(fixture_dir(name) + "/output.npy", &l->golden).ok());
}

// Runs the model file image with `threads` threads; returns the single output.
std::vector<float> run_image(const Loaded& l, int threads, int runs = 1, KernelSet kernels = KernelSet::kReference,
                             bool winograd = false) {
  // One file per configuration, thread count and kernel set: ctest runs configurations in parallel.
  const std::string path = std::string(IRTRACK_BINARY_DIR) + "/golden_" + l.name + "_" + std::to_string(threads) +
                           (kernels == KernelSet::kFast ? "_fast" : "") + (winograd ? "_wino" : "") + ".irm";
  {
    FILE* f = std::fopen(path.c_str(), "wb");
    std::fwrite(l.image.data(), 1, l.image.size(), f);
    std::fclose(f);
  }
  Session s;
  SessionOptions o;
  o.threads = threads;
  o.kernels = kernels;
  o.winograd = winograd;
  Status st = s.load(path, o);
  EXPECT_TRUE(st.ok()) << st.message();
  if (!st.ok()) return {};
  st = s.set_input(0, DType::kFloat32, l.input.shape, l.input.data.data());
  EXPECT_TRUE(st.ok()) << st.message();
  std::vector<float> out;
  for (int r = 0; r < runs; ++r) {
    st = s.run();
    EXPECT_TRUE(st.ok()) << st.message();
    const TensorInfo& t = s.output_info(0);
    std::vector<float> y(static_cast<size_t>(t.count()));
    std::memcpy(y.data(), s.output_data(0), y.size() * 4);
    if (r > 0) {
      EXPECT_EQ(0, std::memcmp(y.data(), out.data(), y.size() * 4)) << "run " << r << " differs";
    }
    out = y;
  }
  return out;
}

class GoldenModel : public ::testing::TestWithParam<const char*> {};

TEST_P(GoldenModel, MatchesPyTorchAndIsDeterministic) {
  Loaded l;
  load_fixture(GetParam(), &l);
  if (HasFatalFailure()) return;
  ASSERT_EQ(l.golden.shape.size(), 3u);
  const size_t rows = static_cast<size_t>(l.golden.shape[1]), n = static_cast<size_t>(l.golden.shape[2]);
  ASSERT_EQ(rows, 5u);  // cx, cy, w, h, score (nc = 1)
  const std::vector<float> y = run_image(l, 1, 2);
  ASSERT_EQ(y.size(), rows * n);
  const float* ref = reinterpret_cast<const float*>(l.golden.data.data());
  double box_err = 0, score_err = 0;
  for (size_t r = 0; r < rows; ++r)
    for (size_t i = 0; i < n; ++i) {
      const double d = std::fabs(static_cast<double>(y[r * n + i]) - ref[r * n + i]);
      ASSERT_TRUE(std::isfinite(y[r * n + i])) << r << "," << i;
      (r < 4 ? box_err : score_err) = std::max(r < 4 ? box_err : score_err, d);
    }
  std::printf("%s: max |engine - PyTorch|: boxes %.3g px, scores %.3g\n", GetParam(), box_err, score_err);
  EXPECT_LE(box_err, 1e-3) << "box coordinates (px)";
  EXPECT_LE(score_err, 1e-4) << "scores";
  // The random weights give scores around 0.5: NMS has real work, at the paper's settings and
  // at a looser one.
  for (const DecodeParams p : {DecodeParams{}, DecodeParams{0.3f, 0.5f, 100, 30000}}) {
    DetectionDecoder dec;
    std::vector<Detection> a, b;
    ASSERT_TRUE(dec.decode(y.data(), 1, n, p, nullptr, &a).ok());
    ASSERT_TRUE(dec.decode(ref, 1, n, p, nullptr, &b).ok());
    ASSERT_FALSE(b.empty());
    ASSERT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size(); ++k) {
      EXPECT_NEAR(a[k].x1, b[k].x1, 1e-3);
      EXPECT_NEAR(a[k].y1, b[k].y1, 1e-3);
      EXPECT_NEAR(a[k].x2, b[k].x2, 1e-3);
      EXPECT_NEAR(a[k].y2, b[k].y2, 1e-3);
      EXPECT_NEAR(a[k].score, b[k].score, 1e-4);
    }
  }
  for (int threads : {2, 4}) {
    const std::vector<float> yt = run_image(l, threads);
    ASSERT_EQ(yt.size(), y.size());
    EXPECT_EQ(0, std::memcmp(yt.data(), y.data(), y.size() * 4)) << threads << " threads differ from 1";
  }
  // The fast kernels (this machine's best ISA) without Winograd give the reference's bits, at
  // any thread count.
  for (int threads : {1, 2, 4}) {
    const std::vector<float> yf = run_image(l, threads, 2, KernelSet::kFast);
    ASSERT_EQ(yf.size(), y.size());
    EXPECT_EQ(0, std::memcmp(yf.data(), y.data(), y.size() * 4)) << "fast kernels, " << threads << " threads";
  }
  // With Winograd: other bits, the same bounds against PyTorch, the same detections, and still
  // identical across thread counts.
  const std::vector<float> yw = run_image(l, 1, 2, KernelSet::kFast, true);
  ASSERT_EQ(yw.size(), y.size());
  double wbox = 0, wscore = 0;
  for (size_t r = 0; r < rows; ++r)
    for (size_t i = 0; i < n; ++i) {
      const double d = std::fabs(static_cast<double>(yw[r * n + i]) - ref[r * n + i]);
      (r < 4 ? wbox : wscore) = std::max(r < 4 ? wbox : wscore, d);
    }
  std::printf("%s with Winograd: max |engine - PyTorch|: boxes %.3g px, scores %.3g\n", GetParam(), wbox, wscore);
  EXPECT_LE(wbox, 1e-3);
  EXPECT_LE(wscore, 1e-4);
  {
    DetectionDecoder dec;
    std::vector<Detection> a, b;
    ASSERT_TRUE(dec.decode(yw.data(), 1, n, DecodeParams{}, nullptr, &a).ok());
    ASSERT_TRUE(dec.decode(ref, 1, n, DecodeParams{}, nullptr, &b).ok());
    ASSERT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size(); ++k) {
      EXPECT_NEAR(a[k].x1, b[k].x1, 1e-3);
      EXPECT_NEAR(a[k].y2, b[k].y2, 1e-3);
      EXPECT_NEAR(a[k].score, b[k].score, 1e-4);
    }
  }
  for (int threads : {2, 4}) {
    const std::vector<float> ywt = run_image(l, threads, 1, KernelSet::kFast, true);
    EXPECT_EQ(0, std::memcmp(ywt.data(), yw.data(), yw.size() * 4)) << "Winograd, " << threads << " threads";
  }
}

INSTANTIATE_TEST_SUITE_P(Configs, GoldenModel,
                         ::testing::Values("yolo11t-p345-v11", "yolo11t-p345-v8", "yolo11t-p2345-v11",
                                           "yolo11t-afpn-v8-h32", "yolo11t-afpn-v11-h32"),
                         [](const ::testing::TestParamInfo<const char*>& i) {
                           std::string s = i.param;
                           for (char& c : s)
                             if (!isalnum(static_cast<unsigned char>(c))) c = '_';
                           return s;
                         });

}  // namespace
}  // namespace irtrack

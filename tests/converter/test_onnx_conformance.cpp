// ONNX conformance: every node test of Debian's libonnx-testdata
// (/usr/share/libonnx-testdata/data/node/<test>/model.onnx + test_data_set_*/{input,output}_*.pb)
// whose ops are all on the converter's list is converted and run, and its outputs compared at
// ONNX's backend-test tolerance (|got - want| <= 1e-7 + 1e-3 |want|; integers exact; NaN = NaN).
// Inputs that are parameters — integer inputs (shapes, axes, indices) and Resize's roi, scales
// and sizes — are bound as constants before conversion, as the engine requires them constant. A test the converter rejects with an error (an
// attribute, dtype or rank the engine does not run) is counted as unsupported and listed; a test
// that converts and then gives a wrong answer, fails to run or crashes, fails.
#include <gtest/gtest.h>
#include <onnx/onnx_pb.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "engine/io/file_io.h"
#include "engine/runtime/session.h"
#include "tools/converter/convert_pipeline.h"
#include "tools/converter/onnx_import.h"

namespace irtrack {
namespace {

namespace fs = std::filesystem;
const char kNodeTests[] = "/usr/share/libonnx-testdata/data/node";

bool require_data() {
  const char* e = std::getenv("IRTRACK_REQUIRE_SHARED");
  return e && std::string(e) == "1";
}

template <class T>
T at(const TensorInfo& t, int64_t i) {
  T v;
  std::memcpy(&v, t.data + static_cast<size_t>(i) * sizeof(T), sizeof(T));
  return v;
}

double value_at(DType d, const uint8_t* p) {
  switch (d) {
    case DType::kFloat32: { float v; std::memcpy(&v, p, 4); return v; }
    case DType::kFloat64: { double v; std::memcpy(&v, p, 8); return v; }
    case DType::kInt64: { int64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
    case DType::kInt32: { int32_t v; std::memcpy(&v, p, 4); return v; }
    case DType::kUint8: return p[0];
    case DType::kInt8: return static_cast<int8_t>(p[0]);
    case DType::kBool: return p[0] ? 1 : 0;
  }
  return 0;
}

// "" when equal within tolerance, else what differs.
std::string compare(const TensorInfo& want, DType got_dtype, const std::vector<int64_t>& got_shape, const uint8_t* got) {
  if (got_dtype != want.dtype) return std::string("dtype ") + dtype_name(got_dtype) + " vs " + dtype_name(want.dtype);
  if (got_shape != want.shape) return "shape differs";
  const size_t es = dtype_size(want.dtype);
  const bool is_float = want.dtype == DType::kFloat32 || want.dtype == DType::kFloat64;
  for (int64_t i = 0; i < want.count(); ++i) {
    const double w = value_at(want.dtype, want.data + static_cast<size_t>(i) * es);
    const double g = value_at(got_dtype, got + static_cast<size_t>(i) * es);
    if (std::isnan(w) && std::isnan(g)) continue;
    const bool ok = is_float ? (w == g || std::fabs(g - w) <= 1e-7 + 1e-3 * std::fabs(w)) : w == g;
    if (!ok) return "element " + std::to_string(i) + ": " + std::to_string(g) + " vs " + std::to_string(w);
  }
  return "";
}

enum class Outcome { kPassed, kFailed, kUnsupportedOp, kRejected };

Outcome run_node_test(const fs::path& dir, std::string* why) {
  std::string bytes;
  if (!read_text_file((dir / "model.onnx").string(), &bytes).ok()) {
    *why = "cannot read model.onnx";
    return Outcome::kFailed;
  }
  onnx::ModelProto m;
  if (!m.ParseFromString(bytes)) {
    *why = "model.onnx does not parse";
    return Outcome::kFailed;
  }
  for (const auto& n : m.graph().node())
    if (!onnx_op_supported(n.op_type()) || (!n.domain().empty() && n.domain() != "ai.onnx")) {
      *why = n.op_type();
      return Outcome::kUnsupportedOp;
    }
  Graph g;
  Status st = import_onnx_bytes(bytes, dir.filename().string(), &g);
  if (!st.ok()) {
    *why = st.message();
    return Outcome::kRejected;
  }
  std::vector<fs::path> sets;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && e.path().filename().string().rfind("test_data_set_", 0) == 0) sets.push_back(e.path());
  std::sort(sets.begin(), sets.end());
  if (sets.empty()) {
    *why = "no test data";
    return Outcome::kFailed;
  }
  for (const fs::path& set : sets) {
    Graph gs = g;  // TensorInfo copies: re-point constants at their own copies
    for (TensorInfo& t : gs.tensors)
      if (!t.owned.empty()) t.data = t.owned.data();
    // Inputs: integer ones become constants; the rest stay inputs, fed below.
    std::vector<TensorInfo> feeds;
    std::vector<int32_t> kept_inputs;
    for (size_t i = 0; i < gs.inputs.size(); ++i) {
      std::string tb;
      const std::string p = (set / ("input_" + std::to_string(i) + ".pb")).string();
      TensorInfo t;
      if (!read_text_file(p, &tb).ok() || !parse_onnx_tensor(tb, p, &t).ok()) {
        *why = "cannot read " + p;
        return Outcome::kFailed;
      }
      TensorInfo& in = gs.tensors[static_cast<size_t>(gs.inputs[i])];
      bool parameter = in.dtype == DType::kInt64 || in.dtype == DType::kInt32;
      for (const Node& n : gs.nodes)
        for (size_t k = 1; k < n.inputs.size(); ++k)
          parameter = parameter || (n.op == "Resize" && n.inputs[k] == gs.inputs[i]);
      if (parameter) {
        in.kind = TensorKind::kConstant;
        in.shape = t.shape;
        in.owned = t.owned;
        in.data = in.owned.data();
        in.bytes = in.owned.size();
      } else {
        kept_inputs.push_back(gs.inputs[i]);
        feeds.push_back(std::move(t));
        feeds.back().data = feeds.back().owned.data();
      }
    }
    gs.inputs = kept_inputs;
    st = finish_conversion(&gs, nullptr);
    if (!st.ok()) {
      *why = st.message();
      return Outcome::kRejected;
    }
    if (gs.inputs.empty()) {
      *why = "no runtime input left after binding";
      return Outcome::kRejected;
    }
    Session s;
    st = s.load_graph(std::move(gs), SessionOptions());
    if (!st.ok()) {
      *why = st.message();
      return Outcome::kRejected;
    }
    for (size_t i = 0; i < feeds.size(); ++i) {
      st = s.set_input(i, feeds[i].dtype, feeds[i].shape, feeds[i].data);
      if (!st.ok()) {
        *why = st.message();
        return Outcome::kFailed;
      }
    }
    st = s.run();
    if (!st.ok()) {
      *why = "run: " + st.message();
      return Outcome::kFailed;
    }
    for (size_t i = 0; i < s.output_count(); ++i) {
      std::string tb;
      const std::string p = (set / ("output_" + std::to_string(i) + ".pb")).string();
      TensorInfo want;
      if (!read_text_file(p, &tb).ok() || !parse_onnx_tensor(tb, p, &want).ok()) {
        *why = "cannot read " + p;
        return Outcome::kFailed;
      }
      const TensorInfo& got = s.output_info(i);
      const std::string d = compare(want, got.dtype, got.shape, static_cast<const uint8_t*>(s.output_data(i)));
      if (!d.empty()) {
        *why = set.filename().string() + " output " + std::to_string(i) + ": " + d;
        return Outcome::kFailed;
      }
    }
  }
  return Outcome::kPassed;
}

TEST(OnnxConformance, NodeTestsOfAcceptedOpsPass) {
  if (!fs::is_directory(kNodeTests)) {
    if (require_data()) FAIL() << kNodeTests << " is missing (install libonnx-testdata)";
    GTEST_SKIP() << kNodeTests << " is missing (install libonnx-testdata)";
  }
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(kNodeTests))
    if (e.is_directory()) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  int passed = 0, failed = 0, unsupported = 0, rejected = 0;
  std::map<std::string, int> per_op_pass;
  for (const fs::path& d : dirs) {
    std::string why;
    switch (run_node_test(d, &why)) {
      case Outcome::kPassed: ++passed; break;
      case Outcome::kUnsupportedOp: ++unsupported; break;
      case Outcome::kRejected:
        ++rejected;
        std::printf("  rejected %s: %s\n", d.filename().c_str(), why.c_str());
        break;
      case Outcome::kFailed:
        ++failed;
        ADD_FAILURE() << d.filename() << ": " << why;
        break;
    }
  }
  std::printf("ONNX node tests: %d passed, %d failed, %d unsupported op, %d rejected by the converter (of %zu)\n",
              passed, failed, unsupported, rejected, dirs.size());
  EXPECT_EQ(failed, 0);
  EXPECT_GE(passed, 100) << "far fewer node tests ran than the accepted ops have";
}

}  // namespace
}  // namespace irtrack

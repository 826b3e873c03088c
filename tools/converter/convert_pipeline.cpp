// The conversion pipeline (see convert_pipeline.h).
#include "tools/converter/convert_pipeline.h"

#include "engine/graph/passes.h"
#include "engine/graph/shape_inference.h"
#include "engine/io/file_io.h"
#include "tools/converter/onnx_import.h"

namespace irtrack {

namespace {

// The metadata a model file carries so it can run without its ONNX: irtrack.* keys from
// models/export_onnx.py are kept; otherwise they are derived — the input size from the first
// input's shape, strides and class names from ultralytics' own keys ("stride", "names"),
// and ultralytics' preprocessing (channels as given, /255) as the normalisation.
void complete_metadata(Graph* g) {
  auto& m = g->metadata;
  auto set_default = [&](const char* key, const std::string& value) {
    if (!m.count(key) && !value.empty()) m[key] = value;
  };
  if (!g->inputs.empty()) {
    const auto& s = g->tensors[static_cast<size_t>(g->inputs[0])].shape;
    if (s.size() == 4) set_default("irtrack.input_size", std::to_string(s[3]) + "x" + std::to_string(s[2]));
  }
  set_default("irtrack.mean", "0,0,0");
  set_default("irtrack.std", "255,255,255");
  set_default("irtrack.channel_order", "as given");
  if (m.count("stride")) set_default("irtrack.strides", m["stride"]);
  if (m.count("names")) set_default("irtrack.names", m["names"]);
}

}  // namespace

Status finish_conversion(Graph* gp, ConvertReport* r) {
  Graph& g = *gp;
  ConvertReport local;
  if (!r) r = &local;
  // BatchNorm folding first, while Conv -> BatchNormalization pairs are as exported; a
  // BatchNormalization that follows no Conv stays and runs as its own op.
  Status st = fold_batchnorm(&g, &r->folded_batchnorms);
  if (st.ok()) st = fold_constants(&g, &r->folded_constants);
  if (st.ok()) st = fuse_silu(&g, &r->fused_silus);
  if (st.ok()) st = fuse_conv_activation(&g, &r->fused_activations);
  if (st.ok()) eliminate_dead(&g, &r->removed_nodes);
  if (st.ok()) st = infer_shapes(&g);
  if (st.ok()) complete_metadata(&g);
  return st;
}

Status convert_onnx_bytes(const std::string& bytes, const std::string& what, Graph* out, ConvertReport* r) {
  Graph g;
  IRTRACK_RETURN_IF_ERROR(import_onnx_bytes(bytes, what, &g));
  Status st = finish_conversion(&g, r);
  if (!st.ok()) return st.prefix(what);
  *out = std::move(g);
  return Status::Ok();
}

Status convert_onnx_file(const std::string& path, Graph* out, ConvertReport* report) {
  std::string bytes;
  IRTRACK_RETURN_IF_ERROR(read_text_file(path, &bytes));
  return convert_onnx_bytes(bytes, path, out, report);
}

}  // namespace irtrack

// The conversion pipeline (see convert_pipeline.h).
#include "tools/converter/convert_pipeline.h"

#include "engine/graph/passes.h"
#include "engine/graph/shape_inference.h"
#include "engine/io/file_io.h"
#include "tools/converter/onnx_import.h"

namespace irtrack {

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

// The conversion pipeline (see convert_pipeline.h).
#include "tools/converter/convert_pipeline.h"

#include "engine/graph/passes.h"
#include "engine/graph/shape_inference.h"
#include "engine/io/file_io.h"
#include "tools/converter/onnx_import.h"

namespace irtrack {

Status convert_onnx_bytes(const std::string& bytes, const std::string& what, Graph* out, ConvertReport* r) {
  Graph g;
  ConvertReport local;
  if (!r) r = &local;
  IRTRACK_RETURN_IF_ERROR(import_onnx_bytes(bytes, what, &g));
  // BatchNorm folding first: BatchNormalization is not a run-time op, so shape inference
  // (inside constant folding) must not meet one. Its weights may come from folded chains in
  // exotic exports; those are folded by a second round below.
  Status st = fold_batchnorm(&g, &r->folded_batchnorms);
  if (st.ok()) st = fold_constants(&g, &r->folded_constants);
  if (st.ok()) st = fuse_silu(&g, &r->fused_silus);
  if (st.ok()) st = fuse_conv_activation(&g, &r->fused_activations);
  if (st.ok()) eliminate_dead(&g, &r->removed_nodes);
  if (st.ok()) st = infer_shapes(&g);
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

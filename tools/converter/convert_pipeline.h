// The converter's pipeline from an ONNX file to a graph ready to write as a model file:
// import -> constant folding (with shape inference) -> BatchNorm folding -> SiLU recognition
// -> Conv + activation fusion -> dead-code elimination -> final shape inference -> the
// run-time metadata (irtrack.input_size, mean, std, channel_order, strides, names), derived
// from the model when the exporter did not write it.
#pragma once

#include <string>

#include "engine/graph/graph.h"
#include "kernels/common/status.h"

namespace irtrack {

struct ConvertReport {
  int folded_constants = 0, folded_batchnorms = 0, fused_silus = 0, fused_activations = 0, removed_nodes = 0;
};

// The stages after import, for a graph built or edited by the caller.
Status finish_conversion(Graph* g, ConvertReport* report);

Status convert_onnx_bytes(const std::string& bytes, const std::string& what, Graph* out, ConvertReport* report);
Status convert_onnx_file(const std::string& path, Graph* out, ConvertReport* report);

}  // namespace irtrack

// ONNX -> irtrack graph import (the first stage of `irtrack convert`; libonnx + protobuf,
// outside the core). It maps an ONNX model with static shapes onto the graph IR: inputs,
// outputs, initializers and Constant nodes as constants, nodes with their attributes, model
// metadata. Every op must be one the engine runs (an allowlist); anything else — an unknown
// op or domain, a symbolic dimension, an attribute kind the engine has no use for, an
// unsupported tensor type — is an error naming the op, the node or the tensor.
// The later stages (folding, fusion, shape inference) are in convert_pipeline.h.
#pragma once

#include <string>

#include "engine/graph/graph.h"
#include "kernels/common/status.h"

namespace irtrack {

Status import_onnx_bytes(const std::string& bytes, const std::string& what, Graph* out);
Status import_onnx_file(const std::string& path, Graph* out);

// The op types the converter accepts (ONNX default domain).
bool onnx_op_supported(const std::string& op);

// A serialised onnx.TensorProto (e.g. a node test's input_0.pb) as a constant tensor.
Status parse_onnx_tensor(const std::string& bytes, const std::string& what, TensorInfo* out);

}  // namespace irtrack

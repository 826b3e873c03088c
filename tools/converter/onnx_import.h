// ONNX -> irtrack graph import (the first stage of `irtrack convert`; libonnx + protobuf,
// outside the core). It maps an ONNX model with static shapes onto the graph IR: inputs,
// outputs, initializers and Constant nodes as constants, nodes with their attributes, model
// metadata. Every op must be one the engine runs (an allowlist); anything else — an unknown
// op or domain, a symbolic dimension, an attribute kind the engine has no use for, an
// unsupported tensor type — is an error naming the op, the node or the tensor.
// Not done yet (later stages of the converter): constant folding, BatchNorm folding,
// x*sigmoid(x) -> SiLU, shape inference.
#pragma once

#include <string>

#include "engine/graph/graph.h"
#include "kernels/common/status.h"

namespace irtrack {

Status import_onnx_bytes(const std::string& bytes, const std::string& what, Graph* out);
Status import_onnx_file(const std::string& path, Graph* out);

// The op types the converter accepts (ONNX default domain).
bool onnx_op_supported(const std::string& op);

}  // namespace irtrack

// A Slice node's constant starts / ends / axes / steps resolved against its input shape
// (ONNX's clamping rules): per input axis, the first index, the step and the output length.
// Shared by the Slice kernel and the load-time fusions that recognise slices.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/graph/graph.h"
#include "kernels/common/status.h"

namespace irtrack {

struct SlicePlan {
  std::vector<int64_t> start, step, len;  // per input axis
};

Status slice_plan(const Graph& g, const Node& n, SlicePlan* p);

}  // namespace irtrack

// Run-time fusion of a depthwise convolution with the 1x1 convolution that reads its output
// (the v11 head's class branch): with fast kernels and without --dump-all's kept
// intermediates, each such pair runs as one kernel at the depthwise node's step, the 1x1
// node's step does nothing, and the depthwise output gets no arena bytes. The graph itself is
// not changed (the reference kernels and the model file see both nodes); the bits are those
// of the two kernels one by one.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/graph/graph.h"
#include "engine/ops/op_registry.h"
#include "engine/runtime/memory_plan.h"

namespace irtrack {

struct FusedConvPair {
  int dw = -1, pw = -1;  // node indices
};

// Pairs where the depthwise Conv's output is read by exactly one node, the 1x1 Conv (as its
// input 0), is no graph output, and both are on their fast paths under `options`.
std::vector<FusedConvPair> find_depthwise_pointwise_pairs(const Graph& g, const KernelOptions& options);

// What each node step reads and writes once `pairs` are fused (for the memory plan and the
// executor): the depthwise step reads dw's x, weights, bias and pw's weights, bias (absent
// ones as -1) and writes pw's output; the 1x1 step reads and writes nothing.
std::vector<NodeIo> fused_node_io(const Graph& g, const std::vector<FusedConvPair>& pairs);

}  // namespace irtrack

// Run-time fusion of a depthwise convolution with the 1x1 convolution that reads its output
// (the v11 head's class branch), and of a second 1x1 that alone reads that 1x1's output (the
// branch's last, 256 -> 1 class map): with fast kernels and without --dump-all's kept
// intermediates, each such pair (or triple) runs as one kernel at the depthwise node's step,
// the 1x1 nodes' steps do nothing, and the depthwise output (and the middle 1x1's) gets no
// arena bytes. The graph itself is not changed (the reference kernels and the model file see
// every node); the bits are those of the kernels one by one.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/graph/graph.h"
#include "engine/ops/op_registry.h"
#include "engine/runtime/memory_plan.h"

namespace irtrack {

struct FusedConvPair {
  int dw = -1, pw = -1;  // node indices
  int after = -1;        // the second 1x1, or -1
};

// Pairs where the depthwise Conv's output is read by exactly one node, the 1x1 Conv (as its
// input 0), is no graph output, and both are on their fast paths under `options`; with
// `after` where the 1x1's output is in turn read only by another 1x1 Conv on its fast path.
std::vector<FusedConvPair> find_depthwise_pointwise_pairs(const Graph& g, const KernelOptions& options);

// What each node step reads and writes once `pairs` are fused (for the memory plan and the
// executor): the depthwise step reads dw's x, weights, bias and pw's weights, bias (absent
// ones as -1), with `after` also after's weights and bias, and writes pw's output (after's
// with `after`); the 1x1 steps read and write nothing.
std::vector<NodeIo> fused_node_io(const Graph& g, const std::vector<FusedConvPair>& pairs);

}  // namespace irtrack

// Run-time fusion of the detection head's DFL decoding: Reshape [B, S * R, A] -> [B, S, R, A],
// Transpose (0, 2, 1, 3), Softmax over the R bins, and the 1x1 Conv (R -> 1) that takes the
// expectation, run as one kernel (kernels/softmax/dfl_expectation.h) at the Conv's step. The
// reshaped, transposed and softmax tensors are never stored and get no arena bytes. With fast
// kernels and without --dump-all, like the other fusions; the bits are those of the separate
// nodes.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "engine/graph/graph.h"
#include "engine/ops/op_registry.h"
#include "engine/runtime/memory_plan.h"

namespace irtrack {

struct FusedDfl {
  int32_t x = -1;        // the Reshape's input [B, S * R, A]
  // When not empty (anchor_concat_fusion.h): x is never stored; the chain reads its anchors
  // from these pieces instead, one per head level, [1, S * R, H_i, W_i] each, the levels'
  // H_i * W_i anchors one after another along A (batch 1).
  std::vector<int32_t> pieces;
  int32_t weight = -1;   // the Conv's weights [1, R, 1, 1]
  int32_t bias = -1;     // its bias [1], or -1
  int32_t out = -1;      // the Conv's output [B, 1, S, A]
  int run_at = -1;       // the Conv node
  std::vector<int> silent;  // the Reshape, Transpose and Softmax nodes
};

// Every such chain in `g` whose intermediates are read only inside it (and are no graph
// outputs), float32, with at most kMaxDflBins bins and the Conv on the fast 1x1 path with no
// activation.
std::vector<FusedDfl> find_dfl_chains(const Graph& g, const KernelOptions& options);

// The step reads and writes of the fused chains (io holds one entry per node).
void apply_dfl_io(const std::vector<FusedDfl>& chains, std::vector<NodeIo>* io);

// The kernel of one chain: inputs x (or the pieces), weight, bias (or none); output out.
std::unique_ptr<OpKernel> create_dfl_kernel(const Graph& g, const FusedDfl& f);

}  // namespace irtrack

// Run-time fusion of the AFPN's ASFF weighted sums: Softmax over levels (axis 1), one Slice
// per level (channel i), Mul of each level's map by its slice, and a chain of Adds, run as one
// weighted-sum kernel (kernels/eltwise/weighted_sum.h) at the last Add's step. The slices,
// products and partial sums are never stored and get no arena bytes; the softmax output
// stays (the kernel reads it). With fast kernels and without --dump-all, like the depthwise +
// 1x1 fusion; the bits are those of the separate nodes.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "engine/graph/graph.h"
#include "engine/ops/op_registry.h"
#include "engine/runtime/memory_plan.h"
#include "kernels/eltwise/weighted_sum.h"

namespace irtrack {

struct FusedWeightedSum {
  int32_t weights = -1;             // the softmax output [B, K, H, W]
  std::vector<int32_t> x;           // the maps, in the Add chain's order
  std::vector<int64_t> channel;     // each map's weight channel (its Slice's index)
  int32_t out = -1;                 // the last Add's output
  int run_at = -1;                  // the last Add's node
  std::vector<int> silent;          // the Slice, Mul and earlier Add nodes
};

// Every ASFF pattern in `g` whose intermediate tensors are read only inside it (and are no
// graph outputs), with float32 maps of one shape and 2..kMaxWeightedTerms terms.
std::vector<FusedWeightedSum> find_weighted_sums(const Graph& g);

// The step reads and writes of the fused groups (io holds one entry per node).
void apply_weighted_sum_io(const std::vector<FusedWeightedSum>& sums, std::vector<NodeIo>* io);

// The kernel of one group: inputs x..., weights; output out.
std::unique_ptr<OpKernel> create_weighted_sum_kernel(const Graph& g, const FusedWeightedSum& f);

}  // namespace irtrack

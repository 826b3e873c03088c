// Run-time fusion of a residual Add into the convolution that makes one of its operands (the
// C3k2 / C3k bottlenecks' x + cv2(cv1(x)), the PSA block's two shortcuts): with fast kernels
// and without --dump-all's kept intermediates, the convolution writes the Add's output, each
// work item adding the residual to the rows it has just written (still in cache) instead of
// a second pass over the whole tensor; the Add's step does nothing and the convolution's own
// output gets no arena bytes. The graph is not changed; the bits are those of the two nodes
// (one IEEE addition per element, in the Add's operand order).
#pragma once

#include <vector>

#include "engine/graph/graph.h"
#include "engine/ops/op_registry.h"
#include "engine/runtime/memory_plan.h"

namespace irtrack {

struct FusedResidualAdd {
  int conv = -1, add = -1;     // node indices
  bool residual_first = false;  // the residual is the Add's input 0 (the Conv's output its input 1)
};

// Adds of two float32 tensors of the output's shape where one operand is the output of a Conv
// on a fast path that only this Add reads (no graph output), and the other, the residual, is
// ready before that Conv runs (made by an earlier node, a graph input or a constant). `io`
// (one entry per node, after the other fusions) excludes nodes already fused elsewhere.
std::vector<FusedResidualAdd> find_residual_adds(const Graph& g, const KernelOptions& options,
                                                 const std::vector<NodeIo>& io);

// The Conv step reads its x, weights, bias (-1 when absent) and the residual, and writes the
// Add's output; the Add's step reads and writes nothing.
void apply_residual_add_io(const Graph& g, const std::vector<FusedResidualAdd>& adds, std::vector<NodeIo>* io);

}  // namespace irtrack

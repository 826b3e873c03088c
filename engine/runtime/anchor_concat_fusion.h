// Run-time fusion of the detection head's anchor concatenation. Per head level i the graph
// concatenates the box map b_i [1, S * R, H_i, W_i] and the class map c_i [1, K, H_i, W_i]
// along the channels, reshapes that to [1, S * R + K, H_i * W_i], concatenates the levels
// along the anchors (A = the sum of H_i * W_i) and splits the result back into boxes
// [1, S * R, A] and classes [1, K, A]. The anchor Concat is not contiguous in its output, so
// it copied every box value (7 MB at 640x512, hidden 256: 0.44-0.55 ms a run, on one
// thread at any thread count). Where the boxes are read only by a fused DFL chain (dfl_fusion.h),
// that chain reads each level's box map where its convolution wrote it instead, and only the
// class maps are copied, into the Split's class output (K x A floats). The level Concats,
// Reshapes, the anchor Concat and the boxes tensor are never stored. With fast kernels and
// without --dump-all, like the other fusions; the bits are those of the separate nodes (the
// DFL's result per anchor depends on that anchor's values only).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "engine/graph/graph.h"
#include "engine/ops/op_registry.h"
#include "engine/runtime/dfl_fusion.h"
#include "engine/runtime/memory_plan.h"

namespace irtrack {

struct FusedAnchorConcat {
  std::vector<int32_t> classes;  // c_i, one per level in the anchor Concat's order
  int32_t class_out = -1;        // the Split's class output [1, K, A]
  int run_at = -1;               // the Split node: it copies the class maps
  std::vector<int> silent;       // the level Concats and Reshapes, the anchor Concat
  size_t dfl = 0;                // the chain (in find_dfl_chains' list) that reads the boxes
};

// Every such pattern in `g` (batch 1, float32, two or more levels, every intermediate read
// only inside it) whose boxes feed one of `dfl`'s chains; sets that chain's pieces to the
// levels' box maps.
std::vector<FusedAnchorConcat> find_anchor_concats(const Graph& g, std::vector<FusedDfl>* dfl);

// The step reads and writes of the fused patterns (io holds one entry per node; apply before
// apply_dfl_io, which gives the chains' steps their pieces).
void apply_anchor_concat_io(const std::vector<FusedAnchorConcat>& found, std::vector<NodeIo>* io);

// The class maps' copy at the Split's step: inputs c_i, output class_out.
std::unique_ptr<OpKernel> create_anchor_class_concat_kernel();

}  // namespace irtrack

// The static memory plan: every non-constant tensor (graph inputs and outputs included) gets an
// offset in one arena. A tensor lives from the step that writes it (graph inputs: before the
// first node) to the last step that reads it (graph inputs and outputs: to the end, so inputs
// survive for the next run and outputs until read); tensors whose
// lifetimes are disjoint may share bytes. Placement is greedy by size (largest first, each at
// the lowest 64-byte aligned offset that overlaps no live-interval neighbour), as TFLite's
// arena planner does. In-place ops (OpDef::inplace: elementwise ops, activations, reshapes)
// let their output take over an input that dies at that node, so the pair is one block and
// a reshape's copy disappears. View ops (OpDef::views: Split, contiguous Slices, Concat) place
// their pieces inside the whole, so their copies disappear too. `share = false` gives every
// tensor its own bytes (for --dump-all).
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/graph/graph.h"

namespace irtrack {

constexpr size_t kArenaAlignment = 64;

struct MemoryPlan {
  std::vector<int64_t> offset;  // per tensor; -1 for constants and unused tensors
  size_t arena_bytes = 0;       // the peak: bytes the arena needs
  size_t unshared_bytes = 0;    // what the same tensors would take without sharing
  int in_place = 0;             // outputs that took over their input's bytes (in-place ops)
  int views = 0;                // Split / Slice outputs, Concat inputs placed inside their whole
  size_t live_peak_bytes = 0;   // the most bytes live at one step (no placement needs less)
  int live_peak_step = -1;      // that step's node index (-1: before the first node)
};

// What one node step reads and writes, where the executor differs from the graph's nodes
// (fused kernels: engine/runtime/conv_fusion.h).
struct NodeIo {
  std::vector<int32_t> inputs, outputs;  // -1 entries are ignored
};

// A fused group's steps: the `silent` nodes read and write nothing, node `run_at` reads
// `inputs` and writes `outputs` (the load-time fusions' apply_*_io).
inline void set_fused_io(const std::vector<int>& silent, int run_at, std::vector<int32_t> inputs,
                         std::vector<int32_t> outputs, std::vector<NodeIo>* io) {
  for (int s : silent) (*io)[static_cast<size_t>(s)] = NodeIo();
  NodeIo& r = (*io)[static_cast<size_t>(run_at)];
  r.inputs = std::move(inputs);
  r.outputs = std::move(outputs);
}

// `io`, when given, replaces each node's inputs and outputs (one entry per node).
MemoryPlan plan_memory(const Graph& g, bool share, const std::vector<NodeIo>* io = nullptr);

}  // namespace irtrack

// Greedy-by-size arena planning (see memory_plan.h).
#include "engine/runtime/memory_plan.h"

#include <algorithm>

#include "engine/ops/op_registry.h"

namespace irtrack {
namespace {

size_t align_up(size_t n) { return (n + kArenaAlignment - 1) / kArenaAlignment * kArenaAlignment; }

}  // namespace

MemoryPlan plan_memory(const Graph& g, bool share, const std::vector<NodeIo>* io) {
  const size_t nt = g.tensors.size();
  const int end = static_cast<int>(g.nodes.size());
  std::vector<int> first(nt, end + 1), last(nt, -2);
  for (int32_t id : g.inputs) first[static_cast<size_t>(id)] = last[static_cast<size_t>(id)] = -1;
  for (int k = 0; k < end; ++k) {
    const Node& n = g.nodes[static_cast<size_t>(k)];
    const std::vector<int32_t>& outs = io ? (*io)[static_cast<size_t>(k)].outputs : n.outputs;
    const std::vector<int32_t>& ins = io ? (*io)[static_cast<size_t>(k)].inputs : n.inputs;
    for (int32_t id : outs) {
      if (id < 0) continue;
      first[static_cast<size_t>(id)] = std::min(first[static_cast<size_t>(id)], k);
      last[static_cast<size_t>(id)] = std::max(last[static_cast<size_t>(id)], k);
    }
    for (int32_t id : ins)
      if (id >= 0) last[static_cast<size_t>(id)] = std::max(last[static_cast<size_t>(id)], k);
  }
  // Inputs live to the end too: run() may be called again without setting them again.
  for (int32_t id : g.inputs) last[static_cast<size_t>(id)] = end;
  for (int32_t id : g.outputs) last[static_cast<size_t>(id)] = end;

  MemoryPlan plan;
  plan.offset.assign(nt, -1);
  std::vector<size_t> bytes(nt, 0);
  std::vector<char> stored(nt, 0);
  for (size_t i = 0; i < nt; ++i) {
    const TensorInfo& t = g.tensors[i];
    if (t.kind == TensorKind::kConstant || last[i] == -2) continue;
    bytes[i] = align_up(std::max<size_t>(static_cast<size_t>(t.count()) * dtype_size(t.dtype), 1));
    plan.unshared_bytes += bytes[i];
    stored[i] = 1;
  }
  // In-place ops: the output joins the group of the input it may overwrite when that input
  // dies at this node (graph inputs never: the next run reads them again). A group is a chain
  // of tensors whose lifetimes meet at one node each, placed as one block.
  std::vector<size_t> group(nt);
  for (size_t i = 0; i < nt; ++i) group[i] = i;
  std::vector<char> is_input(nt, 0);
  for (int32_t id : g.inputs) is_input[static_cast<size_t>(id)] = 1;
  for (int k = 0; share && k < end; ++k) {
    const Node& n = g.nodes[static_cast<size_t>(k)];
    if (io && ((*io)[static_cast<size_t>(k)].inputs != n.inputs || (*io)[static_cast<size_t>(k)].outputs != n.outputs))
      continue;  // a fused step: not the node's own kernel
    const OpDef* d = find_op(n.op);
    if (!d || !d->inplace || n.outputs.size() != 1) continue;
    const int i = d->inplace(g, n);
    if (i < 0 || static_cast<size_t>(i) >= n.inputs.size() || n.inputs[static_cast<size_t>(i)] < 0) continue;
    const size_t a = static_cast<size_t>(n.inputs[static_cast<size_t>(i)]), o = static_cast<size_t>(n.outputs[0]);
    if (!stored[a] || !stored[o] || is_input[a] || last[a] != k || bytes[a] != bytes[o]) continue;
    group[o] = group[a];
    ++plan.in_place;
  }
  // Groups: interval and size over their members.
  std::vector<int> gfirst(nt, end + 1), glast(nt, -2);
  std::vector<size_t> gbytes(nt, 0), order;
  for (size_t i = 0; i < nt; ++i) {
    if (!stored[i]) continue;
    const size_t r = group[i];
    if (r == i) order.push_back(i);
    gfirst[r] = std::min(gfirst[r], first[i]);
    glast[r] = std::max(glast[r], last[i]);
    gbytes[r] = std::max(gbytes[r], bytes[i]);
  }
  // Largest first; ties by first use, then by number, so the plan is deterministic.
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (gbytes[a] != gbytes[b]) return gbytes[a] > gbytes[b];
    return gfirst[a] < gfirst[b];
  });
  std::vector<size_t> placed;
  for (size_t i : order) {
    size_t at = 0;
    if (share) {
      // Live neighbours sorted by offset; take the first gap that fits.
      std::vector<std::pair<size_t, size_t>> busy;
      for (size_t j : placed)
        if (gfirst[j] <= glast[i] && gfirst[i] <= glast[j])
          busy.emplace_back(static_cast<size_t>(plan.offset[j]), static_cast<size_t>(plan.offset[j]) + gbytes[j]);
      std::sort(busy.begin(), busy.end());
      for (const auto& b : busy) {
        if (at + gbytes[i] <= b.first) break;
        at = std::max(at, b.second);
      }
    } else {
      at = plan.arena_bytes;
    }
    plan.offset[i] = static_cast<int64_t>(at);
    plan.arena_bytes = std::max(plan.arena_bytes, at + gbytes[i]);
    placed.push_back(i);
  }
  for (size_t i = 0; i < nt; ++i)
    if (stored[i]) plan.offset[i] = plan.offset[group[i]];
  // The lower bound any placement has: the most bytes live at one step.
  for (int k = -1; k <= end; ++k) {
    size_t live = 0;
    for (size_t r : order)
      if (gfirst[r] <= k && k <= glast[r]) live += gbytes[r];
    if (live > plan.live_peak_bytes) {
      plan.live_peak_bytes = live;
      plan.live_peak_step = k;
    }
  }
  return plan;
}

}  // namespace irtrack

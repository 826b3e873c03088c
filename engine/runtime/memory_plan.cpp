// Greedy-by-size arena planning (see memory_plan.h).
#include "engine/runtime/memory_plan.h"

#include <algorithm>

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
  std::vector<size_t> order, bytes(nt, 0);
  for (size_t i = 0; i < nt; ++i) {
    const TensorInfo& t = g.tensors[i];
    if (t.kind == TensorKind::kConstant || last[i] == -2) continue;
    bytes[i] = align_up(std::max<size_t>(static_cast<size_t>(t.count()) * dtype_size(t.dtype), 1));
    plan.unshared_bytes += bytes[i];
    order.push_back(i);
  }
  // Largest first; ties by first use, then by number, so the plan is deterministic.
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (bytes[a] != bytes[b]) return bytes[a] > bytes[b];
    return first[a] < first[b];
  });
  std::vector<size_t> placed;
  for (size_t i : order) {
    size_t at = 0;
    if (share) {
      // Live neighbours sorted by offset; take the first gap that fits.
      std::vector<std::pair<size_t, size_t>> busy;
      for (size_t j : placed)
        if (first[j] <= last[i] && first[i] <= last[j])
          busy.emplace_back(static_cast<size_t>(plan.offset[j]), static_cast<size_t>(plan.offset[j]) + bytes[j]);
      std::sort(busy.begin(), busy.end());
      for (const auto& b : busy) {
        if (at + bytes[i] <= b.first) break;
        at = std::max(at, b.second);
      }
    } else {
      at = plan.arena_bytes;
    }
    plan.offset[i] = static_cast<int64_t>(at);
    plan.arena_bytes = std::max(plan.arena_bytes, at + bytes[i]);
    placed.push_back(i);
  }
  return plan;
}

}  // namespace irtrack

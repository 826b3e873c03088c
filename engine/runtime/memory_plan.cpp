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
  std::vector<int64_t> raw(nt, 0);  // exact bytes (bytes: rounded up to the alignment)
  std::vector<char> stored(nt, 0);
  for (size_t i = 0; i < nt; ++i) {
    const TensorInfo& t = g.tensors[i];
    if (t.kind == TensorKind::kConstant || last[i] == -2) continue;
    raw[i] = t.count() * static_cast<int64_t>(dtype_size(t.dtype));
    bytes[i] = align_up(std::max<size_t>(static_cast<size_t>(raw[i]), 1));
    plan.unshared_bytes += bytes[i];
    stored[i] = 1;
  }
  // Aliases form a forest: parent[t] >= 0 puts t's bytes at byte rel[t] inside its parent's.
  // View links (Split and contiguous Slice outputs inside their input, Concat inputs inside
  // their output) and in-place links (an output over the input that dies at its node, rel 0)
  // both join a group; a group is placed as one block, live over the union of its members'
  // lifetimes.
  std::vector<int64_t> parent(nt, -1), rel(nt, 0);
  std::vector<char> has_children(nt, 0), view_link(nt, 0), is_input(nt, 0);
  for (int32_t id : g.inputs) is_input[static_cast<size_t>(id)] = 1;
  const auto root_of = [&](size_t t, int64_t* off) {
    int64_t o = 0;
    for (; parent[t] >= 0; t = static_cast<size_t>(parent[t])) o += rel[t];
    *off = o;
    return t;
  };
  const auto fresh = [&](int32_t t) { return t >= 0 && stored[static_cast<size_t>(t)] && parent[static_cast<size_t>(t)] < 0 && !has_children[static_cast<size_t>(t)]; };
  const auto link = [&](size_t child, size_t to, int64_t at, bool view) {
    parent[child] = static_cast<int64_t>(to);
    rel[child] = at;
    view_link[child] = view;
    has_children[to] = 1;
  };
  for (int k = 0; share && k < end; ++k) {
    const Node& n = g.nodes[static_cast<size_t>(k)];
    if (io && ((*io)[static_cast<size_t>(k)].inputs != n.inputs || (*io)[static_cast<size_t>(k)].outputs != n.outputs))
      continue;  // a fused step: not the node's own kernel
    const OpDef* d = find_op(n.op);
    if (!d) continue;
    ViewSpec v;
    if (d->views && d->views(g, n, &v)) {
      if (!v.inputs_in_output) {
        // Split, Slice: each fresh output becomes a piece of the input.
        const int32_t x = n.inputs.empty() ? -1 : n.inputs[0];
        if (x < 0 || !stored[static_cast<size_t>(x)]) continue;
        for (size_t j = 0; j < n.outputs.size() && j < v.offsets.size(); ++j)
          if (fresh(n.outputs[j])) {
            link(static_cast<size_t>(n.outputs[j]), static_cast<size_t>(x), v.offsets[j], true);
            ++plan.views;
          }
        continue;
      }
      // Concat: every input's group root goes where that input's slice of the output begins,
      // if all fit, none overlap and shared roots agree; else the copies stay.
      const int32_t o = n.outputs.empty() ? -1 : n.outputs[0];
      if (!fresh(o) || v.offsets.size() != n.inputs.size()) continue;
      std::vector<std::pair<size_t, int64_t>> roots;  // root, its byte offset in o
      bool ok = true;
      for (size_t i = 0; ok && i < n.inputs.size(); ++i) {
        const int32_t t = n.inputs[i];
        if (t < 0 || !stored[static_cast<size_t>(t)]) {
          ok = false;
          break;
        }
        int64_t in_root = 0;
        const size_t r = root_of(static_cast<size_t>(t), &in_root);
        const int64_t at = v.offsets[i] - in_root;
        if (is_input[r] || r == static_cast<size_t>(o) || at < 0 || at + raw[r] > raw[static_cast<size_t>(o)]) ok = false;
        for (const auto& q : roots)
          if (q.first == r && q.second != at) ok = false;
        if (ok && std::none_of(roots.begin(), roots.end(), [&](const auto& q) { return q.first == r; })) roots.emplace_back(r, at);
      }
      for (size_t a = 0; ok && a < roots.size(); ++a)
        for (size_t b = 0; b < a; ++b)
          if (roots[a].second < roots[b].second + raw[roots[b].first] && roots[b].second < roots[a].second + raw[roots[a].first])
            ok = false;
      if (!ok) continue;
      for (const auto& q : roots) link(q.first, static_cast<size_t>(o), q.second, true);
      plan.views += static_cast<int>(n.inputs.size());
      continue;
    }
    // In-place: the output joins the group of the input it may overwrite when that input dies
    // here (graph inputs never: the next run reads them again), if nothing else lives in those
    // bytes: no view link above the input, and no piece inside it still alive at this node.
    if (!d->inplace || n.outputs.size() != 1 || !fresh(n.outputs[0])) continue;
    const int i = d->inplace(g, n);
    if (i < 0 || static_cast<size_t>(i) >= n.inputs.size() || n.inputs[static_cast<size_t>(i)] < 0) continue;
    const size_t a = static_cast<size_t>(n.inputs[static_cast<size_t>(i)]), o = static_cast<size_t>(n.outputs[0]);
    if (!stored[a] || is_input[a] || last[a] != k || bytes[a] != bytes[o]) continue;
    bool under_view = false;
    for (size_t t = a; parent[t] >= 0; t = static_cast<size_t>(parent[t])) under_view = under_view || view_link[t];
    if (under_view) continue;
    // Pieces placed inside a (Concat inputs, Split / Slice outputs) must all be dead before this
    // node: then the bytes hold only a, read here for the last time (a Concat output reshaped).
    bool piece_alive = false;
    for (size_t t = 0; has_children[a] && t < nt && !piece_alive; ++t) {
      if (t == a || !stored[t] || last[t] < k) continue;
      for (size_t u = t; parent[u] >= 0; u = static_cast<size_t>(parent[u]))
        if (static_cast<size_t>(parent[u]) == a) piece_alive = true;
    }
    if (piece_alive) continue;
    link(o, a, 0, false);
    ++plan.in_place;
  }
  std::vector<size_t> group(nt);
  std::vector<int64_t> group_off(nt, 0);
  for (size_t i = 0; i < nt; ++i) group[i] = stored[i] ? root_of(i, &group_off[i]) : i;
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
    if (stored[i]) plan.offset[i] = plan.offset[group[i]] + group_off[i];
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

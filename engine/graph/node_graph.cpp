// One node as a graph of its own (see node_graph.h).
#include "engine/graph/node_graph.h"

#include <cstring>
#include <map>
#include <string>

namespace irtrack {

Status node_graph(const Graph& g, size_t node, Graph* out) {
  if (node >= g.nodes.size())
    return Status::Error("node " + std::to_string(node) + " is out of range (the graph has " +
                         std::to_string(g.nodes.size()) + " nodes)");
  const Node& src = g.nodes[node];
  Graph r;
  std::map<int32_t, int32_t> id;  // source tensor -> new tensor (a tensor read twice appears once)
  const auto copy_tensor = [&](int32_t t, TensorKind kind) -> Status {
    if (t < 0 || static_cast<size_t>(t) >= g.tensors.size())
      return Status::Error("node '" + src.name + "' reads tensor " + std::to_string(t) + ", which does not exist");
    if (id.count(t)) return Status::Ok();
    const TensorInfo& s = g.tensors[static_cast<size_t>(t)];
    TensorInfo d;
    d.name = s.name;
    d.dtype = s.dtype;
    d.shape = s.shape;
    d.kind = s.kind == TensorKind::kConstant ? TensorKind::kConstant : kind;
    if (d.kind == TensorKind::kConstant) {
      if (s.data == nullptr && s.bytes > 0) return Status::Error("constant '" + s.name + "' has no bytes");
      d.owned.resize(s.bytes);
      if (s.bytes > 0) std::memcpy(d.owned.data(), s.data, s.bytes);
      d.data = d.owned.data();
      d.bytes = d.owned.size();
    }
    const int32_t n = r.add_tensor(std::move(d));
    id[t] = n;
    if (r.tensors[static_cast<size_t>(n)].kind == TensorKind::kInput) r.inputs.push_back(n);
    if (r.tensors[static_cast<size_t>(n)].kind == TensorKind::kOutput) r.outputs.push_back(n);
    return Status::Ok();
  };
  Node n = src;
  for (int32_t& t : n.inputs) {
    if (t < 0) continue;  // an omitted optional input stays omitted
    IRTRACK_RETURN_IF_ERROR(copy_tensor(t, TensorKind::kInput));
    t = id[t];
  }
  for (int32_t& t : n.outputs) {
    if (t < 0) continue;
    if (id.count(t)) return Status::Error("node '" + src.name + "' writes a tensor it also reads");
    IRTRACK_RETURN_IF_ERROR(copy_tensor(t, TensorKind::kOutput));
    t = id[t];
  }
  r.nodes.push_back(std::move(n));
  *out = std::move(r);
  return Status::Ok();
}

}  // namespace irtrack

// Shape inference, constant folding and dead-code elimination (see shape_inference.h).
#include "engine/graph/shape_inference.h"

#include <memory>
#include <vector>

#include "engine/ops/op_registry.h"
#include "engine/ops/op_support.h"

namespace irtrack {
namespace {

// Infers node `n`'s outputs and writes them into the graph (checking any shape already set).
Status infer_node(Graph* g, const Node& n, std::vector<TensorType>* types) {
  const OpDef* def = find_op(n.op);
  if (!def) return Status::Error("unsupported op '" + n.op + "' in node '" + n.name + "'");
  for (int32_t id : n.inputs)
    if (id >= static_cast<int32_t>(g->tensors.size())) return node_error(n, "input tensor number out of range");
  IRTRACK_RETURN_IF_ERROR(def->infer(*g, n, types));
  if (types->size() != n.outputs.size()) return node_error(n, "output count differs from the op's");
  for (size_t i = 0; i < n.outputs.size(); ++i) {
    TensorInfo& t = g->tensors[static_cast<size_t>(n.outputs[i])];
    const TensorType& inferred = (*types)[i];
    const bool declared = t.kind == TensorKind::kOutput || !t.shape.empty();
    if (declared && (t.shape != inferred.shape || t.dtype != inferred.dtype) && !(t.shape.empty() && inferred.shape.empty()))
      return node_error(n, "output '" + t.name + "' is declared " + dtype_name(t.dtype) + shape_text(t.shape) +
                               " but computes to " + dtype_name(inferred.dtype) + shape_text(inferred.shape));
    t.shape = inferred.shape;
    t.dtype = inferred.dtype;
  }
  return Status::Ok();
}

}  // namespace

Status infer_shapes(Graph* g) {
  std::vector<TensorType> types;
  for (const Node& n : g->nodes) IRTRACK_RETURN_IF_ERROR(infer_node(g, n, &types));
  return Status::Ok();
}

Status fold_constants(Graph* g, int* folded) {
  *folded = 0;
  std::vector<bool> is_output(g->tensors.size(), false);
  for (int32_t id : g->outputs) is_output[static_cast<size_t>(id)] = true;
  std::vector<Node> kept;
  std::vector<TensorType> types;
  ThreadPool serial(1);
  for (Node& n : g->nodes) {
    IRTRACK_RETURN_IF_ERROR(infer_node(g, n, &types));
    bool all_const = true, writes_output = false;
    for (int32_t id : n.inputs)
      if (id >= 0 && g->tensors[static_cast<size_t>(id)].kind != TensorKind::kConstant) all_const = false;
    for (int32_t id : n.outputs) writes_output = writes_output || is_output[static_cast<size_t>(id)];
    if ((!all_const && n.op != "Shape") || writes_output) {
      kept.push_back(std::move(n));
      continue;
    }
    std::unique_ptr<OpKernel> kernel;
    IRTRACK_RETURN_IF_ERROR(find_op(n.op)->create(*g, n, KernelOptions(), &kernel));  // folding: reference
    std::vector<TensorRef> in(n.inputs.size()), out(n.outputs.size());
    for (size_t i = 0; i < n.inputs.size(); ++i) {
      if (n.inputs[i] < 0) continue;
      const TensorInfo& t = g->tensors[static_cast<size_t>(n.inputs[i])];
      in[i].dtype = t.dtype;
      IRTRACK_RETURN_IF_ERROR(to_nd(n, t.shape, &in[i].shape));
      in[i].data = const_cast<uint8_t*>(t.data);  // kernels never write their inputs
    }
    for (size_t i = 0; i < n.outputs.size(); ++i) {
      TensorInfo& t = g->tensors[static_cast<size_t>(n.outputs[i])];
      t.owned.assign(static_cast<size_t>(t.count()) * dtype_size(t.dtype) + 1, 0);  // +1: never a null pointer
      t.data = t.owned.data();
      t.bytes = t.owned.size() - 1;
      out[i].dtype = t.dtype;
      IRTRACK_RETURN_IF_ERROR(to_nd(n, t.shape, &out[i].shape));
      out[i].data = t.owned.data();
    }
    IRTRACK_RETURN_IF_ERROR(kernel->run(in.data(), in.size(), out.data(), out.size(), &serial).prefix("folding"));
    for (int32_t id : n.outputs) g->tensors[static_cast<size_t>(id)].kind = TensorKind::kConstant;
    ++*folded;
  }
  g->nodes.swap(kept);
  int removed = 0;
  eliminate_dead(g, &removed);
  return Status::Ok();
}

void eliminate_dead(Graph* g, int* removed_nodes) {
  *removed_nodes = 0;
  // Nodes, last to first: live if any output is read by a live node or is a graph output.
  std::vector<bool> read(g->tensors.size(), false);
  for (int32_t id : g->outputs) read[static_cast<size_t>(id)] = true;
  std::vector<bool> live(g->nodes.size(), false);
  for (size_t k = g->nodes.size(); k-- > 0;) {
    const Node& n = g->nodes[k];
    for (int32_t id : n.outputs) live[k] = live[k] || read[static_cast<size_t>(id)];
    if (!live[k]) continue;
    for (int32_t id : n.inputs)
      if (id >= 0) read[static_cast<size_t>(id)] = true;
  }
  std::vector<Node> nodes;
  for (size_t k = 0; k < g->nodes.size(); ++k) {
    if (live[k]) nodes.push_back(std::move(g->nodes[k]));
    else ++*removed_nodes;
  }
  g->nodes.swap(nodes);
  // Renumber the tensors still referred to.
  std::vector<bool> used(g->tensors.size(), false);
  for (int32_t id : g->inputs) used[static_cast<size_t>(id)] = true;
  for (int32_t id : g->outputs) used[static_cast<size_t>(id)] = true;
  for (const Node& n : g->nodes) {
    for (int32_t id : n.inputs) if (id >= 0) used[static_cast<size_t>(id)] = true;
    for (int32_t id : n.outputs) used[static_cast<size_t>(id)] = true;
  }
  std::vector<int32_t> remap(g->tensors.size(), -1);
  std::vector<TensorInfo> tensors;
  for (size_t i = 0; i < g->tensors.size(); ++i) {
    if (!used[i]) continue;
    remap[i] = static_cast<int32_t>(tensors.size());
    tensors.push_back(std::move(g->tensors[i]));
    // A moved vector keeps its buffer, so data still points at the owned bytes.
  }
  g->tensors.swap(tensors);
  auto fix = [&](std::vector<int32_t>& ids) {
    for (int32_t& id : ids)
      if (id >= 0) id = remap[static_cast<size_t>(id)];
  };
  fix(g->inputs);
  fix(g->outputs);
  for (Node& n : g->nodes) {
    fix(n.inputs);
    fix(n.outputs);
  }
}

}  // namespace irtrack

// Residual Add fusion at load time (see residual_fusion.h).
#include "engine/runtime/residual_fusion.h"

#include "engine/ops/conv_layers.h"
#include "engine/runtime/tensor_uses.h"

namespace irtrack {
namespace {

bool unfused(const Graph& g, const std::vector<NodeIo>& io, int k) {
  const Node& n = g.nodes[static_cast<size_t>(k)];
  return io[static_cast<size_t>(k)].inputs == n.inputs && io[static_cast<size_t>(k)].outputs == n.outputs;
}

}  // namespace

std::vector<FusedResidualAdd> find_residual_adds(const Graph& g, const KernelOptions& options,
                                                 const std::vector<NodeIo>& io) {
  const TensorUses uses(g);
  std::vector<FusedResidualAdd> adds;
  for (size_t a = 0; a < g.nodes.size(); ++a) {
    const Node& add = g.nodes[a];
    if (add.op != "Add" || add.inputs.size() != 2 || add.outputs.size() != 1 || !unfused(g, io, static_cast<int>(a)))
      continue;
    const TensorInfo& out = g.tensors[static_cast<size_t>(add.outputs[0])];
    bool same = out.dtype == DType::kFloat32 && out.shape.size() == 4;
    for (int32_t id : add.inputs) {
      if (id < 0) {
        same = false;
        continue;
      }
      const TensorInfo& t = g.tensors[static_cast<size_t>(id)];
      same = same && t.dtype == DType::kFloat32 && t.shape == out.shape;
    }
    if (!same) continue;
    // Of two candidate Convs, the later one: the other's output is then ready at its step.
    int best = -1, conv_side = -1;
    for (int side = 0; side < 2; ++side) {
      const int k = uses.single_use_producer(add.inputs[static_cast<size_t>(side)]);
      if (k < 0 || k <= best) continue;
      const Node& conv = g.nodes[static_cast<size_t>(k)];
      if (conv.op != "Conv" || conv.outputs.size() != 1 || !unfused(g, io, k) ||
          conv_node_path(g, conv, options) == ConvPath::kReference)
        continue;
      const int residual_maker = uses.producer[static_cast<size_t>(add.inputs[static_cast<size_t>(1 - side)])];
      if (residual_maker >= k) continue;  // made after the Conv runs
      best = k;
      conv_side = side;
    }
    if (best >= 0) adds.push_back({best, static_cast<int>(a), conv_side == 1});
  }
  return adds;
}

void apply_residual_add_io(const Graph& g, const std::vector<FusedResidualAdd>& adds, std::vector<NodeIo>* io) {
  for (const FusedResidualAdd& f : adds) {
    const Node& conv = g.nodes[static_cast<size_t>(f.conv)];
    const Node& add = g.nodes[static_cast<size_t>(f.add)];
    NodeIo& step = (*io)[static_cast<size_t>(f.conv)];
    step.inputs = {conv.inputs[0], conv.inputs[1], conv.inputs.size() > 2 ? conv.inputs[2] : -1,
                   add.inputs[f.residual_first ? 0 : 1]};
    step.outputs = add.outputs;
    (*io)[static_cast<size_t>(f.add)] = NodeIo();
  }
}

}  // namespace irtrack

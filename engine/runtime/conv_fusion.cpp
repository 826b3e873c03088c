// Depthwise + 1x1 fusion at load time (see conv_fusion.h).
#include "engine/runtime/conv_fusion.h"

#include "engine/ops/conv_layers.h"
#include "engine/runtime/tensor_uses.h"

namespace irtrack {

std::vector<FusedConvPair> find_depthwise_pointwise_pairs(const Graph& g, const KernelOptions& options) {
  const TensorUses uses(g);
  std::vector<FusedConvPair> pairs;
  for (size_t j = 0; j < g.nodes.size(); ++j) {
    const Node& pw = g.nodes[j];
    if (pw.op != "Conv" || pw.inputs.empty() || pw.inputs[0] < 0) continue;
    const int k = uses.single_use_producer(pw.inputs[0]);
    if (k < 0 || g.nodes[static_cast<size_t>(k)].outputs.size() != 1) continue;
    const Node& dw = g.nodes[static_cast<size_t>(k)];
    if (conv_node_path(g, pw, options) != ConvPath::kPointwise || conv_node_path(g, dw, options) != ConvPath::kDepthwise)
      continue;
    pairs.push_back({k, static_cast<int>(j)});
  }
  // A 1x1 reading only a pair's 1x1 output runs in the same pass.
  for (size_t j = 0; j < g.nodes.size(); ++j) {
    const Node& after = g.nodes[j];
    if (after.op != "Conv" || after.inputs.empty() || after.inputs[0] < 0) continue;
    const int k = uses.single_use_producer(after.inputs[0]);
    if (k < 0 || conv_node_path(g, after, options) != ConvPath::kPointwise) continue;
    for (FusedConvPair& p : pairs)
      if (p.pw == k && p.after < 0 && g.nodes[static_cast<size_t>(k)].outputs.size() == 1) p.after = static_cast<int>(j);
  }
  return pairs;
}

std::vector<NodeIo> fused_node_io(const Graph& g, const std::vector<FusedConvPair>& pairs) {
  std::vector<NodeIo> io(g.nodes.size());
  for (size_t k = 0; k < g.nodes.size(); ++k) {
    io[k].inputs = g.nodes[k].inputs;
    io[k].outputs = g.nodes[k].outputs;
  }
  const auto input_or_none = [](const Node& n, size_t i) { return i < n.inputs.size() ? n.inputs[i] : -1; };
  for (const FusedConvPair& p : pairs) {
    const Node& dw = g.nodes[static_cast<size_t>(p.dw)];
    const Node& pw = g.nodes[static_cast<size_t>(p.pw)];
    io[static_cast<size_t>(p.dw)].inputs = {dw.inputs[0], dw.inputs[1], input_or_none(dw, 2), pw.inputs[1],
                                            input_or_none(pw, 2)};
    io[static_cast<size_t>(p.dw)].outputs = pw.outputs;
    io[static_cast<size_t>(p.pw)] = NodeIo();
    if (p.after >= 0) {
      const Node& after = g.nodes[static_cast<size_t>(p.after)];
      io[static_cast<size_t>(p.dw)].inputs.push_back(after.inputs[1]);
      io[static_cast<size_t>(p.dw)].inputs.push_back(input_or_none(after, 2));
      io[static_cast<size_t>(p.dw)].outputs = after.outputs;
      io[static_cast<size_t>(p.after)] = NodeIo();
    }
  }
  return io;
}

}  // namespace irtrack

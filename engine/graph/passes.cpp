// Converter graph rewrites (see passes.h).
#include "engine/graph/passes.h"

#include <cmath>
#include <cstring>
#include <vector>

namespace irtrack {
namespace {

// How many nodes read each tensor (graph outputs count as readers too).
std::vector<int> reader_counts(const Graph& g) {
  std::vector<int> n(g.tensors.size(), 0);
  for (const Node& node : g.nodes)
    for (int32_t id : node.inputs)
      if (id >= 0) ++n[static_cast<size_t>(id)];
  for (int32_t id : g.outputs) ++n[static_cast<size_t>(id)];
  return n;
}

// The producer node of each tensor (-1 if none).
std::vector<int> producers(const Graph& g) {
  std::vector<int> p(g.tensors.size(), -1);
  for (size_t i = 0; i < g.nodes.size(); ++i)
    for (int32_t id : g.nodes[i].outputs) p[static_cast<size_t>(id)] = static_cast<int>(i);
  return p;
}

bool is_f32_constant(const Graph& g, int32_t id, int64_t count) {
  if (id < 0) return false;
  const TensorInfo& t = g.tensors[static_cast<size_t>(id)];
  return t.kind == TensorKind::kConstant && t.dtype == DType::kFloat32 && t.count() == count && t.data != nullptr;
}

float f32_at(const TensorInfo& t, int64_t i) {
  float v;
  std::memcpy(&v, t.data + 4 * i, 4);
  return v;
}

void erase_nodes(Graph* g, const std::vector<char>& dead) {
  std::vector<Node> kept;
  kept.reserve(g->nodes.size());
  for (size_t i = 0; i < g->nodes.size(); ++i)
    if (!dead[i]) kept.push_back(std::move(g->nodes[i]));
  g->nodes.swap(kept);
}

}  // namespace

Status fold_batchnorm(Graph* g, int* folded) {
  *folded = 0;
  const std::vector<int> readers = reader_counts(*g);
  const std::vector<int> made_by = producers(*g);
  std::vector<char> dead(g->nodes.size(), 0);
  for (size_t bi = 0; bi < g->nodes.size(); ++bi) {
    Node& bn = g->nodes[bi];
    if (bn.op != "BatchNormalization" || bn.inputs.size() != 5 || bn.outputs.size() != 1) continue;
    const int32_t x = bn.inputs[0];
    if (x < 0 || readers[static_cast<size_t>(x)] != 1 || made_by[static_cast<size_t>(x)] < 0) continue;
    Node& conv = g->nodes[static_cast<size_t>(made_by[static_cast<size_t>(x)])];
    if (conv.op != "Conv" || conv.inputs.size() < 2 || conv.outputs.size() != 1) continue;
    const TensorInfo& w = g->tensors[static_cast<size_t>(conv.inputs[1])];
    if (w.kind != TensorKind::kConstant || w.dtype != DType::kFloat32 || w.shape.empty()) continue;
    const int64_t co = w.shape[0], per = w.count() / co;
    if (!is_f32_constant(*g, bn.inputs[1], co) || !is_f32_constant(*g, bn.inputs[2], co) ||
        !is_f32_constant(*g, bn.inputs[3], co) || !is_f32_constant(*g, bn.inputs[4], co))
      continue;
    const bool has_bias = conv.inputs.size() >= 3 && conv.inputs[2] >= 0;
    if (has_bias && !is_f32_constant(*g, conv.inputs[2], co)) continue;
    double eps = 1e-5;
    const auto e = bn.attributes.find("epsilon");
    if (e != bn.attributes.end()) eps = e->second.kind == Attribute::kFloat ? e->second.f : eps;
    const TensorInfo &gamma = g->tensors[static_cast<size_t>(bn.inputs[1])],
                     &beta = g->tensors[static_cast<size_t>(bn.inputs[2])],
                     &mean = g->tensors[static_cast<size_t>(bn.inputs[3])],
                     &var = g->tensors[static_cast<size_t>(bn.inputs[4])];
    // New constants (the old ones may be shared with other nodes, so they stay as they are).
    TensorInfo nw = w;
    nw.name = w.name + ".bn_folded";
    nw.owned.resize(w.bytes);
    TensorInfo nb;
    nb.name = conv.name + ".bias.bn_folded";
    nb.dtype = DType::kFloat32;
    nb.kind = TensorKind::kConstant;
    nb.shape = {co};
    nb.owned.resize(static_cast<size_t>(co) * 4);
    for (int64_t c = 0; c < co; ++c) {
      const double s = static_cast<double>(f32_at(gamma, c)) / std::sqrt(static_cast<double>(f32_at(var, c)) + eps);
      for (int64_t k = 0; k < per; ++k) {
        const float v = static_cast<float>(static_cast<double>(f32_at(w, c * per + k)) * s);
        std::memcpy(nw.owned.data() + 4 * (c * per + k), &v, 4);
      }
      const double b0 = has_bias ? f32_at(g->tensors[static_cast<size_t>(conv.inputs[2])], c) : 0.0;
      const float b = static_cast<float>((b0 - static_cast<double>(f32_at(mean, c))) * s +
                                         static_cast<double>(f32_at(beta, c)));
      std::memcpy(nb.owned.data() + 4 * c, &b, 4);
    }
    nw.data = nw.owned.data();
    nb.data = nb.owned.data();
    nb.bytes = nb.owned.size();
    const int32_t wid = g->add_tensor(std::move(nw));
    const int32_t bid = g->add_tensor(std::move(nb));
    Node& c2 = g->nodes[static_cast<size_t>(made_by[static_cast<size_t>(x)])];  // re-fetch after add_tensor
    c2.inputs.resize(3);
    c2.inputs[1] = wid;
    c2.inputs[2] = bid;
    c2.outputs[0] = g->nodes[bi].outputs[0];  // the Conv now writes what the BN wrote
    dead[bi] = 1;
    ++*folded;
  }
  erase_nodes(g, dead);
  return Status::Ok();
}

Status fuse_silu(Graph* g, int* fused) {
  *fused = 0;
  const std::vector<int> readers = reader_counts(*g);
  const std::vector<int> made_by = producers(*g);
  std::vector<char> dead(g->nodes.size(), 0);
  for (size_t mi = 0; mi < g->nodes.size(); ++mi) {
    Node& mul = g->nodes[mi];
    if (mul.op != "Mul" || mul.inputs.size() != 2 || mul.outputs.size() != 1) continue;
    for (int side = 0; side < 2; ++side) {
      const int32_t x = mul.inputs[static_cast<size_t>(side)], s = mul.inputs[static_cast<size_t>(1 - side)];
      if (x < 0 || s < 0 || made_by[static_cast<size_t>(s)] < 0) continue;
      const size_t si = static_cast<size_t>(made_by[static_cast<size_t>(s)]);
      const Node& sig = g->nodes[si];
      if (sig.op != "Sigmoid" || sig.inputs.size() != 1 || sig.inputs[0] != x || dead[si]) continue;
      if (readers[static_cast<size_t>(s)] != 1) continue;  // the sigmoid is used elsewhere too
      mul.op = "SiLU";
      mul.inputs = {x};
      mul.name = mul.name + "+" + sig.name;
      dead[si] = 1;
      ++*fused;
      break;
    }
  }
  erase_nodes(g, dead);
  return Status::Ok();
}

Status fuse_conv_activation(Graph* g, int* fused) {
  *fused = 0;
  const std::vector<int> readers = reader_counts(*g);
  const std::vector<int> made_by = producers(*g);
  std::vector<char> dead(g->nodes.size(), 0);
  for (size_t ai = 0; ai < g->nodes.size(); ++ai) {
    const Node& act = g->nodes[ai];
    if ((act.op != "SiLU" && act.op != "Sigmoid") || act.inputs.size() != 1 || act.outputs.size() != 1) continue;
    const int32_t x = act.inputs[0];
    if (x < 0 || readers[static_cast<size_t>(x)] != 1 || made_by[static_cast<size_t>(x)] < 0) continue;
    Node& conv = g->nodes[static_cast<size_t>(made_by[static_cast<size_t>(x)])];
    if (conv.op != "Conv" || conv.attributes.count("activation") || conv.outputs.size() != 1) continue;
    Attribute a;
    a.kind = Attribute::kString;
    a.s = act.op == "SiLU" ? "silu" : "sigmoid";
    conv.attributes["activation"] = a;
    conv.outputs[0] = act.outputs[0];
    dead[ai] = 1;
    ++*fused;
  }
  erase_nodes(g, dead);
  return Status::Ok();
}

}  // namespace irtrack

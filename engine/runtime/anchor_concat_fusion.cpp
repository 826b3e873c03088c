// The head's anchor concatenation fused into the DFL chain's reads (see anchor_concat_fusion.h).
#include "engine/runtime/anchor_concat_fusion.h"

#include <cstring>

#include "engine/ops/op_support.h"
#include "engine/runtime/tensor_uses.h"

namespace irtrack {
namespace {

const TensorInfo& info(const Graph& g, int32_t t) { return g.tensors[static_cast<size_t>(t)]; }

bool is_f32(const Graph& g, int32_t t) { return t >= 0 && info(g, t).dtype == DType::kFloat32; }

// The Concat's axis, normalised for its output's rank, or -1.
int64_t concat_axis(const Graph& g, const Node& n) {
  int64_t axis;
  const int64_t rank = static_cast<int64_t>(info(g, n.outputs[0]).shape.size());
  return normalize_axis(n, attr_int(n, "axis", 0), rank, &axis).ok() ? axis : -1;
}

// One level of the pattern: r = Reshape(Concat(b, c) along the channels) [1, nb + nc, H * W].
struct Level {
  int32_t box = -1, cls = -1;
  int concat = -1, reshape = -1;
};

bool match_level(const Graph& g, const TensorUses& u, int32_t r, Level* l) {
  l->reshape = u.private_producer(g, r, "Reshape");
  if (l->reshape < 0) return false;
  const int32_t joined = g.nodes[static_cast<size_t>(l->reshape)].inputs[0];
  l->concat = u.private_producer(g, joined, "Concat");
  if (l->concat < 0) return false;
  const Node& c = g.nodes[static_cast<size_t>(l->concat)];
  if (c.inputs.size() != 2 || concat_axis(g, c) != 1) return false;
  l->box = c.inputs[0];
  l->cls = c.inputs[1];
  if (!is_f32(g, l->box) || !is_f32(g, l->cls)) return false;
  const std::vector<int64_t>& bs = info(g, l->box).shape;
  const std::vector<int64_t>& cs = info(g, l->cls).shape;
  const std::vector<int64_t>& rs = info(g, r).shape;
  return bs.size() == 4 && cs.size() == 4 && bs[0] == 1 && cs[0] == 1 && bs[2] == cs[2] && bs[3] == cs[3] &&
         rs == std::vector<int64_t>{1, bs[1] + cs[1], bs[2] * bs[3]};
}

}  // namespace

std::vector<FusedAnchorConcat> find_anchor_concats(const Graph& g, std::vector<FusedDfl>* dfl) {
  const TensorUses u(g);
  std::vector<FusedAnchorConcat> found;
  for (size_t k = 0; k < g.nodes.size(); ++k) {
    const Node& split = g.nodes[k];
    int64_t split_axis = -1;
    if (split.op != "Split" || split.inputs.empty() || split.inputs[0] < 0 || split.outputs.size() != 2 ||
        !normalize_axis(split, attr_int(split, "axis", 0), 3, &split_axis).ok() || split_axis != 1)
      continue;
    const int32_t boxes = split.outputs[0], classes = split.outputs[1];
    // The boxes: read only by a DFL chain that reads x itself.
    size_t chain = dfl->size();
    for (size_t i = 0; i < dfl->size(); ++i)
      if ((*dfl)[i].x == boxes && (*dfl)[i].pieces.empty()) chain = i;
    if (chain == dfl->size() || u.reads[static_cast<size_t>(boxes)] != 1) continue;
    const int anchor_concat = u.private_producer(g, split.inputs[0], "Concat");
    if (anchor_concat < 0) continue;
    const Node& all = g.nodes[static_cast<size_t>(anchor_concat)];
    const std::vector<int64_t>& as = info(g, all.outputs[0]).shape;  // [1, nb + nc, A]
    if (as.size() != 3 || as[0] != 1 || concat_axis(g, all) != 2 || all.inputs.size() < 2) continue;
    FusedAnchorConcat f;
    std::vector<int32_t> boxes_per_level;
    bool ok = true;
    for (int32_t r : all.inputs) {
      Level l;
      if (!match_level(g, u, r, &l) || info(g, l.box).shape[1] != info(g, boxes).shape[1]) {
        ok = false;
        break;
      }
      boxes_per_level.push_back(l.box);
      f.classes.push_back(l.cls);
      f.silent.push_back(l.concat);
      f.silent.push_back(l.reshape);
    }
    // The split's two parts are the boxes and classes as the levels hold them.
    const std::vector<int64_t>& bs = info(g, boxes).shape;
    const std::vector<int64_t>& cs = info(g, classes).shape;
    if (!ok || bs.size() != 3 || cs.size() != 3 || bs[2] != as[2] || cs[2] != as[2] ||
        cs[1] != info(g, f.classes[0]).shape[1] || !is_f32(g, classes))
      continue;
    f.silent.push_back(anchor_concat);
    f.class_out = classes;
    f.run_at = static_cast<int>(k);
    f.dfl = chain;
    (*dfl)[chain].pieces = boxes_per_level;
    found.push_back(f);
  }
  return found;
}

void apply_anchor_concat_io(const std::vector<FusedAnchorConcat>& found, std::vector<NodeIo>* io) {
  for (const FusedAnchorConcat& f : found) set_fused_io(f.silent, f.run_at, f.classes, {f.class_out}, io);
}

namespace {

// out [1, K, A] = the class maps [1, K, H_i, W_i] one after another along the anchors.
class AnchorClassConcatKernel : public OpKernel {
 public:
  Status run(const TensorRef* in, size_t n_in, const TensorRef* out, size_t, ThreadPool*) override {
    const int64_t channels = out[0].shape.d[1], anchors = out[0].shape.d[2];
    float* y = out[0].as<float>();
    int64_t at = 0;
    for (size_t i = 0; i < n_in; ++i) {
      const int64_t plane = in[i].shape.d[2] * in[i].shape.d[3];
      const float* x = in[i].as<const float>();
      for (int64_t c = 0; c < channels; ++c)
        std::memcpy(y + c * anchors + at, x + c * plane, static_cast<size_t>(plane) * sizeof(float));
      at += plane;
    }
    return Status::Ok();
  }
};

}  // namespace

std::unique_ptr<OpKernel> create_anchor_class_concat_kernel() {
  return std::unique_ptr<OpKernel>(new AnchorClassConcatKernel());
}

}  // namespace irtrack

// DFL decoding fusion at load time (see dfl_fusion.h).
#include "engine/runtime/dfl_fusion.h"

#include <utility>

#include "engine/ops/conv_layers.h"
#include "engine/ops/op_support.h"
#include "engine/runtime/tensor_uses.h"
#include "kernels/softmax/dfl_expectation.h"

namespace irtrack {
namespace {

const TensorInfo& info(const Graph& g, int32_t t) { return g.tensors[static_cast<size_t>(t)]; }

// TensorUses::private_producer of tensor t when that node's output is float32.
const Node* private_producer(const Graph& g, const TensorUses& u, int32_t t, const char* op) {
  const int k = u.private_producer(g, t, op);
  if (k < 0) return nullptr;
  const Node& n = g.nodes[static_cast<size_t>(k)];
  return info(g, n.outputs[0]).dtype == DType::kFloat32 ? &n : nullptr;
}

int node_index(const Graph& g, const Node* n) { return static_cast<int>(n - g.nodes.data()); }

}  // namespace

std::vector<FusedDfl> find_dfl_chains(const Graph& g, const KernelOptions& options) {
  const TensorUses u(g);
  std::vector<FusedDfl> found;
  for (size_t k = 0; k < g.nodes.size(); ++k) {
    const Node& conv = g.nodes[k];
    if (conv.op != "Conv" || conv.inputs.size() < 2 || conv.inputs[0] < 0 || conv.outputs.size() != 1) continue;
    if (conv_node_path(g, conv, options) != ConvPath::kPointwise || !attr_string(conv, "activation", "").empty()) continue;
    const std::vector<int64_t>& ws = info(g, conv.inputs[1]).shape;  // [1, R, 1, 1] (a 1x1 path)
    if (ws[0] != 1 || ws[1] > kMaxDflBins) continue;
    const Node* softmax = private_producer(g, u, conv.inputs[0], "Softmax");
    if (!softmax) continue;
    const std::vector<int64_t>& ss = info(g, softmax->outputs[0]).shape;  // [B, R, S, A]
    const int64_t axis = attr_int(*softmax, "axis", -1);
    if (ss.size() != 4 || (axis != 1 && axis != -3)) continue;
    const Node* transpose = private_producer(g, u, softmax->inputs[0], "Transpose");
    if (!transpose || attr_ints(*transpose, "perm", {}) != std::vector<int64_t>{0, 2, 1, 3}) continue;
    const Node* reshape = private_producer(g, u, transpose->inputs[0], "Reshape");
    if (!reshape) continue;
    const int32_t x = reshape->inputs[0];
    const std::vector<int64_t>& xs = info(g, x).shape;  // [B, S * R, A]
    const std::vector<int64_t>& rs = info(g, reshape->outputs[0]).shape;  // [B, S, R, A]
    if (info(g, x).dtype != DType::kFloat32 || xs.size() != 3 || rs.size() != 4 || rs[0] != xs[0] ||
        rs[1] * rs[2] != xs[1] || rs[3] != xs[2] || rs[2] != ws[1])
      continue;
    FusedDfl f;
    f.x = x;
    f.weight = conv.inputs[1];
    f.bias = conv.inputs.size() > 2 ? conv.inputs[2] : -1;
    f.out = conv.outputs[0];
    f.run_at = static_cast<int>(k);
    f.silent = {node_index(g, reshape), node_index(g, transpose), node_index(g, softmax)};
    found.push_back(f);
  }
  return found;
}

void apply_dfl_io(const std::vector<FusedDfl>& chains, std::vector<NodeIo>* io) {
  for (const FusedDfl& f : chains) {
    std::vector<int32_t> inputs = f.pieces.empty() ? std::vector<int32_t>{f.x} : f.pieces;
    inputs.push_back(f.weight);
    inputs.push_back(f.bias);
    set_fused_io(f.silent, f.run_at, std::move(inputs), {f.out}, io);
  }
}

namespace {

class DflKernel : public OpKernel {
 public:
  // pieces: how many inputs hold the anchors (1: x itself).
  DflKernel(const DflTable* fast, size_t pieces) : fast_(fast), pieces_(pieces) {}
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t, ThreadPool* pool) override {
    const NdShape& ys = out[0].shape;  // [B, 1, S, A]
    const TensorRef& w = in[pieces_];
    const TensorRef& bias = in[pieces_ + 1];
    const int64_t rows = ys.d[0] * ys.d[2], anchors = ys.d[3];
    // Every output is computed on its own: any split of the rows gives the same bits. A row
    // runs over every piece's anchors (pieces: batch 1), so the threads' shares stay equal.
    auto body = [&](size_t b, size_t e, int) {
      int64_t at = 0;  // the piece's first anchor in the output
      for (size_t i = 0; i < pieces_; ++i) {
        DflArgs a;
        a.x = in[i].as<const float>();
        a.w = w.as<const float>();
        a.bias = bias.data ? bias.as<const float>() : nullptr;
        a.bins = w.shape.d[1];
        a.anchors = pieces_ == 1 ? anchors : in[i].shape.d[2] * in[i].shape.d[3];
        a.out = out[0].as<float>() + at;
        a.out_stride = anchors;
        if (fast_) fast_->rows(a, static_cast<int64_t>(b), static_cast<int64_t>(e));
        else dfl_reference(a, static_cast<int64_t>(b), static_cast<int64_t>(e));
        at += a.anchors;
      }
    };
    if (!pool || pool->threads() == 1 || rows < 2) body(0, static_cast<size_t>(rows), 0);
    else pool->parallel_for(static_cast<size_t>(rows), body);
    return Status::Ok();
  }

 private:
  const DflTable* fast_;
  size_t pieces_;
};

}  // namespace

std::unique_ptr<OpKernel> create_dfl_kernel(const Graph&, const FusedDfl& f) {
  return std::unique_ptr<OpKernel>(new DflKernel(dfl_table(active_isa()), f.pieces.empty() ? 1 : f.pieces.size()));
}

}  // namespace irtrack

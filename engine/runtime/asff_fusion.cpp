// ASFF weighted-sum fusion at load time (see asff_fusion.h).
#include "engine/runtime/asff_fusion.h"

#include <algorithm>
#include <utility>

#include "engine/ops/op_support.h"
#include "engine/ops/slice_plan.h"
#include "engine/runtime/tensor_uses.h"

namespace irtrack {
namespace {

bool is_float(const Graph& g, int32_t t) { return g.tensors[static_cast<size_t>(t)].dtype == DType::kFloat32; }
const std::vector<int64_t>& shape_of(const Graph& g, int32_t t) { return g.tensors[static_cast<size_t>(t)].shape; }

// A Softmax over axis 1 of a rank-4 float tensor.
bool is_level_softmax(const Graph& g, const Node& n) {
  if (n.op != "Softmax" || n.inputs.size() != 1 || n.outputs.size() != 1 || !is_float(g, n.outputs[0])) return false;
  const int64_t rank = static_cast<int64_t>(shape_of(g, n.outputs[0]).size());
  const int64_t axis = attr_int(n, "axis", -1);
  return rank == 4 && (axis == 1 || axis == 1 - rank);
}

// Slice node `s` takes one whole channel of a Softmax-over-levels output: returns the
// channel and the softmax output, or -1.
int64_t weight_channel(const Graph& g, const TensorUses& u, const Node& s, int32_t* weights) {
  if (s.op != "Slice" || s.inputs.empty() || s.inputs[0] < 0 || s.outputs.size() != 1) return -1;
  const int sm = u.producer[static_cast<size_t>(s.inputs[0])];
  if (sm < 0 || !is_level_softmax(g, g.nodes[static_cast<size_t>(sm)])) return -1;
  SlicePlan p;
  if (!slice_plan(g, s, &p).ok()) return -1;
  const std::vector<int64_t>& in = shape_of(g, s.inputs[0]);
  for (size_t a = 0; a < in.size(); ++a) {
    if (p.step[a] != 1) return -1;
    if (a != 1 && (p.start[a] != 0 || p.len[a] != in[a])) return -1;
  }
  if (p.len[1] != 1) return -1;
  *weights = s.inputs[0];
  return p.start[1];
}

// One term x * w[:, k]: the Mul node `m` whose inputs are a map of the output's shape and a
// single-use weight slice.
struct Term {
  int32_t x = -1, weights = -1;
  int64_t channel = -1;
  int mul = -1, slice = -1;
};
bool term_of(const Graph& g, const TensorUses& u, int mul, Term* t) {
  const Node& m = g.nodes[static_cast<size_t>(mul)];
  if (m.op != "Mul" || m.inputs.size() != 2 || m.outputs.size() != 1 || !is_float(g, m.outputs[0])) return false;
  for (int side = 0; side < 2; ++side) {
    const int32_t x = m.inputs[static_cast<size_t>(side)], ws = m.inputs[static_cast<size_t>(1 - side)];
    if (x < 0 || !is_float(g, x) || shape_of(g, x) != shape_of(g, m.outputs[0])) continue;
    const int s = u.single_use_producer(ws);
    if (s < 0) continue;
    int32_t weights = -1;
    const int64_t k = weight_channel(g, u, g.nodes[static_cast<size_t>(s)], &weights);
    if (k < 0) continue;
    const std::vector<int64_t>& xs = shape_of(g, x);
    const std::vector<int64_t>& wsh = shape_of(g, weights);
    if (xs.size() != 4 || wsh[0] != xs[0] || wsh[2] != xs[2] || wsh[3] != xs[3]) continue;
    *t = Term{x, weights, k, mul, s};
    return true;
  }
  return false;
}

// The term feeding input `id` of an Add when `id` is read only there.
bool term_input(const Graph& g, const TensorUses& u, int32_t id, Term* t) {
  const int mul = u.single_use_producer(id);
  return mul >= 0 && term_of(g, u, mul, t);
}

}  // namespace

std::vector<FusedWeightedSum> find_weighted_sums(const Graph& g) {
  const TensorUses u(g);
  std::vector<FusedWeightedSum> found;
  for (size_t k = 0; k < g.nodes.size(); ++k) {
    const Node& first = g.nodes[k];
    if (first.op != "Add" || first.inputs.size() != 2 || first.outputs.size() != 1) continue;
    Term t0, t1;
    if (!term_input(g, u, first.inputs[0], &t0) || !term_input(g, u, first.inputs[1], &t1)) continue;
    if (t0.weights != t1.weights || shape_of(g, t0.x) != shape_of(g, t1.x)) continue;
    FusedWeightedSum f;
    f.weights = t0.weights;
    f.x = {t0.x, t1.x};
    f.channel = {t0.channel, t1.channel};
    f.silent = {t0.slice, t0.mul, t1.slice, t1.mul};
    int at = static_cast<int>(k);
    int32_t sum = first.outputs[0];
    // Extend the chain while the partial sum's only reader adds one more term of these weights.
    while (static_cast<int>(f.x.size()) < kMaxWeightedTerms) {
      int next = -1;
      for (size_t j = static_cast<size_t>(at) + 1; j < g.nodes.size() && next < 0; ++j)
        for (int32_t id : g.nodes[j].inputs)
          if (id == sum) next = static_cast<int>(j);
      if (next < 0 || u.reads[static_cast<size_t>(sum)] != 1) break;
      const Node& add = g.nodes[static_cast<size_t>(next)];
      if (add.op != "Add" || add.inputs.size() != 2 || add.outputs.size() != 1) break;
      Term t;
      const int32_t other = add.inputs[0] == sum ? add.inputs[1] : add.inputs[0];
      if (add.inputs[0] != sum && add.inputs[1] != sum) break;
      if (!term_input(g, u, other, &t) || t.weights != f.weights || shape_of(g, t.x) != shape_of(g, f.x[0])) break;
      f.silent.push_back(at);  // the earlier Add becomes silent
      f.silent.push_back(t.slice);
      f.silent.push_back(t.mul);
      f.x.push_back(t.x);
      f.channel.push_back(t.channel);
      at = next;
      sum = add.outputs[0];
    }
    // The first Add of a chain is found once: skip Adds that continue a chain found earlier.
    const bool inside_earlier = std::any_of(found.begin(), found.end(), [&](const FusedWeightedSum& e) {
      return std::find(e.silent.begin(), e.silent.end(), static_cast<int>(k)) != e.silent.end() ||
             e.run_at == static_cast<int>(k);
    });
    if (inside_earlier) continue;
    f.run_at = at;
    f.out = sum;
    found.push_back(std::move(f));
  }
  return found;
}

void apply_weighted_sum_io(const std::vector<FusedWeightedSum>& sums, std::vector<NodeIo>* io) {
  for (const FusedWeightedSum& f : sums) {
    std::vector<int32_t> inputs = f.x;
    inputs.push_back(f.weights);
    set_fused_io(f.silent, f.run_at, std::move(inputs), {f.out}, io);
  }
}

namespace {

class WeightedSumKernel : public OpKernel {
 public:
  WeightedSumKernel(std::vector<int64_t> channel, const WeightedSumTable* fast)
      : channel_(std::move(channel)), fast_(fast) {}
  Status run(const TensorRef* in, size_t n_in, const TensorRef* out, size_t, ThreadPool* pool) override {
    const NdShape& xs = out[0].shape;  // [B, C, H, W]
    const NdShape& ws = in[n_in - 1].shape;
    WeightedSumArgs a;
    a.terms = static_cast<int>(n_in - 1);
    for (int t = 0; t < a.terms; ++t) {
      a.x[t] = in[t].as<const float>();
      a.channel[t] = channel_[static_cast<size_t>(t)];
    }
    a.w = in[n_in - 1].as<const float>();
    a.k = ws.d[1];
    a.c = xs.d[1];
    a.p = xs.d[2] * xs.d[3];
    a.out = out[0].as<float>();
    const int64_t rows = xs.d[0] * xs.d[1];
    auto body = [&](size_t b, size_t e, int) {
      if (fast_) fast_->rows(a, static_cast<int64_t>(b), static_cast<int64_t>(e));
      else weighted_sum_reference(a, static_cast<int64_t>(b), static_cast<int64_t>(e));
    };
    if (!pool || pool->threads() == 1 || rows * a.p < 16384) body(0, static_cast<size_t>(rows), 0);
    else pool->parallel_for(static_cast<size_t>(rows), body);
    return Status::Ok();
  }

 private:
  std::vector<int64_t> channel_;
  const WeightedSumTable* fast_;
};

}  // namespace

std::unique_ptr<OpKernel> create_weighted_sum_kernel(const Graph&, const FusedWeightedSum& f) {
  return std::unique_ptr<OpKernel>(new WeightedSumKernel(f.channel, weighted_sum_table(active_isa())));
}

}  // namespace irtrack

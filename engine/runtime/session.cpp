// Session (see session.h).
#include "engine/runtime/session.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>

#include "engine/graph/shape_inference.h"
#include "engine/ops/conv_layers.h"
#include "engine/ops/op_support.h"
#include "engine/runtime/anchor_concat_fusion.h"
#include "engine/runtime/asff_fusion.h"
#include "engine/runtime/dfl_fusion.h"
#include "engine/runtime/residual_fusion.h"
#include "engine/runtime/conv_fusion.h"

namespace irtrack {
namespace {

// The step of a node whose work a fused kernel at an earlier step does (conv_fusion.h).
class FusedAwayKernel : public OpKernel {
 public:
  Status run(const TensorRef*, size_t, const TensorRef*, size_t, ThreadPool*) override { return Status::Ok(); }
};

}  // namespace

Session::Session() = default;
Session::~Session() { std::free(arena_); }

Status Session::load(const std::string& path, const SessionOptions& options) {
  options_ = options;
  file_.reset(new ModelFile);
  IRTRACK_RETURN_IF_ERROR(file_->open(path));
  graph_ = &file_->graph();
  return prepare().prefix(path);
}

Status Session::load_image(const uint8_t* bytes, size_t size, const std::string& what, const SessionOptions& options) {
  options_ = options;
  file_.reset(new ModelFile);
  IRTRACK_RETURN_IF_ERROR(file_->open_bytes(bytes, size, what));
  graph_ = &file_->graph();
  return prepare().prefix(what);
}

Status Session::load_graph(Graph graph, const SessionOptions& options) {
  options_ = options;
  file_.reset();
  owned_graph_ = std::move(graph);
  graph_ = &owned_graph_;
  return prepare();
}

Status Session::prepare() {
  if (options_.threads < 1 || options_.threads > 256) return Status::Error("threads must be 1..256");
  const Graph& g = *graph_;
  if (g.inputs.empty() || g.outputs.empty()) return Status::Error("the graph has no inputs or no outputs");
  // Validate: re-infer every shape on a copy of the tensor table (constants still point at
  // their bytes) and require agreement with what the file states.
  Graph check;
  check.tensors.reserve(g.tensors.size());
  for (const TensorInfo& t : g.tensors) {
    TensorInfo c;
    c.name = t.name;
    c.dtype = t.dtype;
    c.kind = t.kind;
    c.shape = t.shape;
    c.data = t.data;
    c.bytes = t.bytes;
    check.tensors.push_back(std::move(c));
  }
  for (const TensorInfo& t : check.tensors) {
    if (t.kind == TensorKind::kConstant && ((t.bytes > 0 && !t.data) || t.bytes != static_cast<size_t>(t.count()) * dtype_size(t.dtype)))
      return Status::Error("constant '" + t.name + "' has " + std::to_string(t.bytes) + " bytes for shape " + shape_text(t.shape));
    for (int64_t d : t.shape)
      if (d < 0) return Status::Error("tensor '" + t.name + "' has a negative dimension");
  }
  // Graph inputs are distinct, non-constant tensors (set_input writes them).
  for (size_t i = 0; i < g.inputs.size(); ++i) {
    const TensorInfo& t = g.tensors[static_cast<size_t>(g.inputs[i])];
    if (t.kind == TensorKind::kConstant) return Status::Error("graph input '" + t.name + "' is a constant");
    for (size_t j = 0; j < i; ++j)
      if (g.inputs[j] == g.inputs[i]) return Status::Error("graph input '" + t.name + "' is listed twice");
  }
  check.nodes = g.nodes;
  check.inputs = g.inputs;
  check.outputs = g.outputs;
  // Every activation must be written by exactly one node before it is read.
  std::vector<char> written(g.tensors.size(), 0);
  for (int32_t id : g.inputs) written[static_cast<size_t>(id)] = 1;
  for (const Node& n : g.nodes) {
    for (int32_t id : n.inputs) {
      if (id < 0) continue;
      const TensorInfo& t = g.tensors[static_cast<size_t>(id)];
      if (t.kind != TensorKind::kConstant && !written[static_cast<size_t>(id)])
        return node_error(n, "reads '" + t.name + "' before any node writes it");
    }
    for (int32_t id : n.outputs) {
      if (written[static_cast<size_t>(id)] || g.tensors[static_cast<size_t>(id)].kind == TensorKind::kConstant)
        return node_error(n, "writes '" + g.tensors[static_cast<size_t>(id)].name + "', which is already written");
      written[static_cast<size_t>(id)] = 1;
    }
  }
  for (int32_t id : g.outputs)
    if (!written[static_cast<size_t>(id)] && g.tensors[static_cast<size_t>(id)].kind != TensorKind::kConstant)
      return Status::Error("output '" + g.tensors[static_cast<size_t>(id)].name + "' is written by no node");
  IRTRACK_RETURN_IF_ERROR(infer_shapes(&check));
  // No tensor may be absurdly large (the product of stored or computed dimensions could
  // overflow, or ask the arena for more memory than any machine has).
  for (const TensorInfo& t : check.tensors) {
    long double bytes = static_cast<long double>(dtype_size(t.dtype));
    for (int64_t d : t.shape) bytes *= static_cast<long double>(d);
    if (bytes > static_cast<long double>(int64_t(1) << 36))
      return Status::Error("tensor '" + t.name + "' " + shape_text(t.shape) + " is larger than 64 GiB");
  }
  for (size_t i = 0; i < g.tensors.size(); ++i) {
    if (g.tensors[i].kind == TensorKind::kConstant) continue;
    if (check.tensors[i].shape != g.tensors[i].shape || check.tensors[i].dtype != g.tensors[i].dtype) {
      if (file_) return Status::Error("tensor '" + g.tensors[i].name + "' is stored as " + shape_text(g.tensors[i].shape) +
                                      " but computes to " + shape_text(check.tensors[i].shape));
    }
  }
  if (!file_) {
    for (size_t i = 0; i < g.tensors.size(); ++i) {
      owned_graph_.tensors[i].shape = check.tensors[i].shape;
      owned_graph_.tensors[i].dtype = check.tensors[i].dtype;
    }
  }

  KernelOptions k;
  k.set = options_.kernels;
  k.threads = options_.threads;
  k.winograd = options_.winograd;
  // Fusions change what a step reads and writes; kept intermediates (--dump-all) need every
  // tensor, so they turn fusion off. Five fusions: depthwise + 1x1 (conv_fusion.h), the
  // ASFF weighted sums (asff_fusion.h), the head's DFL decoding (dfl_fusion.h), which reads
  // the levels' box maps in place of the head's anchor Concat (anchor_concat_fusion.h), and
  // residual Adds into the Conv before them (residual_fusion.h).
  const bool fuse = options_.kernels == KernelSet::kFast && !options_.keep_intermediates;
  const std::vector<FusedConvPair> fused = fuse ? find_depthwise_pointwise_pairs(g, k) : std::vector<FusedConvPair>();
  const std::vector<FusedWeightedSum> sums = fuse ? find_weighted_sums(g) : std::vector<FusedWeightedSum>();
  std::vector<NodeIo> io = fused_node_io(g, fused);
  apply_weighted_sum_io(sums, &io);
  std::vector<FusedDfl> dfl = fuse ? find_dfl_chains(g, k) : std::vector<FusedDfl>();
  const std::vector<FusedAnchorConcat> anchor_concats = fuse ? find_anchor_concats(g, &dfl) : std::vector<FusedAnchorConcat>();
  apply_anchor_concat_io(anchor_concats, &io);
  apply_dfl_io(dfl, &io);
  const std::vector<FusedResidualAdd> residuals = fuse ? find_residual_adds(g, k, io) : std::vector<FusedResidualAdd>();
  apply_residual_add_io(g, residuals, &io);
  std::vector<int> fused_dw(g.nodes.size(), -1);  // node -> its pair, at depthwise nodes
  std::vector<int> fused_sum(g.nodes.size(), -1);  // node -> its weighted sum, at the last Add
  std::vector<int> fused_dfl(g.nodes.size(), -1);  // node -> its DFL chain, at the Conv
  std::vector<int> fused_residual(g.nodes.size(), -1);  // node -> its residual Add, at the Conv
  std::vector<char> class_concat(g.nodes.size(), 0);     // the anchor concats' Split nodes
  std::vector<char> fused_away(g.nodes.size(), 0);
  for (size_t i = 0; i < fused.size(); ++i) {
    const FusedConvPair& p = fused[i];
    fused_dw[static_cast<size_t>(p.dw)] = static_cast<int>(i);
    fused_away[static_cast<size_t>(p.pw)] = 1;
    if (p.after >= 0) fused_away[static_cast<size_t>(p.after)] = 1;
  }
  for (size_t i = 0; i < sums.size(); ++i) {
    fused_sum[static_cast<size_t>(sums[i].run_at)] = static_cast<int>(i);
    for (int q : sums[i].silent) fused_away[static_cast<size_t>(q)] = 1;
  }
  for (size_t i = 0; i < dfl.size(); ++i) {
    fused_dfl[static_cast<size_t>(dfl[i].run_at)] = static_cast<int>(i);
    for (int q : dfl[i].silent) fused_away[static_cast<size_t>(q)] = 1;
  }
  for (size_t i = 0; i < residuals.size(); ++i) {
    fused_residual[static_cast<size_t>(residuals[i].conv)] = static_cast<int>(i);
    fused_away[static_cast<size_t>(residuals[i].add)] = 1;
  }
  for (const FusedAnchorConcat& f : anchor_concats) {
    class_concat[static_cast<size_t>(f.run_at)] = 1;
    for (int q : f.silent) fused_away[static_cast<size_t>(q)] = 1;
  }
  plan_ = plan_memory(g, !options_.keep_intermediates, &io);
  if (options_.max_arena_bytes && plan_.arena_bytes > options_.max_arena_bytes)
    return Status::Error("the model needs a " + std::to_string(plan_.arena_bytes) + "-byte arena, above the limit of " +
                         std::to_string(options_.max_arena_bytes));
  std::free(arena_);
  arena_ = static_cast<uint8_t*>(std::aligned_alloc(kArenaAlignment, std::max<size_t>(plan_.arena_bytes, kArenaAlignment)));
  if (!arena_) return Status::Error("cannot allocate the " + std::to_string(plan_.arena_bytes) + "-byte arena");
  std::memset(arena_, 0, plan_.arena_bytes);
  pool_.reset(new ThreadPool(options_.threads));
  pool_->set_busy_timing(profiling_);

  steps_.clear();
  steps_.reserve(g.nodes.size());
  for (size_t node = 0; node < g.nodes.size(); ++node) {
    const Node& n = g.nodes[node];
    Step s;
    if (fused_dw[node] >= 0) {
      const FusedConvPair& p = fused[static_cast<size_t>(fused_dw[node])];
      IRTRACK_RETURN_IF_ERROR(create_fused_depthwise_pointwise(g, n, g.nodes[static_cast<size_t>(p.pw)],
                                                               p.after >= 0 ? &g.nodes[static_cast<size_t>(p.after)] : nullptr,
                                                               k, &s.kernel));
    } else if (fused_sum[node] >= 0) {
      s.kernel = create_weighted_sum_kernel(g, sums[static_cast<size_t>(fused_sum[node])]);
    } else if (fused_dfl[node] >= 0) {
      s.kernel = create_dfl_kernel(g, dfl[static_cast<size_t>(fused_dfl[node])]);
    } else if (class_concat[node]) {
      s.kernel = create_anchor_class_concat_kernel();
    } else if (fused_residual[node] >= 0) {
      IRTRACK_RETURN_IF_ERROR(create_conv_residual_add(
          g, n, residuals[static_cast<size_t>(fused_residual[node])].residual_first, k, &s.kernel));
    } else if (fused_away[node]) {
      s.kernel.reset(new FusedAwayKernel());
    } else {
      IRTRACK_RETURN_IF_ERROR(find_op(n.op)->create(g, n, k, &s.kernel));
    }
    for (int32_t id : io[node].inputs) {
      TensorRef r;
      if (id >= 0) {
        const TensorInfo& t = g.tensors[static_cast<size_t>(id)];
        r.dtype = t.dtype;
        IRTRACK_RETURN_IF_ERROR(to_nd(n, t.shape, &r.shape));
        r.data = tensor_data(id);
      }
      s.in.push_back(r);
    }
    for (int32_t id : io[node].outputs) {
      TensorRef r;
      const TensorInfo& t = g.tensors[static_cast<size_t>(id)];
      r.dtype = t.dtype;
      IRTRACK_RETURN_IF_ERROR(to_nd(n, t.shape, &r.shape));
      r.data = tensor_data(id);
      s.out.push_back(r);
    }
    steps_.push_back(std::move(s));
  }
  size_t scratch = 0;
  for (const Step& s : steps_) scratch = std::max(scratch, s.kernel->scratch_floats());
  scratch_.assign(scratch, 0.0f);
  for (Step& s : steps_) s.kernel->bind_scratch(scratch_.data());
  node_ms_.assign(steps_.size(), 0.0);
  node_thread_ms_.assign(steps_.size() * static_cast<size_t>(options_.threads), 0.0);
  return Status::Ok();
}

void* Session::tensor_data(int32_t id) const {
  const TensorInfo& t = graph_->tensors[static_cast<size_t>(id)];
  if (t.kind == TensorKind::kConstant) return const_cast<uint8_t*>(t.data);
  const int64_t off = plan_.offset[static_cast<size_t>(id)];
  return off < 0 ? nullptr : arena_ + off;
}

const void* Session::tensor_bytes(int32_t id) const {
  if (id < 0 || static_cast<size_t>(id) >= graph_->tensors.size()) return nullptr;
  const TensorInfo& t = graph_->tensors[static_cast<size_t>(id)];
  if (t.kind == TensorKind::kConstant || options_.keep_intermediates || t.kind == TensorKind::kInput ||
      t.kind == TensorKind::kOutput)
    return tensor_data(id);
  return nullptr;
}

Status Session::set_input(size_t i, DType dtype, const std::vector<int64_t>& shape, const void* data) {
  if (i >= input_count()) return Status::Error("input " + std::to_string(i) + " does not exist (the model has " + std::to_string(input_count()) + ")");
  const TensorInfo& t = input_info(i);
  if (dtype != t.dtype)
    return Status::Error("input '" + t.name + "' is " + dtype_name(t.dtype) + ", given " + dtype_name(dtype));
  if (shape != t.shape)
    return Status::Error("input '" + t.name + "' has shape " + shape_text(t.shape) + ", given " + shape_text(shape));
  std::memcpy(input_data(i), data, static_cast<size_t>(t.count()) * dtype_size(t.dtype));
  return Status::Ok();
}

void Session::set_profiling(bool on) {
  profiling_ = on;
  if (pool_) pool_->set_busy_timing(on);
}

Status Session::run() {
  const auto ms = [](std::chrono::steady_clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); };
  const int threads = pool_ ? pool_->threads() : 1;
  for (size_t k = 0; k < steps_.size(); ++k) {
    Step& s = steps_[k];
    const auto t0 = profiling_ ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point();
    if (profiling_ && pool_) pool_->reset_busy_time();
    Status st = s.kernel->run(s.in.data(), s.in.size(), s.out.data(), s.out.size(), pool_.get());
    if (!st.ok()) return st;
    if (profiling_) {
      node_ms_[k] += ms(std::chrono::steady_clock::now() - t0);
      if (pool_)
        for (int t = 0; t < threads; ++t)
          node_thread_ms_[k * static_cast<size_t>(threads) + static_cast<size_t>(t)] += ms(pool_->busy_time(t));
    }
  }
  return Status::Ok();
}

int64_t Session::flops() const {
  int64_t f = 0;
  for (const Node& n : graph_->nodes) {
    const OpDef* d = find_op(n.op);
    if (d && d->flops) f += d->flops(*graph_, n);
  }
  return f;
}

}  // namespace irtrack

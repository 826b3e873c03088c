// Conv (2-D, any kernel, stride, padding, dilation and groups; bias optional; an irtrack
// attribute "activation" = "silu" | "sigmoid" set by the fusion pass).
#include <algorithm>
#include <vector>

#include "engine/ops/conv_layers.h"
#include "engine/ops/op_defs.h"
#include "engine/ops/op_support.h"
#include "engine/ops/window_geometry.h"
#include "kernels/conv/conv2d_fast.h"
#include "kernels/conv/conv2d_reference.h"
#include "kernels/conv/winograd.h"
#include "kernels/eltwise/binary_fast.h"

namespace irtrack {
namespace {

struct ConvParams {
  Conv2dShape s;
  Activation act = Activation::kNone;
};

Status conv_params(const Graph& g, const Node& n, ConvParams* p) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 2, 3, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {"auto_pad", "dilations", "group", "kernel_shape", "pads", "strides", "activation"}));
  const TensorInfo* x = input_tensor(g, n, 0);
  const TensorInfo* w = input_tensor(g, n, 1);
  const TensorInfo* b = input_tensor(g, n, 2);
  if (x->dtype != DType::kFloat32 || w->dtype != DType::kFloat32 || (b && b->dtype != DType::kFloat32))
    return node_error(n, "only float32 is supported");
  if (x->shape.size() != 4 || w->shape.size() != 4)
    return node_error(n, "only 2-D convolution (4-D input and weights) is supported");
  Conv2dShape& s = p->s;
  s.n = x->shape[0];
  s.ic = x->shape[1];
  s.ih = x->shape[2];
  s.iw = x->shape[3];
  s.oc = w->shape[0];
  s.kh = w->shape[2];
  s.kw = w->shape[3];
  s.groups = attr_int(n, "group", 1);
  if (s.groups < 1 || s.ic % s.groups || s.oc % s.groups || w->shape[1] * s.groups != s.ic)
    return node_error(n, "channels (input " + std::to_string(s.ic) + ", weights " + std::to_string(w->shape[1]) +
                             " x group " + std::to_string(s.groups) + ", output " + std::to_string(s.oc) + ") do not match");
  if (b && (b->shape.size() != 1 || b->shape[0] != s.oc)) return node_error(n, "bias must have one value per output channel");
  const auto ks = attr_ints(n, "kernel_shape", {s.kh, s.kw});
  if (ks.size() != 2 || ks[0] != s.kh || ks[1] != s.kw) return node_error(n, "kernel_shape differs from the weights");
  WindowAxis ah, aw;
  const std::string bad = window_2d(n, s.ih, s.iw, s.kh, s.kw, false, &ah, &aw);
  if (!bad.empty()) return node_error(n, bad);
  if (ah.out <= 0 || aw.out <= 0) return node_error(n, "the input is smaller than the kernel");
  s.oh = ah.out;
  s.ow = aw.out;
  s.stride_h = ah.stride;
  s.stride_w = aw.stride;
  s.dil_h = ah.dil;
  s.dil_w = aw.dil;
  s.pad_top = ah.pad_begin;
  s.pad_left = aw.pad_begin;
  const std::string act = attr_string(n, "activation", "");
  if (act == "silu") p->act = Activation::kSilu;
  else if (act == "sigmoid") p->act = Activation::kSigmoid;
  else if (!act.empty()) return node_error(n, "activation '" + act + "' is not supported");
  return Status::Ok();
}

Status infer_conv(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  ConvParams p;
  IRTRACK_RETURN_IF_ERROR(conv_params(g, n, &p));
  outs->assign(1, TensorType{DType::kFloat32, {p.s.n, p.s.oc, p.s.oh, p.s.ow}});
  return Status::Ok();
}

class ConvKernel : public OpKernel {
 public:
  explicit ConvKernel(const ConvParams& p) : p_(p) {}
  Status run(const TensorRef* in, size_t n_in, const TensorRef* out, size_t, ThreadPool* pool) override {
    const float* bias = n_in > 2 && in[2].data ? in[2].as<const float>() : nullptr;
    const int64_t planes = p_.s.n * p_.s.oc;
    parallel_rows(pool, planes, conv2d_flops(p_.s), [&](size_t b, size_t e, int) {
      conv2d_reference(p_.s, in[0].as<const float>(), in[1].as<const float>(), bias, p_.act, out[0].as<float>(),
                       static_cast<int64_t>(b), static_cast<int64_t>(e));
    });
    return Status::Ok();
  }

 private:
  ConvParams p_;
};

// What the fast convolution kernels share: a slice of the session's scratch per thread, and
// work items (image, row) split over the pool, consecutive items of one image run as one range.
// The split is balanced (parallel_rows_balanced): an item's outputs do not depend on which
// thread computes it or on the range it is computed in (bit-identical at any thread count,
// tests/converter/test_golden_models.cpp), so a thread done early takes over `grain` items at
// a time from the end of a slower one's share.
class ScratchConvKernel : public OpKernel {
 public:
  ScratchConvKernel(size_t floats_per_thread, int threads) : per_thread_(floats_per_thread), threads_(threads) {}
  size_t scratch_floats() const override { return per_thread_ * static_cast<size_t>(threads_); }
  void bind_scratch(float* scratch) override { scratch_ = scratch; }
  // A residual Add fused in (residual_fusion.h): the step's input 3 is the Add's other
  // operand, the output is the Add's; residual_first: it is the Add's input 0.
  void fuse_residual(bool residual_first) {
    residual_ = true;
    residual_first_ = residual_first;
  }

 protected:
  // The fused residual Add over pixels [p0, p1) of every plane of image `img` of y (channels
  // planes of `plane` floats), just written by this work item: one IEEE addition per element,
  // with the Add's operands in its order (so even NaN payloads are the Add's). A no-op unless
  // fused and the step was given the residual.
  void add_residual(const TensorRef* in, size_t n_in, float* y, int64_t img, int64_t channels, int64_t plane, int64_t p0,
                    int64_t p1) const {
    if (!residual_ || n_in < 4 || !in[3].data || p1 <= p0) return;
    const float* r = in[3].as<const float>();
    const BinaryFastTable* t = binary_fast_table(active_isa());
    for (int64_t c = img * channels; c < (img + 1) * channels; ++c) {
      float* yc = y + c * plane + p0;
      const float* rc = r + c * plane + p0;
      const int64_t n = p1 - p0;
      const float* a = residual_first_ ? rc : yc;
      const float* b = residual_first_ ? yc : rc;
      if (t && t->row_f32(BinaryOp::kAdd, n, a, 1, b, 1, yc)) continue;
      for (int64_t i = 0; i < n; ++i) yc[i] = a[i] + b[i];
    }
  }

  // fn(image, first, last, scratch) over [0, images * per_image).
  template <class Fn>
  void run_ranges(ThreadPool* pool, int64_t images, int64_t per_image, int64_t flops, const Fn& fn, int64_t grain = 1) {
    auto body = [&](size_t b, size_t e, int thread) {
      float* scratch = scratch_ + static_cast<size_t>(thread % threads_) * per_thread_;
      for (size_t item = b; item < e;) {
        const int64_t img = static_cast<int64_t>(item) / per_image, first = static_cast<int64_t>(item) % per_image;
        const int64_t last = std::min<int64_t>(per_image, first + static_cast<int64_t>(e - item));
        fn(img, first, last, scratch);
        item += static_cast<size_t>(last - first);
      }
    };
    parallel_rows_balanced(pool, images * per_image, grain, flops, body);
  }

 private:
  size_t per_thread_;
  int threads_;
  float* scratch_ = nullptr;
  bool residual_ = false, residual_first_ = false;
};

// The SIMD kernels (kernels/conv/conv2d_fast.h), bit-identical to ConvKernel: weights packed
// once here, one scratch panel per thread, work split over output rows (or pixel ranges of
// a 1x1 convolution's flattened plane).
class FastConvKernel : public ScratchConvKernel {
 public:
  // oc_vectors: rows_oc (ConvPath::kDirectOc), which needs no scratch.
  FastConvKernel(const ConvParams& p, const Conv2dFastTable* t, const float* w, int threads, bool oc_vectors = false)
      : ScratchConvKernel(oc_vectors ? 0 : static_cast<size_t>(conv2d_fast_scratch_floats(p.s, t->lanes)), threads),
        p_(p),
        t_(t),
        oc_vectors_(oc_vectors) {
    depthwise_ = !oc_vectors && conv2d_is_depthwise(p.s);
    pointwise_ = !oc_vectors && conv2d_is_pointwise(p.s);
    if (oc_vectors) packed_ = conv2d_pack_weights_oc(p.s, w, t->lanes);
    else if (!depthwise_) packed_ = conv2d_pack_weights(p.s, w, t->mr);
  }
  Status run(const TensorRef* in, size_t n_in, const TensorRef* out, size_t, ThreadPool* pool) override {
    Conv2dFastArgs a;
    a.s = p_.s;
    a.x = in[0].as<const float>();
    a.w = depthwise_ ? in[1].as<const float>() : packed_.data();
    a.bias = n_in > 2 && in[2].data ? in[2].as<const float>() : nullptr;
    a.act = p_.act;
    a.y = out[0].as<float>();
    a.panel_len = conv2d_fast_panel_len(p_.s, t_->lanes);
    const int64_t per_image = pointwise_ ? (p_.s.oh * p_.s.ow + kPixelBlock - 1) / kPixelBlock : p_.s.oh;
    const int64_t plane = p_.s.oh * p_.s.ow;
    // Items are (image, row), or (image, pixel block) for 1x1.
    run_ranges(pool, p_.s.n, per_image, conv2d_flops(p_.s), [&](int64_t img, int64_t first, int64_t last, float* scratch) {
      if (pointwise_) {
        const int64_t p0 = first * kPixelBlock, p1 = std::min(last * kPixelBlock, plane);
        t_->pointwise(a, img, p0, p1, scratch);
        add_residual(in, n_in, a.y, img, p_.s.oc, plane, p0, p1);
        return;
      }
      if (depthwise_) t_->depthwise_rows(a, img, first, last, scratch);
      else if (oc_vectors_) t_->rows_oc(a, img, first, last, scratch);
      else t_->rows(a, img, first, last, scratch);
      add_residual(in, n_in, a.y, img, p_.s.oc, plane, first * p_.s.ow, last * p_.s.ow);
    });
    return Status::Ok();
  }

 private:
  // Pointwise work item: a multiple of every ISA's pixel block (2 or 3 vectors: 8, 16, 48), so
  // only the plane's end takes the partial-block path.
  static constexpr int64_t kPixelBlock = 192;
  ConvParams p_;
  const Conv2dFastTable* t_;
  bool oc_vectors_ = false, depthwise_ = false, pointwise_ = false;
  std::vector<float> packed_;
};

// Winograd F(2x2, 3x3) or F(4x4, 3x3) (kernels/conv/winograd.h) for 3x3 stride-1
// convolutions wide enough for it to beat the direct kernel: 2.25x / 4x fewer multiplications,
// not the reference's bits (within the tolerance tests/engine/test_winograd.cpp states). Work
// split over tile rows.
class WinogradConvKernel : public ScratchConvKernel {
 public:
  WinogradConvKernel(const ConvParams& p, const WinogradTable* t, const float* w, int m, int threads)
      : ScratchConvKernel(static_cast<size_t>(winograd_scratch_floats(p.s, m, t->lanes, t->mr)), threads),
        p_(p),
        t_(t),
        m_(m),
        packed_(winograd_pack_weights(p.s, w, m, t->mr)) {}
  Status run(const TensorRef* in, size_t n_in, const TensorRef* out, size_t, ThreadPool* pool) override {
    WinogradArgs a;
    a.s = p_.s;
    a.x = in[0].as<const float>();
    a.u = packed_.data();
    a.bias = n_in > 2 && in[2].data ? in[2].as<const float>() : nullptr;
    a.act = p_.act;
    a.y = out[0].as<float>();
    const auto rows = t_->rows_for(m_);
    // Pieces of at least 2 tile rows: a range packs its rows' tiles into whole vectors with one
    // spare lane per row, so single rows would leave more lanes idle.
    const int64_t plane = p_.s.oh * p_.s.ow;
    run_ranges(pool, p_.s.n, winograd_tile_rows(p_.s, m_), conv2d_flops(p_.s),
               [&](int64_t img, int64_t first, int64_t last, float* scratch) {
                 rows(a, img, first, last, scratch);
                 // Tile rows [first, last): output rows [first m, last m), the last clipped.
                 add_residual(in, n_in, a.y, img, p_.s.oc, plane, first * m_ * p_.s.ow,
                              std::min(last * m_, p_.s.oh) * p_.s.ow);
               }, 2);
    return Status::Ok();
  }

 private:
  ConvParams p_;
  const WinogradTable* t_;
  int m_;
  std::vector<float> packed_;
};

// A depthwise convolution and the 1x1 after it in one pass over row blocks (see
// create_fused_depthwise_pointwise); work items are row blocks of one image.
class FusedDepthwisePointwiseKernel : public ScratchConvKernel {
 public:
  // after: the second 1x1's parameters and weights, or null.
  FusedDepthwisePointwiseKernel(const ConvParams& dw, const ConvParams& pw, const Conv2dFastTable* t, const float* pw_w,
                                const ConvParams* after, const float* after_w, int threads)
      : ScratchConvKernel(
            static_cast<size_t>(conv2d_fused_scratch_floats(dw.s, pw.s, t->lanes, after ? &after->s : nullptr)), threads),
        dw_(dw),
        pw_(pw),
        t_(t),
        rows_(conv2d_fused_block_rows(dw.s.ow, t->lanes)),
        packed_(conv2d_pack_weights(pw.s, pw_w, t->mr)) {
    if (after) {
      after_ = *after;
      has_after_ = true;
      packed_after_ = conv2d_pack_weights(after->s, after_w, t->mr);
    }
  }
  Status run(const TensorRef* in, size_t n_in, const TensorRef* out, size_t, ThreadPool* pool) override {
    Conv2dFastArgs d, p, a;
    d.s = dw_.s;
    d.x = in[0].as<const float>();
    d.w = in[1].as<const float>();
    d.bias = in[2].data ? in[2].as<const float>() : nullptr;
    d.act = dw_.act;
    d.panel_len = conv2d_fast_panel_len(dw_.s, t_->lanes);
    p.s = pw_.s;
    p.w = packed_.data();
    p.bias = in[4].data ? in[4].as<const float>() : nullptr;
    p.act = pw_.act;
    p.y = has_after_ ? nullptr : out[0].as<float>();
    if (has_after_) {
      a.s = after_.s;
      a.w = packed_after_.data();
      a.bias = n_in > 6 && in[6].data ? in[6].as<const float>() : nullptr;
      a.act = after_.act;
      a.y = out[0].as<float>();
    }
    const int64_t oh = dw_.s.oh, blocks = (oh + rows_ - 1) / rows_;
    const int64_t flops = conv2d_flops(dw_.s) + conv2d_flops(pw_.s) + (has_after_ ? conv2d_flops(after_.s) : 0);
    run_ranges(pool, dw_.s.n, blocks, flops, [&](int64_t img, int64_t first, int64_t last, float* scratch) {
      t_->depthwise_pointwise_rows(d, p, has_after_ ? &a : nullptr, img, first * rows_, std::min(last * rows_, oh),
                                   scratch);
    });
    return Status::Ok();
  }

 private:
  ConvParams dw_, pw_, after_;
  bool has_after_ = false;
  std::vector<float> packed_after_;
  const Conv2dFastTable* t_;
  int64_t rows_;
  std::vector<float> packed_;
};

// Where Winograd wins over the direct kernel (bench_kernels, AVX-512, fastest of 3 runs, F4
// vs direct): 16 or more channels in and out (16 -> 16 at 128x160 0.52 vs 0.59 ms, 16 -> 32 at
// 64x80 0.22 vs 0.28, 32 -> 16 at 64x80 0.24 vs 0.27); not with 8 on either side (8 -> 16 at
// 64x80 0.103 vs 0.089 ms, 16 -> 8 0.114 vs 0.081).
bool winograd_wins(const Conv2dShape& s) { return winograd_applicable(s) && s.ic >= 16 && s.oc >= 16; }
// Where F(4x4) beats F(2x2): F4 needs 36 products per 16 outputs, F2 16 per 4, each over the
// share of lanes its tiles fill (winograd_lane_use: every tile row leaves one lane spare).
// With tile rows running on from one into the next, F4 won on every layer of
// bench/layer_shapes.csv (fastest of 3 runs: 256 -> 64 at 64x80 3.19 vs 4.67 ms, 64 -> 64 at
// 32x40 0.29 vs 0.37, 32 -> 32 at 32x40 0.11 vs 0.13, 64 -> 64 at 16x20 0.100 vs 0.111),
// where the products are 0.56-0.6 of F2's; F2 stays for planes up to 4 columns wide.
bool winograd_f4_wins(const Conv2dShape& s) {
  const double f4 = 36.0 / 16.0 / winograd_lane_use(s, 4), f2 = 16.0 / 4.0 / winograd_lane_use(s, 2);
  return f4 <= 0.7 * f2;
}

// Where the direct kernel vectorised over output channels (rows_oc) beats the one vectorised
// over pixels: strided layers (the backbone's 3x3 stride-2 and the AFPN's k x k stride-k
// downsamplings) with more than one vector of output channels, on AVX-512 and AVX2. AVX-512
// at first only on outputs narrower than 4 vectors, where the pixel kernel's blocks of up to 3
// vectors leave lanes idle (medians of 5 interleaved runs of bench_kernels' `direct_oc`
// against `fast`: 128 -> 256 3x3 s2 to 16x20 1541 vs 2864 us, 128 -> 128 to 32x40 2804 vs
// 2996, the downsamplings to 20 or 40 wide 0.39-0.87x; then 64 -> 64 to 64x80 3124 vs 2817
// and 16 -> 32 2x2 s2 to 64x80 236 vs 229). The sixteenth session measured the wide ones
// again on the same kind of VM (5 rounds each of `taskset -c 1 build/bench/bench_kernels
// --benchmark_filter=... --benchmark_enable_random_interleaving=true`), rows_oc faster in
// every round: 64 -> 64 to 64x80 2328-3204 vs 2694-4675 us, 16 -> 32 3x3 s2 to 128x160
// 1468-2257 vs 1630-2600, 16 -> 32 2x2 s2 to 64x80 207-217 vs 239-254; in hidden 256 + v11 at
// 1 thread (`irtrack infer ... --profile-nodes 400`, 3 alternating runs) model.3 2.33-2.37
// against 2.56-2.87 ms, model.1 1.49-1.55 against 1.54-1.72. On AVX2, whose pixel kernel has
// 4 x 2 accumulators, on every such layer of the models (0.58-0.78x, 3 interleaved runs with
// IRTRACK_ISA=avx2). Not measured on NEON, which keeps the pixel kernel.
bool direct_oc_wins(const Conv2dShape& s, int lanes) {
  if (!conv2d_oc_supported(s) || s.stride_w < 2 || s.oc <= lanes) return false;
  return lanes == 16 || lanes == 8;
}

// The one place the kernel for a layer is chosen (create_conv and conv_layers).
ConvPath choose_path(const ConvParams& p, const TensorInfo* w, const KernelOptions& k) {
  if (k.set != KernelSet::kFast) return ConvPath::kReference;
  // The fast paths need constant weights to pack (a weight computed at run time stays on the
  // reference path) and a shape they take.
  if (w->kind != TensorKind::kConstant || !w->data) return ConvPath::kReference;
  if (k.winograd && winograd_fast_table(active_isa()) && winograd_wins(p.s))
    return winograd_f4_wins(p.s) ? ConvPath::kWinogradF4 : ConvPath::kWinogradF2;
  if (!conv2d_fast_table(active_isa()) || !conv2d_fast_supported(p.s)) return ConvPath::kReference;
  if (conv2d_is_pointwise(p.s)) return ConvPath::kPointwise;
  if (conv2d_is_depthwise(p.s)) return ConvPath::kDepthwise;
  if (direct_oc_wins(p.s, conv2d_fast_table(active_isa())->lanes)) return ConvPath::kDirectOc;
  return ConvPath::kDirect;
}

// The fast kernel of `n` (any path but the reference), or the reference kernel.
Status create_conv_kernel(const Graph& g, const Node& n, const KernelOptions& k, std::unique_ptr<OpKernel>* out,
                          ScratchConvKernel** fast) {
  *fast = nullptr;
  ConvParams p;
  IRTRACK_RETURN_IF_ERROR(conv_params(g, n, &p));
  const TensorInfo* w = input_tensor(g, n, 1);
  const float* wd = reinterpret_cast<const float*>(w->data);
  const int threads = std::max(k.threads, 1);
  const ConvPath path = choose_path(p, w, k);
  switch (path) {
    case ConvPath::kWinogradF2:
    case ConvPath::kWinogradF4:
      *fast = new WinogradConvKernel(p, winograd_fast_table(active_isa()), wd, path == ConvPath::kWinogradF4 ? 4 : 2,
                                     threads);
      out->reset(*fast);
      break;
    case ConvPath::kDirect:
    case ConvPath::kPointwise:
    case ConvPath::kDepthwise:
    case ConvPath::kDirectOc:
      *fast = new FastConvKernel(p, conv2d_fast_table(active_isa()), wd, threads, path == ConvPath::kDirectOc);
      out->reset(*fast);
      break;
    case ConvPath::kReference:
      out->reset(new ConvKernel(p));
      break;
  }
  return Status::Ok();
}

Status create_conv(const Graph& g, const Node& n, const KernelOptions& k, std::unique_ptr<OpKernel>* out) {
  ScratchConvKernel* fast;
  return create_conv_kernel(g, n, k, out, &fast);
}

int64_t flops_conv(const Graph& g, const Node& n) {
  ConvParams p;
  if (!conv_params(g, n, &p).ok()) return 0;
  return conv2d_flops(p.s) + (n.inputs.size() > 2 && n.inputs[2] >= 0 ? p.s.n * p.s.oc * p.s.oh * p.s.ow : 0);
}

constexpr const char* kPathNames[] = {"reference",   "direct",      "pointwise", "depthwise",
                                      "winograd_f2", "winograd_f4", "direct_oc"};

}  // namespace

const char* conv_path_name(ConvPath p) { return kPathNames[static_cast<int>(p)]; }

bool parse_conv_path(const std::string& name, ConvPath* p) {
  for (int i = 0; i < static_cast<int>(sizeof kPathNames / sizeof kPathNames[0]); ++i)
    if (name == kPathNames[i]) {
      *p = static_cast<ConvPath>(i);
      return true;
    }
  return false;
}

ConvPath conv_node_path(const Graph& g, const Node& n, const KernelOptions& options) {
  ConvParams p;
  if (n.op != "Conv" || !conv_params(g, n, &p).ok()) return ConvPath::kReference;
  return choose_path(p, input_tensor(g, n, 1), options);
}

Status create_fused_depthwise_pointwise(const Graph& g, const Node& dw, const Node& pw, const Node* after,
                                        const KernelOptions& options, std::unique_ptr<OpKernel>* out) {
  ConvParams d, p, a;
  IRTRACK_RETURN_IF_ERROR(conv_params(g, dw, &d));
  IRTRACK_RETURN_IF_ERROR(conv_params(g, pw, &p));
  if (choose_path(d, input_tensor(g, dw, 1), options) != ConvPath::kDepthwise ||
      choose_path(p, input_tensor(g, pw, 1), options) != ConvPath::kPointwise || pw.inputs[0] != dw.outputs[0])
    return node_error(pw, "cannot be fused with '" + dw.name + "' (not a fast depthwise -> 1x1 pair)");
  if (after) {
    IRTRACK_RETURN_IF_ERROR(conv_params(g, *after, &a));
    if (choose_path(a, input_tensor(g, *after, 1), options) != ConvPath::kPointwise || after->inputs[0] != pw.outputs[0])
      return node_error(*after, "cannot be fused after '" + pw.name + "' (not a fast 1x1 reading it)");
  }
  out->reset(new FusedDepthwisePointwiseKernel(
      d, p, conv2d_fast_table(active_isa()), reinterpret_cast<const float*>(input_tensor(g, pw, 1)->data),
      after ? &a : nullptr, after ? reinterpret_cast<const float*>(input_tensor(g, *after, 1)->data) : nullptr,
      std::max(options.threads, 1)));
  return Status::Ok();
}

Status create_conv_residual_add(const Graph& g, const Node& conv, bool residual_first, const KernelOptions& options,
                                std::unique_ptr<OpKernel>* out) {
  ScratchConvKernel* fast;
  IRTRACK_RETURN_IF_ERROR(create_conv_kernel(g, conv, options, out, &fast));
  if (!fast) return node_error(conv, "cannot take a residual Add (not on a fast path)");
  fast->fuse_residual(residual_first);
  return Status::Ok();
}

Status conv_layers(const Graph& g, const KernelOptions& options, std::vector<ConvLayer>* out) {
  out->clear();
  for (const Node& n : g.nodes) {
    if (n.op != "Conv") continue;
    ConvParams p;
    IRTRACK_RETURN_IF_ERROR(conv_params(g, n, &p));
    ConvLayer l;
    l.node = n.name;
    l.s = p.s;
    l.act = p.act;
    l.bias = n.inputs.size() > 2 && n.inputs[2] >= 0;
    l.path = choose_path(p, input_tensor(g, n, 1), options);
    out->push_back(std::move(l));
  }
  return Status::Ok();
}

void register_conv_ops(std::vector<OpDef>* ops) { ops->push_back({"Conv", infer_conv, create_conv, flops_conv}); }

}  // namespace irtrack

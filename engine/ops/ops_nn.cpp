// MaxPool (2-D), Resize (last two axes; nearest and linear), Softmax (any axis), MatMul
// (NumPy batch broadcasting).
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "engine/ops/op_defs.h"
#include "engine/ops/op_support.h"
#include "engine/ops/window_geometry.h"
#include "kernels/gemm/matmul_reference.h"
#include "kernels/pool/maxpool_fast.h"
#include "kernels/resize/resize_fast.h"
#include "kernels/pool/maxpool_reference.h"
#include "kernels/resize/resize_reference.h"
#include "kernels/softmax/softmax_fast.h"
#include "kernels/softmax/softmax_reference.h"

namespace irtrack {
namespace {

// ---- MaxPool ----
Status pool_params(const Graph& g, const Node& n, Pool2dShape* s) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 1, 1, 0));
  if (n.outputs.size() != 1) return node_error(n, "the Indices output is not supported");
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {"auto_pad", "ceil_mode", "dilations", "kernel_shape", "pads", "storage_order", "strides"}));
  const TensorInfo* x = input_tensor(g, n, 0);
  if (x->dtype != DType::kFloat32) return node_error(n, "only float32 is supported");
  if (x->shape.size() != 4) return node_error(n, "only 2-D pooling (4-D input) is supported");
  const auto ks = attr_ints(n, "kernel_shape", {});
  if (ks.size() != 2 || ks[0] < 1 || ks[1] < 1) return node_error(n, "kernel_shape must hold two positive sizes");
  WindowAxis ah, aw;
  const std::string bad = window_2d(n, x->shape[2], x->shape[3], ks[0], ks[1], attr_int(n, "ceil_mode", 0) != 0, &ah, &aw);
  if (!bad.empty()) return node_error(n, bad);
  if (ah.out <= 0 || aw.out <= 0) return node_error(n, "the input is smaller than the window");
  if (ah.pad_begin >= ah.k * ah.dil || aw.pad_begin >= aw.k * aw.dil) return node_error(n, "padding exceeds the window");
  *s = Pool2dShape{x->shape[0], x->shape[1], x->shape[2], x->shape[3], ah.out, aw.out, ks[0], ks[1], ah.stride, aw.stride,
                   ah.pad_begin, aw.pad_begin, ah.dil, aw.dil};
  return Status::Ok();
}

Status infer_maxpool(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  Pool2dShape s;
  IRTRACK_RETURN_IF_ERROR(pool_params(g, n, &s));
  outs->assign(1, TensorType{DType::kFloat32, {s.n, s.c, s.oh, s.ow}});
  return Status::Ok();
}

// fast: the SIMD table (bit-identical; stride 1 along x), or null for the reference.
class MaxPoolKernel : public OpKernel {
 public:
  MaxPoolKernel(const Pool2dShape& s, const MaxPoolFastTable* fast) : s_(s), fast_(fast) {}
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t, ThreadPool* pool) override {
    parallel_rows(pool, s_.n * s_.c, s_.n * s_.c * s_.oh * s_.ow * s_.kh * s_.kw, [&](size_t b, size_t e, int) {
      if (fast_) fast_->maxpool(s_, in[0].as<const float>(), out[0].as<float>(), static_cast<int64_t>(b), static_cast<int64_t>(e));
      else maxpool2d_reference(s_, in[0].as<const float>(), out[0].as<float>(), static_cast<int64_t>(b), static_cast<int64_t>(e));
    });
    return Status::Ok();
  }

 private:
  Pool2dShape s_;
  const MaxPoolFastTable* fast_;
};

Status create_maxpool(const Graph& g, const Node& n, const KernelOptions& k, std::unique_ptr<OpKernel>* out) {
  Pool2dShape s;
  IRTRACK_RETURN_IF_ERROR(pool_params(g, n, &s));
  const MaxPoolFastTable* fast = k.set == KernelSet::kFast && s.stride_w == 1 ? maxpool_fast_table(active_isa()) : nullptr;
  out->reset(new MaxPoolKernel(s, fast));
  return Status::Ok();
}

// ---- Resize ----
struct ResizeParams {
  bool linear = false;
  ResizeCoord coord = ResizeCoord::kHalfPixel;
  ResizeNearest nearest = ResizeNearest::kRoundPreferFloor;
  std::vector<int64_t> out_shape;
  float scale_h = 1, scale_w = 1;
};

Status resize_params(const Graph& g, const Node& n, ResizeParams* p) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 1, 4, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {"antialias", "coordinate_transformation_mode", "cubic_coeff_a", "exclude_outside",
                                          "extrapolation_value", "mode", "nearest_mode"}));
  const TensorInfo* x = input_tensor(g, n, 0);
  if (x->dtype != DType::kFloat32) return node_error(n, "only float32 is supported");
  const size_t r = x->shape.size();
  if (r < 2) return node_error(n, "rank < 2 is not supported");
  const std::string mode = attr_string(n, "mode", "nearest");
  if (mode != "nearest" && mode != "linear") return node_error(n, "mode '" + mode + "' is not supported");
  p->linear = mode == "linear";
  if (attr_int(n, "antialias", 0)) return node_error(n, "antialias is not supported");
  if (attr_int(n, "exclude_outside", 0)) return node_error(n, "exclude_outside is not supported");
  const std::string ct = attr_string(n, "coordinate_transformation_mode", "half_pixel");
  if (ct == "half_pixel") p->coord = ResizeCoord::kHalfPixel;
  else if (ct == "pytorch_half_pixel") p->coord = ResizeCoord::kPytorchHalfPixel;
  else if (ct == "align_corners") p->coord = ResizeCoord::kAlignCorners;
  else if (ct == "asymmetric") p->coord = ResizeCoord::kAsymmetric;
  else if (ct == "tf_half_pixel_for_nearest" || ct == "tf_half_pixel_for_nn") p->coord = ResizeCoord::kTfHalfPixelForNearest;
  else return node_error(n, "coordinate_transformation_mode '" + ct + "' is not supported");
  const std::string nm = attr_string(n, "nearest_mode", "round_prefer_floor");
  if (nm == "round_prefer_floor") p->nearest = ResizeNearest::kRoundPreferFloor;
  else if (nm == "round_prefer_ceil") p->nearest = ResizeNearest::kRoundPreferCeil;
  else if (nm == "floor") p->nearest = ResizeNearest::kFloor;
  else if (nm == "ceil") p->nearest = ResizeNearest::kCeil;
  else return node_error(n, "nearest_mode '" + nm + "' is not supported");
  std::vector<double> scales;
  std::vector<int64_t> sizes;
  const TensorInfo* ts = input_tensor(g, n, 2);
  const TensorInfo* tz = input_tensor(g, n, 3);
  if (ts && ts->count() > 0) IRTRACK_RETURN_IF_ERROR(const_floats(g, n, 2, &scales));
  if (tz && tz->count() > 0) IRTRACK_RETURN_IF_ERROR(const_ints(g, n, 3, &sizes));
  if (scales.empty() == sizes.empty()) return node_error(n, "exactly one of scales and sizes must be given");
  p->out_shape = x->shape;
  std::vector<double> sc(r, 1.0);
  if (!scales.empty()) {
    if (scales.size() != r) return node_error(n, "scales length differs from the rank");
    for (size_t i = 0; i < r; ++i) {
      if (!(scales[i] > 0)) return node_error(n, "scale must be positive");
      sc[i] = scales[i];
      p->out_shape[i] = static_cast<int64_t>(std::floor(static_cast<double>(x->shape[i]) * static_cast<float>(scales[i])));
    }
  } else {
    if (sizes.size() != r) return node_error(n, "sizes length differs from the rank");
    for (size_t i = 0; i < r; ++i) {
      if (sizes[i] < 1) return node_error(n, "size must be positive");
      p->out_shape[i] = sizes[i];
      sc[i] = static_cast<double>(sizes[i]) / static_cast<double>(x->shape[i]);
    }
  }
  for (size_t i = 0; i + 2 < r; ++i)
    if (p->out_shape[i] != x->shape[i]) return node_error(n, "only the last two axes may be resized");
  for (int64_t d : p->out_shape) if (d < 1) return node_error(n, "empty output");
  p->scale_h = static_cast<float>(sc[r - 2]);
  p->scale_w = static_cast<float>(sc[r - 1]);
  return Status::Ok();
}

Status infer_resize(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  ResizeParams p;
  IRTRACK_RETURN_IF_ERROR(resize_params(g, n, &p));
  outs->assign(1, TensorType{DType::kFloat32, p.out_shape});
  return Status::Ok();
}

class ResizeKernel : public OpKernel {
 public:
  ResizeKernel(bool linear, ResizeAxisTaps th, ResizeAxisTaps tw) : linear_(linear), th_(std::move(th)), tw_(std::move(tw)) {}
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t, ThreadPool* pool) override {
    const NdShape& xs = in[0].shape;
    const int64_t ih = xs.d[xs.rank - 2], iw = xs.d[xs.rank - 1];
    const int64_t planes = xs.count() / (ih * iw);
    parallel_rows(pool, planes, out[0].shape.count() * 4, [&](size_t b, size_t e, int) {
      resize2d_reference(linear_, th_, tw_, in[0].as<const float>(), ih, iw, out[0].as<float>(), static_cast<int64_t>(b),
                         static_cast<int64_t>(e));
    });
    return Status::Ok();
  }

 private:
  bool linear_;
  ResizeAxisTaps th_, tw_;
};

// The SIMD resize (kernels/resize/resize_fast.h): bit-identical to ResizeKernel, with two
// rows of per-thread scratch.
class FastResizeKernel : public OpKernel {
 public:
  FastResizeKernel(const ResizeFastTable* t, bool linear, ResizeAxisTaps th, ResizeAxisTaps tw, int threads)
      : t_(t), linear_(linear), th_(std::move(th)), tw_(std::move(tw)), threads_(threads),
        per_thread_(static_cast<size_t>(resize_fast_scratch_floats(static_cast<int64_t>(tw_.i0.size())))) {}
  size_t scratch_floats() const override { return per_thread_ * static_cast<size_t>(threads_); }
  void bind_scratch(float* scratch) override { scratch_ = scratch; }
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t, ThreadPool* pool) override {
    const NdShape& xs = in[0].shape;
    const int64_t ih = xs.d[xs.rank - 2], iw = xs.d[xs.rank - 1];
    const int64_t planes = xs.count() / (ih * iw);
    parallel_rows(pool, planes, out[0].shape.count() * 4, [&](size_t b, size_t e, int thread) {
      t_->resize2d(linear_, th_, tw_, in[0].as<const float>(), ih, iw, out[0].as<float>(), static_cast<int64_t>(b),
                   static_cast<int64_t>(e), scratch_ + static_cast<size_t>(thread % threads_) * per_thread_);
    });
    return Status::Ok();
  }

 private:
  const ResizeFastTable* t_;
  bool linear_;
  ResizeAxisTaps th_, tw_;
  int threads_;
  size_t per_thread_;
  float* scratch_ = nullptr;
};

Status create_resize(const Graph& g, const Node& n, const KernelOptions& k, std::unique_ptr<OpKernel>* out) {
  ResizeParams p;
  IRTRACK_RETURN_IF_ERROR(resize_params(g, n, &p));
  const auto& xs = input_tensor(g, n, 0)->shape;
  const size_t r = xs.size();
  ResizeAxisTaps th = resize_axis_taps(p.linear, p.coord, p.nearest, xs[r - 2], p.out_shape[r - 2], p.scale_h);
  ResizeAxisTaps tw = resize_axis_taps(p.linear, p.coord, p.nearest, xs[r - 1], p.out_shape[r - 1], p.scale_w);
  const ResizeFastTable* fast = k.set == KernelSet::kFast ? resize_fast_table(active_isa()) : nullptr;
  if (fast) out->reset(new FastResizeKernel(fast, p.linear, std::move(th), std::move(tw), std::max(k.threads, 1)));
  else out->reset(new ResizeKernel(p.linear, std::move(th), std::move(tw)));
  return Status::Ok();
}

int64_t flops_resize(const Graph& g, const Node& n) {
  return 6 * g.tensors[static_cast<size_t>(n.outputs[0])].count();
}

// ---- Softmax (opset 13: one axis, default -1) ----
Status softmax_axis(const Graph& g, const Node& n, int64_t* axis) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 1, 1, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {"axis"}));
  const TensorInfo* x = input_tensor(g, n, 0);
  if (x->dtype != DType::kFloat32) return node_error(n, "only float32 is supported");
  // Before opset 13 Softmax flattened the tensor to 2-D at `axis` (default 1): other maths.
  const auto op = g.metadata.find("onnx.opset");
  if (op != g.metadata.end() && std::atoi(op->second.c_str()) < 13)
    return node_error(n, "Softmax before opset 13 (2-D coercion semantics) is not supported");
  return normalize_axis(n, attr_int(n, "axis", -1), static_cast<int64_t>(x->shape.size()), axis);
}

Status infer_softmax(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  int64_t axis;
  IRTRACK_RETURN_IF_ERROR(softmax_axis(g, n, &axis));
  const TensorInfo* x = input_tensor(g, n, 0);
  outs->assign(1, TensorType{x->dtype, x->shape});
  return Status::Ok();
}

// fast: the SIMD table (bit-identical), or null for the reference.
class SoftmaxKernel : public OpKernel {
 public:
  SoftmaxKernel(int64_t axis, const SoftmaxFastTable* fast) : axis_(axis), fast_(fast) {}
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t, ThreadPool* pool) override {
    const NdShape& s = in[0].shape;
    int64_t outer = 1, inner = 1;
    for (int j = 0; j < axis_; ++j) outer *= s.d[j];
    for (int j = static_cast<int>(axis_) + 1; j < s.rank; ++j) inner *= s.d[j];
    const int64_t len = s.d[axis_];
    const float* x = in[0].as<const float>();
    float* y = out[0].as<float>();
    if (fast_) {
      parallel_rows(pool, softmax_fast_items(outer, inner, fast_->lanes), s.count() * 4, [&](size_t b, size_t e, int) {
        fast_->softmax(x, y, outer, len, inner, static_cast<int64_t>(b), static_cast<int64_t>(e));
      });
      return Status::Ok();
    }
    parallel_rows(pool, outer * inner, s.count() * 4, [&](size_t b, size_t e, int) {
      softmax_reference(x, y, outer, len, inner, static_cast<int64_t>(b), static_cast<int64_t>(e));
    });
    return Status::Ok();
  }

 private:
  int64_t axis_;
  const SoftmaxFastTable* fast_;
};

const SoftmaxFastTable* fast_table(const KernelOptions& k) {
  return k.set == KernelSet::kFast ? softmax_fast_table(active_isa()) : nullptr;
}

Status create_softmax(const Graph& g, const Node& n, const KernelOptions& k, std::unique_ptr<OpKernel>* out) {
  int64_t axis;
  IRTRACK_RETURN_IF_ERROR(softmax_axis(g, n, &axis));
  out->reset(new SoftmaxKernel(axis, fast_table(k)));
  return Status::Ok();
}

int64_t flops_softmax(const Graph& g, const Node& n) { return 5 * g.tensors[static_cast<size_t>(n.outputs[0])].count(); }

// ---- MatMul ----
struct MatMulShape {
  std::vector<int64_t> batch;  // broadcast batch dims
  std::vector<int64_t> a_batch, b_batch;
  int64_t m = 1, k = 1, n = 1;
  std::vector<int64_t> out;
};

Status matmul_shape(const Graph& g, const Node& n, MatMulShape* s) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 2, 2, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {}));
  const TensorInfo* a = input_tensor(g, n, 0);
  const TensorInfo* b = input_tensor(g, n, 1);
  if (a->dtype != DType::kFloat32 || b->dtype != DType::kFloat32) return node_error(n, "only float32 is supported");
  if (a->shape.empty() || b->shape.empty()) return node_error(n, "scalar operands are not allowed");
  std::vector<int64_t> as = a->shape, bs = b->shape;
  const bool a1 = as.size() == 1, b1 = bs.size() == 1;
  if (a1) as.insert(as.begin(), 1);
  if (b1) bs.push_back(1);
  s->m = as[as.size() - 2];
  s->k = as.back();
  s->n = bs.back();
  if (bs[bs.size() - 2] != s->k)
    return node_error(n, "inner dimensions differ (" + std::to_string(s->k) + " vs " + std::to_string(bs[bs.size() - 2]) + ")");
  s->a_batch.assign(as.begin(), as.end() - 2);
  s->b_batch.assign(bs.begin(), bs.end() - 2);
  IRTRACK_RETURN_IF_ERROR(broadcast_shapes(n, s->a_batch, s->b_batch, &s->batch));
  if (s->batch.size() + 2 > static_cast<size_t>(kMaxRank)) return node_error(n, "rank too large");
  s->out = s->batch;
  if (!a1) s->out.push_back(s->m);
  if (!b1) s->out.push_back(s->n);
  return Status::Ok();
}

Status infer_matmul(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  MatMulShape s;
  IRTRACK_RETURN_IF_ERROR(matmul_shape(g, n, &s));
  outs->assign(1, TensorType{DType::kFloat32, s.out});
  return Status::Ok();
}

class MatMulKernel : public OpKernel {
 public:
  MatMulKernel(MatMulShape s, const SoftmaxFastTable* fast) : s_(std::move(s)), fast_(fast) {}
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t, ThreadPool* pool) override {
    NdShape bt, ab, bb;
    bt.rank = static_cast<int>(s_.batch.size());
    for (int i = 0; i < bt.rank; ++i) bt.d[i] = s_.batch[static_cast<size_t>(i)];
    ab.rank = static_cast<int>(s_.a_batch.size());
    for (int i = 0; i < ab.rank; ++i) ab.d[i] = s_.a_batch[static_cast<size_t>(i)];
    bb.rank = static_cast<int>(s_.b_batch.size());
    for (int i = 0; i < bb.rank; ++i) bb.d[i] = s_.b_batch[static_cast<size_t>(i)];
    int64_t sa[kMaxRank], sb[kMaxRank];
    broadcast_strides(ab, bt, sa);
    broadcast_strides(bb, bt, sb);
    const int64_t batches = bt.count(), m = s_.m, k = s_.k, nn = s_.n;
    const float* A = in[0].as<const float>();
    const float* B = in[1].as<const float>();
    float* C = out[0].as<float>();
    parallel_rows(pool, batches * m, batches * m * k * nn, [&](size_t lo, size_t hi, int) {
      // The rows of this range one batch element at a time, all of that element's rows in one
      // call (the fast kernel blocks several rows over each load of B).
      for (size_t r = lo; r < hi;) {
        const int64_t bi = static_cast<int64_t>(r) / m, row = static_cast<int64_t>(r) % m;
        const int64_t rows = std::min<int64_t>(m - row, static_cast<int64_t>(hi - r));
        int64_t rem = bi, oa = 0, ob = 0;
        for (int j = bt.rank - 1; j >= 0; --j) {
          const int64_t idx = rem % bt.d[j];
          rem /= bt.d[j];
          oa += idx * sa[j];
          ob += idx * sb[j];
        }
        // Batch strides count batch elements; each is an m*k (a) or k*n (b) matrix.
        if (fast_) fast_->matmul(A + oa * m * k, B + ob * k * nn, C + bi * m * nn, m, k, nn, row, row + rows);
        else matmul_reference(A + oa * m * k, B + ob * k * nn, C + bi * m * nn, m, k, nn, row, row + rows);
        r += static_cast<size_t>(rows);
      }
    });
    return Status::Ok();
  }

 private:
  MatMulShape s_;
  const SoftmaxFastTable* fast_;
};

Status create_matmul(const Graph& g, const Node& n, const KernelOptions& k, std::unique_ptr<OpKernel>* out) {
  MatMulShape s;
  IRTRACK_RETURN_IF_ERROR(matmul_shape(g, n, &s));
  out->reset(new MatMulKernel(std::move(s), fast_table(k)));
  return Status::Ok();
}

int64_t flops_matmul(const Graph& g, const Node& n) {
  MatMulShape s;
  if (!matmul_shape(g, n, &s).ok()) return 0;
  return 2 * shape_count(s.batch) * s.m * s.k * s.n;
}

// ---- BatchNormalization (inference form; a Conv's is folded away at conversion) ----
Status infer_batchnorm(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 5, 5, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {"epsilon", "momentum", "training_mode"}));
  if (attr_int(n, "training_mode", 0)) return node_error(n, "training_mode is not supported");
  const TensorInfo* x = input_tensor(g, n, 0);
  if (x->dtype != DType::kFloat32 || x->shape.size() < 2) return node_error(n, "needs a float32 input of rank >= 2");
  for (size_t i = 1; i < 5; ++i) {
    const TensorInfo* p = input_tensor(g, n, i);
    if (p->dtype != DType::kFloat32 || p->shape != std::vector<int64_t>{x->shape[1]})
      return node_error(n, "input " + std::to_string(i) + " must hold one float32 per channel");
  }
  outs->assign(1, TensorType{x->dtype, x->shape});
  return Status::Ok();
}

class BatchNormKernel : public OpKernel {
 public:
  explicit BatchNormKernel(float eps) : eps_(eps) {}
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t, ThreadPool*) override {
    const NdShape& s = in[0].shape;
    const int64_t c = s.d[1], inner = s.count() / (s.d[0] * c);
    const float *x = in[0].as<const float>(), *scale = in[1].as<const float>(), *bias = in[2].as<const float>(),
                *mean = in[3].as<const float>(), *var = in[4].as<const float>();
    float* y = out[0].as<float>();
    for (int64_t p = 0; p < s.d[0] * c; ++p) {
      const int64_t ch = p % c;
      const float sd = std::sqrt(var[ch] + eps_);
      for (int64_t i = 0; i < inner; ++i) y[p * inner + i] = (x[p * inner + i] - mean[ch]) / sd * scale[ch] + bias[ch];
    }
    return Status::Ok();
  }

 private:
  float eps_;
};

Status create_batchnorm(const Graph&, const Node& n, const KernelOptions&, std::unique_ptr<OpKernel>* out) {
  out->reset(new BatchNormKernel(static_cast<float>(attr_float(n, "epsilon", 1e-5))));
  return Status::Ok();
}

}  // namespace

void register_nn_ops(std::vector<OpDef>* ops) {
  ops->push_back({"MaxPool", infer_maxpool, create_maxpool, nullptr});
  ops->push_back({"Resize", infer_resize, create_resize, flops_resize});
  ops->push_back({"Softmax", infer_softmax, create_softmax, flops_softmax});
  ops->push_back({"MatMul", infer_matmul, create_matmul, flops_matmul});
  ops->push_back({"BatchNormalization", infer_batchnorm, create_batchnorm, nullptr});
}

}  // namespace irtrack

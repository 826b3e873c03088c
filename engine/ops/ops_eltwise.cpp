// Elementwise ops: Add, Sub, Mul, Div (NumPy broadcasting; float32, float64, int64, int32, uint8),
// Sigmoid, SiLU (irtrack's fused x * sigmoid(x)), Identity and Cast.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "engine/ops/op_defs.h"
#include "engine/ops/op_support.h"
#include "kernels/eltwise/activation_fast.h"
#include "kernels/eltwise/activation_reference.h"
#include "kernels/eltwise/binary_fast.h"
#include "kernels/eltwise/binary_reference.h"

namespace irtrack {
namespace {

// Below this many elements a kernel runs on the calling thread (waking workers costs more).
constexpr int64_t kParallelMin = 16384;

void run_split(ThreadPool* pool, int64_t items, int64_t work, const RangeFn& fn) {
  if (!pool || pool->threads() == 1 || work < kParallelMin) {
    fn(0, static_cast<size_t>(items), 0);
    return;
  }
  pool->parallel_for(static_cast<size_t>(items), fn);
}

bool binary_dtype_ok(DType d) {
  return d == DType::kFloat32 || d == DType::kFloat64 || d == DType::kInt64 || d == DType::kInt32 || d == DType::kUint8;
}

Status infer_binary(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 2, 2, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {}));
  const TensorInfo* a = input_tensor(g, n, 0);
  const TensorInfo* b = input_tensor(g, n, 1);
  if (a->dtype != b->dtype)
    return node_error(n, std::string("input dtypes differ (") + dtype_name(a->dtype) + " vs " + dtype_name(b->dtype) + ")");
  if (!binary_dtype_ok(a->dtype)) return node_error(n, std::string("dtype ") + dtype_name(a->dtype) + " is not supported");
  TensorType t;
  t.dtype = a->dtype;
  IRTRACK_RETURN_IF_ERROR(broadcast_shapes(n, a->shape, b->shape, &t.shape));
  outs->assign(1, t);
  return Status::Ok();
}

// Merges adjacent axes that both operands walk contiguously (stride[j] = stride[j+1] * d[j+1],
// broadcast axes included: 0 = 0 * d) and drops axes of size 1, so rows get long: [1,C,H,W] *
// [1,1,H,W] becomes C rows of H*W. Rows stay at most kMaxRow elements, so there are rows to
// split over threads. The elements and their operations are unchanged, only the loops.
constexpr int64_t kMaxRow = 65536;
void coalesce(NdShape* s, int64_t* sa, int64_t* sb) {
  int r = 0;  // axes kept so far; the last one (r - 1) is open for merging
  for (int j = 0; j < s->rank; ++j) {
    if (s->d[j] == 1 && s->rank > 1) continue;  // contributes nothing to any offset
    if (r > 0 && sa[r - 1] == sa[j] * s->d[j] && sb[r - 1] == sb[j] * s->d[j] && s->d[r - 1] * s->d[j] <= kMaxRow) {
      s->d[r - 1] *= s->d[j];
      sa[r - 1] = sa[j];
      sb[r - 1] = sb[j];
      continue;
    }
    s->d[r] = s->d[j];
    sa[r] = sa[j];
    sb[r] = sb[j];
    ++r;
  }
  if (r == 0) {  // every axis had size 1: one element
    s->d[0] = 1;
    sa[0] = sb[0] = 0;
    r = 1;
  }
  s->rank = r;
}

class BinaryKernel : public OpKernel {
 public:
  // `fast`: the SIMD float32 rows (kernels/eltwise/binary_fast.h), or null for the reference.
  BinaryKernel(BinaryOp op, const BinaryFastTable* fast) : op_(op), fast_(fast) {}
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t, ThreadPool* pool) override {
    NdShape os = out[0].shape;
    int64_t sa[kMaxRank], sb[kMaxRank];
    broadcast_strides(in[0].shape, os, sa);
    broadcast_strides(in[1].shape, os, sb);
    coalesce(&os, sa, sb);
    const int64_t rows = os.rank ? binary_rows(os) : 1;
    auto body = [&](size_t b, size_t e, int) {
      switch (out[0].dtype) {
        case DType::kFloat32: dispatch<float>(in, out, os, sa, sb, b, e); break;
        case DType::kFloat64: dispatch<double>(in, out, os, sa, sb, b, e); break;
        case DType::kInt64: dispatch<int64_t>(in, out, os, sa, sb, b, e); break;
        case DType::kInt32: dispatch<int32_t>(in, out, os, sa, sb, b, e); break;
        case DType::kUint8: dispatch<uint8_t>(in, out, os, sa, sb, b, e); break;
        default: break;
      }
    };
    run_split(pool, rows, os.count(), body);
    return Status::Ok();
  }

 private:
  template <class T>
  void dispatch(const TensorRef* in, const TensorRef* out, const NdShape& os, const int64_t* sa, const int64_t* sb,
                size_t b, size_t e) const {
    if constexpr (std::is_same_v<T, float>) {
      if (fast_) {
        binary_fast_f32(*fast_, op_, os, in[0].as<const float>(), sa, in[1].as<const float>(), sb, out[0].as<float>(),
                        static_cast<int64_t>(b), static_cast<int64_t>(e));
        return;
      }
    }
    binary_reference<T>(op_, os, in[0].as<const T>(), sa, in[1].as<const T>(), sb, out[0].as<T>(),
                        static_cast<int64_t>(b), static_cast<int64_t>(e));
  }
  BinaryOp op_;
  const BinaryFastTable* fast_;
};

template <BinaryOp kOp>
Status create_binary(const Graph&, const Node&, const KernelOptions& k, std::unique_ptr<OpKernel>* out) {
  out->reset(new BinaryKernel(kOp, k.set == KernelSet::kFast ? binary_fast_table(active_isa()) : nullptr));
  return Status::Ok();
}

// In place over an input with the output's shape and dtype (not a broadcast one).
int inplace_binary(const Graph& g, const Node& n) {
  const TensorInfo& o = g.tensors[static_cast<size_t>(n.outputs[0])];
  for (int i = 0; i < 2; ++i) {
    const TensorInfo* x = input_tensor(g, n, static_cast<size_t>(i));
    if (x && x->shape == o.shape && x->dtype == o.dtype) return i;
  }
  return -1;
}

// Same shape and dtype by construction (activations, Identity, the reshaping ops' copies).
int inplace_first(const Graph&, const Node&) { return 0; }

int64_t flops_binary(const Graph& g, const Node& n) {
  const TensorInfo& o = g.tensors[static_cast<size_t>(n.outputs[0])];
  return o.dtype == DType::kFloat32 ? o.count() : 0;
}

Status infer_unary_float(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 1, 1, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {}));
  const TensorInfo* x = input_tensor(g, n, 0);
  if (x->dtype != DType::kFloat32) return node_error(n, std::string("dtype ") + dtype_name(x->dtype) + " is not supported (float32 only)");
  outs->assign(1, TensorType{x->dtype, x->shape});
  return Status::Ok();
}

// fast: the SIMD table (bit-identical), or null for the reference.
class ActivationKernel : public OpKernel {
 public:
  ActivationKernel(Activation a, const ActivationFastTable* fast) : act_(a), fast_(fast) {}
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t, ThreadPool* pool) override {
    const int64_t n = out[0].shape.count();
    const int64_t blocks = (n + 4095) / 4096;
    auto body = [&](size_t b, size_t e, int) {
      const int64_t lo = static_cast<int64_t>(b) * 4096, hi = std::min<int64_t>(static_cast<int64_t>(e) * 4096, n);
      if (hi <= lo) return;
      const float* src = in[0].as<const float>() + lo;
      float* dst = out[0].as<float>() + lo;
      if (fast_) fast_->rows(act_, src, dst, static_cast<size_t>(hi - lo));
      else activation_reference(act_, src, dst, static_cast<size_t>(hi - lo));
    };
    run_split(pool, blocks, n, body);
    return Status::Ok();
  }

 private:
  Activation act_;
  const ActivationFastTable* fast_;
};

template <Activation kAct>
Status create_activation(const Graph&, const Node&, const KernelOptions& k, std::unique_ptr<OpKernel>* out) {
  out->reset(new ActivationKernel(kAct, k.set == KernelSet::kFast ? activation_fast_table(active_isa()) : nullptr));
  return Status::Ok();
}

int64_t flops_activation(const Graph& g, const Node& n) {
  return 4 * g.tensors[static_cast<size_t>(n.outputs[0])].count();  // exp counted as one
}

// Identity: a copy (the memory plan may alias it later).
Status infer_identity(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 1, 1, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {}));
  const TensorInfo* x = input_tensor(g, n, 0);
  outs->assign(1, TensorType{x->dtype, x->shape});
  return Status::Ok();
}

class CopyKernel : public OpKernel {
 public:
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t, ThreadPool*) override {
    const size_t bytes = static_cast<size_t>(out[0].shape.count()) * dtype_size(out[0].dtype);
    if (bytes && in[0].data != out[0].data) std::memmove(out[0].data, in[0].data, bytes);
    return Status::Ok();
  }
};

Status create_copy(const Graph&, const Node&, const KernelOptions&, std::unique_ptr<OpKernel>* out) {
  out->reset(new CopyKernel);
  return Status::Ok();
}

// Cast: between the numeric dtypes. Float -> integer truncates toward zero (C++ and
// NumPy's astype); out-of-range and NaN values are an error at run time rather than UB.
Status cast_dtype(const Node& n, DType* to) {
  switch (attr_int(n, "to", 0)) {
    case 1: *to = DType::kFloat32; return Status::Ok();
    case 11: *to = DType::kFloat64; return Status::Ok();
    case 7: *to = DType::kInt64; return Status::Ok();
    case 6: *to = DType::kInt32; return Status::Ok();
    case 2: *to = DType::kUint8; return Status::Ok();
    case 3: *to = DType::kInt8; return Status::Ok();
    case 9: *to = DType::kBool; return Status::Ok();
    default: return node_error(n, "Cast to ONNX type " + std::to_string(attr_int(n, "to", 0)) + " is not supported");
  }
}

Status infer_cast(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 1, 1, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {"to", "saturate"}));
  TensorType t;
  IRTRACK_RETURN_IF_ERROR(cast_dtype(n, &t.dtype));
  t.shape = input_tensor(g, n, 0)->shape;
  outs->assign(1, t);
  return Status::Ok();
}

template <class T>
double load_as_double(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return static_cast<double>(v);
}

template <class T>
bool store_from_double(double v, uint8_t* p) {
  T out;
  if constexpr (std::is_same_v<T, float> || std::is_same_v<T, double>) {
    out = static_cast<T>(v);
  } else if constexpr (std::is_same_v<T, bool>) {
    out = v != 0.0;
  } else {
    if (std::isnan(v)) return false;
    const double t = std::trunc(v);
    // (double)max + 1 is exact (a power of two) for every integer type here.
    if (t < static_cast<double>(std::numeric_limits<T>::min()) ||
        t >= static_cast<double>(std::numeric_limits<T>::max()) + 1.0)
      return false;
    out = static_cast<T>(t);
  }
  std::memcpy(p, &out, sizeof out);
  return true;
}

class CastKernel : public OpKernel {
 public:
  explicit CastKernel(std::string label) : label_(std::move(label)) {}
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t, ThreadPool*) override {
    const int64_t n = out[0].shape.count();
    const size_t si = dtype_size(in[0].dtype), so = dtype_size(out[0].dtype);
    const uint8_t* src = static_cast<const uint8_t*>(in[0].data);
    uint8_t* dst = static_cast<uint8_t*>(out[0].data);
    for (int64_t i = 0; i < n; ++i) {
      const uint8_t* p = src + static_cast<size_t>(i) * si;
      // int64 -> int64 / int64 -> float keep their exact integer path (no double rounding).
      if (in[0].dtype == DType::kInt64 && out[0].dtype == DType::kInt64) {
        std::memcpy(dst + i * 8, p, 8);
        continue;
      }
      double v = 0;
      switch (in[0].dtype) {
        case DType::kFloat32: v = load_as_double<float>(p); break;
        case DType::kFloat64: v = load_as_double<double>(p); break;
        case DType::kInt64: {
          int64_t x;
          std::memcpy(&x, p, 8);
          if (out[0].dtype == DType::kFloat32) {
            const float f = static_cast<float>(x);
            std::memcpy(dst + i * 4, &f, 4);
            continue;
          }
          v = static_cast<double>(x);
          break;
        }
        case DType::kInt32: v = load_as_double<int32_t>(p); break;
        case DType::kUint8: v = load_as_double<uint8_t>(p); break;
        case DType::kInt8: v = load_as_double<int8_t>(p); break;
        case DType::kBool: v = p[0] ? 1.0 : 0.0; break;
      }
      uint8_t* q = dst + static_cast<size_t>(i) * so;
      bool ok = true;
      switch (out[0].dtype) {
        case DType::kFloat32: ok = store_from_double<float>(v, q); break;
        case DType::kFloat64: ok = store_from_double<double>(v, q); break;
        case DType::kInt64: ok = store_from_double<int64_t>(v, q); break;
        case DType::kInt32: ok = store_from_double<int32_t>(v, q); break;
        case DType::kUint8: ok = store_from_double<uint8_t>(v, q); break;
        case DType::kInt8: ok = store_from_double<int8_t>(v, q); break;
        case DType::kBool: ok = store_from_double<bool>(v, q); break;
      }
      if (!ok) return Status::Error(label_ + ": value " + std::to_string(v) + " does not fit the target type");
    }
    return Status::Ok();
  }

 private:
  std::string label_;
};

Status create_cast(const Graph&, const Node& n, const KernelOptions&, std::unique_ptr<OpKernel>* out) {
  out->reset(new CastKernel(node_label(n)));
  return Status::Ok();
}

}  // namespace

void register_eltwise_ops(std::vector<OpDef>* ops) {
  ops->push_back({"Add", infer_binary, create_binary<BinaryOp::kAdd>, flops_binary, inplace_binary});
  ops->push_back({"Sub", infer_binary, create_binary<BinaryOp::kSub>, flops_binary, inplace_binary});
  ops->push_back({"Mul", infer_binary, create_binary<BinaryOp::kMul>, flops_binary, inplace_binary});
  ops->push_back({"Div", infer_binary, create_binary<BinaryOp::kDiv>, flops_binary, inplace_binary});
  ops->push_back({"Sigmoid", infer_unary_float, create_activation<Activation::kSigmoid>, flops_activation, inplace_first});
  ops->push_back({"SiLU", infer_unary_float, create_activation<Activation::kSilu>, flops_activation, inplace_first});
  ops->push_back({"Identity", infer_identity, create_copy, nullptr, inplace_first});
  ops->push_back({"Cast", infer_cast, create_cast, nullptr});
}

// Shared with the other op files: a plain copy kernel (Reshape and friends).
Status create_copy_kernel(std::unique_ptr<OpKernel>* out) { return create_copy(Graph(), Node(), KernelOptions(), out); }
void parallel_rows(ThreadPool* pool, int64_t items, int64_t work, const RangeFn& fn) { run_split(pool, items, work, fn); }

void parallel_rows_balanced(ThreadPool* pool, int64_t items, int64_t grain, int64_t work, const RangeFn& fn) {
  if (!pool || pool->threads() == 1 || work < kParallelMin) {
    fn(0, static_cast<size_t>(items), 0);
    return;
  }
  pool->parallel_for_balanced(static_cast<size_t>(items), static_cast<size_t>(std::max<int64_t>(grain, 1)), fn);
}

}  // namespace irtrack

// Shape-only ops: Shape, Reshape, Flatten, Squeeze, Unsqueeze (opset 13 forms: shapes and axes
// come as constant inputs). Their data is a copy; Shape writes its input's dimensions.
#include <algorithm>
#include <cstring>

#include "engine/ops/op_defs.h"
#include "engine/ops/op_support.h"

namespace irtrack {
namespace {

Status infer_shape_op(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 1, 1, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {"start", "end"}));
  const int64_t r = static_cast<int64_t>(input_tensor(g, n, 0)->shape.size());
  int64_t start = attr_int(n, "start", 0), end = attr_int(n, "end", r);
  if (start < 0) start += r;
  if (end < 0) end += r;
  start = std::clamp<int64_t>(start, 0, r);
  end = std::clamp<int64_t>(end, 0, r);
  outs->assign(1, TensorType{DType::kInt64, {std::max<int64_t>(end - start, 0)}});
  return Status::Ok();
}

class ShapeKernel : public OpKernel {
 public:
  explicit ShapeKernel(int64_t start) : start_(start) {}
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t, ThreadPool*) override {
    for (int64_t i = 0; i < out[0].shape.d[0]; ++i) out[0].as<int64_t>()[i] = in[0].shape.d[start_ + i];
    return Status::Ok();
  }

 private:
  int64_t start_;
};

Status create_shape_op(const Graph& g, const Node& n, const KernelOptions&, std::unique_ptr<OpKernel>* out) {
  const int64_t r = static_cast<int64_t>(input_tensor(g, n, 0)->shape.size());
  int64_t start = attr_int(n, "start", 0);
  if (start < 0) start += r;
  out->reset(new ShapeKernel(std::clamp<int64_t>(start, 0, r)));
  return Status::Ok();
}

Status create_copy_op(const Graph&, const Node&, const KernelOptions&, std::unique_ptr<OpKernel>* out) { return create_copy_kernel(out); }
// The reshaping ops' output is the input's bytes: in place, the copy is skipped.
int inplace_copy(const Graph&, const Node&) { return 0; }

Status infer_reshape(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 2, 2, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {"allowzero"}));
  const TensorInfo* x = input_tensor(g, n, 0);
  std::vector<int64_t> spec;
  IRTRACK_RETURN_IF_ERROR(const_ints(g, n, 1, &spec));
  const bool allowzero = attr_int(n, "allowzero", 0) != 0;
  std::vector<int64_t> s(spec.size());
  int64_t known = 1, infer_at = -1;
  for (size_t i = 0; i < spec.size(); ++i) {
    if (spec[i] == -1) {
      if (infer_at >= 0) return node_error(n, "more than one -1 in the target shape");
      infer_at = static_cast<int64_t>(i);
      continue;
    }
    if (spec[i] < -1) return node_error(n, "negative dimension " + std::to_string(spec[i]));
    if (spec[i] == 0 && !allowzero) {
      if (i >= x->shape.size()) return node_error(n, "0 copies a dimension the input does not have");
      s[i] = x->shape[i];
    } else {
      s[i] = spec[i];
    }
    known *= s[i];
  }
  const int64_t total = x->count();
  if (infer_at >= 0) {
    if (known == 0 || total % known) return node_error(n, "cannot infer -1: " + std::to_string(total) + " elements");
    s[static_cast<size_t>(infer_at)] = total / known;
  } else if (known != total) {
    return node_error(n, "target shape holds " + std::to_string(known) + " elements, the input " + std::to_string(total));
  }
  outs->assign(1, TensorType{x->dtype, s});
  return Status::Ok();
}

Status infer_flatten(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 1, 1, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {"axis"}));
  const TensorInfo* x = input_tensor(g, n, 0);
  const int64_t r = static_cast<int64_t>(x->shape.size());
  int64_t axis = attr_int(n, "axis", 1);
  if (axis < -r || axis > r) return node_error(n, "axis " + std::to_string(axis) + " out of range");
  if (axis < 0) axis += r;
  int64_t a = 1, b = 1;
  for (int64_t i = 0; i < r; ++i) (i < axis ? a : b) *= x->shape[static_cast<size_t>(i)];
  outs->assign(1, TensorType{x->dtype, {a, b}});
  return Status::Ok();
}

// Axes of Squeeze/Unsqueeze: the constant second input (opset 13) or the attribute (older).
Status axes_of(const Graph& g, const Node& n, std::vector<int64_t>* axes, bool* given) {
  *given = true;
  if (input_tensor(g, n, 1)) return const_ints(g, n, 1, axes);
  if (has_attr(n, "axes")) {
    *axes = attr_ints(n, "axes", {});
    return Status::Ok();
  }
  *given = false;
  return Status::Ok();
}

Status infer_squeeze(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 1, 2, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {"axes"}));
  const TensorInfo* x = input_tensor(g, n, 0);
  const int64_t r = static_cast<int64_t>(x->shape.size());
  std::vector<int64_t> axes;
  bool given = false;
  IRTRACK_RETURN_IF_ERROR(axes_of(g, n, &axes, &given));
  std::vector<bool> drop(static_cast<size_t>(r), false);
  if (!given) {
    for (int64_t i = 0; i < r; ++i) drop[static_cast<size_t>(i)] = x->shape[static_cast<size_t>(i)] == 1;
  }
  for (int64_t a : axes) {
    int64_t k;
    IRTRACK_RETURN_IF_ERROR(normalize_axis(n, a, r, &k));
    if (x->shape[static_cast<size_t>(k)] != 1) return node_error(n, "axis " + std::to_string(a) + " is not of size 1");
    drop[static_cast<size_t>(k)] = true;
  }
  TensorType t{x->dtype, {}};
  for (int64_t i = 0; i < r; ++i)
    if (!drop[static_cast<size_t>(i)]) t.shape.push_back(x->shape[static_cast<size_t>(i)]);
  outs->assign(1, t);
  return Status::Ok();
}

Status infer_unsqueeze(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 1, 2, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {"axes"}));
  const TensorInfo* x = input_tensor(g, n, 0);
  std::vector<int64_t> axes;
  bool given = false;
  IRTRACK_RETURN_IF_ERROR(axes_of(g, n, &axes, &given));
  if (!given) return node_error(n, "axes are required");
  const int64_t r = static_cast<int64_t>(x->shape.size() + axes.size());
  std::vector<bool> ins(static_cast<size_t>(r), false);
  for (int64_t a : axes) {
    int64_t k;
    IRTRACK_RETURN_IF_ERROR(normalize_axis(n, a, r, &k));
    if (ins[static_cast<size_t>(k)]) return node_error(n, "axis " + std::to_string(a) + " repeated");
    ins[static_cast<size_t>(k)] = true;
  }
  TensorType t{x->dtype, {}};
  size_t j = 0;
  for (int64_t i = 0; i < r; ++i) t.shape.push_back(ins[static_cast<size_t>(i)] ? 1 : x->shape[j++]);
  outs->assign(1, t);
  return Status::Ok();
}

}  // namespace

void register_shape_ops(std::vector<OpDef>* ops) {
  ops->push_back({"Shape", infer_shape_op, create_shape_op, nullptr});
  ops->push_back({"Reshape", infer_reshape, create_copy_op, nullptr, inplace_copy});
  ops->push_back({"Flatten", infer_flatten, create_copy_op, nullptr, inplace_copy});
  ops->push_back({"Squeeze", infer_squeeze, create_copy_op, nullptr, inplace_copy});
  ops->push_back({"Unsqueeze", infer_unsqueeze, create_copy_op, nullptr, inplace_copy});
}

}  // namespace irtrack

// Data-movement ops: Concat, Split, Slice, Transpose, Gather, Expand. All move bytes only
// (exact for every dtype) through strided_copy or block copies.
#include <algorithm>
#include <cstring>
#include <limits>

#include "engine/ops/op_defs.h"
#include "engine/ops/op_support.h"
#include "engine/ops/slice_plan.h"
#include "kernels/tensor/strided_copy.h"

namespace irtrack {
namespace {

void parallel_strided_copy(ThreadPool* pool, size_t es, const NdShape& dims, const uint8_t* src, const int64_t* ss,
                           uint8_t* dst) {
  if (dims.count() == 0) return;
  int64_t rows = 1;
  for (int j = 0; j + 1 < dims.rank; ++j) rows *= dims.d[j];
  if (dims.rank == 0) rows = 1;
  parallel_rows(pool, rows, dims.count(), [&](size_t b, size_t e, int) {
    strided_copy_rows(es, dims, src, ss, dst, static_cast<int64_t>(b), static_cast<int64_t>(e));
  });
}

// ---- Concat ----
Status infer_concat(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  if (n.inputs.empty() || n.outputs.size() != 1) return node_error(n, "needs inputs and one output");
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {"axis"}));
  const TensorInfo* a = input_tensor(g, n, 0);
  if (!a) return node_error(n, "input 0 is omitted");
  int64_t axis;
  IRTRACK_RETURN_IF_ERROR(normalize_axis(n, attr_int(n, "axis", 0), static_cast<int64_t>(a->shape.size()), &axis));
  TensorType t{a->dtype, a->shape};
  t.shape[static_cast<size_t>(axis)] = 0;
  for (size_t i = 0; i < n.inputs.size(); ++i) {
    const TensorInfo* b = input_tensor(g, n, i);
    if (!b) return node_error(n, "input " + std::to_string(i) + " is omitted");
    if (b->dtype != a->dtype || b->shape.size() != a->shape.size())
      return node_error(n, "input " + std::to_string(i) + " differs in dtype or rank");
    for (size_t d = 0; d < a->shape.size(); ++d)
      if (static_cast<int64_t>(d) != axis && b->shape[d] != a->shape[d])
        return node_error(n, "input " + std::to_string(i) + " differs in dimension " + std::to_string(d));
    t.shape[static_cast<size_t>(axis)] += b->shape[static_cast<size_t>(axis)];
  }
  outs->assign(1, t);
  return Status::Ok();
}

class ConcatKernel : public OpKernel {
 public:
  explicit ConcatKernel(int64_t axis) : axis_(axis) {}
  Status run(const TensorRef* in, size_t n_in, const TensorRef* out, size_t, ThreadPool*) override {
    const NdShape& os = out[0].shape;
    const size_t es = dtype_size(out[0].dtype);
    int64_t outer = 1, inner = 1;
    for (int j = 0; j < axis_; ++j) outer *= os.d[j];
    for (int j = static_cast<int>(axis_) + 1; j < os.rank; ++j) inner *= os.d[j];
    const size_t out_block = static_cast<size_t>(os.d[axis_] * inner) * es;
    uint8_t* dst = out[0].as<uint8_t>();
    size_t at = 0;
    for (size_t i = 0; i < n_in; ++i) {
      const size_t block = static_cast<size_t>(in[i].shape.d[axis_] * inner) * es;
      const uint8_t* src = in[i].as<const uint8_t>();
      for (int64_t o = 0; o < outer; ++o) {
        uint8_t* to = dst + static_cast<size_t>(o) * out_block + at;
        const uint8_t* from = src + static_cast<size_t>(o) * block;
        if (block && to != from) std::memcpy(to, from, block);  // equal: the plan placed it there
      }
      at += block;
    }
    return Status::Ok();
  }

 private:
  int64_t axis_;
};

// Byte offsets of consecutive pieces along `axis` of a tensor with shape `whole`, when every
// axis before it has size 1 (each piece is then one contiguous range).
bool piece_offsets(const std::vector<int64_t>& whole, DType dt, int64_t axis, const std::vector<int64_t>& sizes,
                   std::vector<int64_t>* offsets) {
  for (int64_t j = 0; j < axis; ++j)
    if (whole[static_cast<size_t>(j)] != 1) return false;
  int64_t inner = static_cast<int64_t>(dtype_size(dt));
  for (size_t j = static_cast<size_t>(axis) + 1; j < whole.size(); ++j) inner *= whole[j];
  offsets->clear();
  int64_t at = 0;
  for (int64_t s : sizes) {
    offsets->push_back(at);
    at += s * inner;
  }
  return true;
}

bool views_concat(const Graph& g, const Node& n, ViewSpec* spec) {
  const TensorInfo& o = g.tensors[static_cast<size_t>(n.outputs[0])];
  int64_t axis;
  if (!normalize_axis(n, attr_int(n, "axis", 0), static_cast<int64_t>(o.shape.size()), &axis).ok()) return false;
  std::vector<int64_t> sizes;
  for (size_t i = 0; i < n.inputs.size(); ++i) sizes.push_back(input_tensor(g, n, i)->shape[static_cast<size_t>(axis)]);
  spec->inputs_in_output = true;
  return piece_offsets(o.shape, o.dtype, axis, sizes, &spec->offsets);
}

Status create_concat(const Graph& g, const Node& n, const KernelOptions&, std::unique_ptr<OpKernel>* out) {
  int64_t axis;
  IRTRACK_RETURN_IF_ERROR(normalize_axis(n, attr_int(n, "axis", 0), static_cast<int64_t>(input_tensor(g, n, 0)->shape.size()), &axis));
  out->reset(new ConcatKernel(axis));
  return Status::Ok();
}

// ---- Split ----
Status split_sizes(const Graph& g, const Node& n, int64_t* axis, std::vector<int64_t>* sizes) {
  const TensorInfo* x = input_tensor(g, n, 0);
  IRTRACK_RETURN_IF_ERROR(normalize_axis(n, attr_int(n, "axis", 0), static_cast<int64_t>(x->shape.size()), axis));
  const int64_t dim = x->shape[static_cast<size_t>(*axis)];
  const size_t parts = n.outputs.size();
  if (input_tensor(g, n, 1)) {
    IRTRACK_RETURN_IF_ERROR(const_ints(g, n, 1, sizes));
  } else if (has_attr(n, "split")) {
    *sizes = attr_ints(n, "split", {});
  } else {
    // Equal parts; with num_outputs (opset 18) the last part may be smaller.
    const int64_t k = static_cast<int64_t>(parts);
    const int64_t each = has_attr(n, "num_outputs") ? (dim + k - 1) / k : dim / k;
    if (!has_attr(n, "num_outputs") && dim % k) return node_error(n, "dimension " + std::to_string(dim) + " does not split evenly");
    sizes->assign(parts, each);
    sizes->back() = dim - each * (k - 1);
  }
  if (sizes->size() != parts) return node_error(n, "split sizes do not match the outputs");
  int64_t sum = 0;
  for (int64_t s : *sizes) {
    if (s < 0) return node_error(n, "negative split size");
    sum += s;
  }
  if (sum != dim) return node_error(n, "split sizes sum to " + std::to_string(sum) + ", the axis is " + std::to_string(dim));
  return Status::Ok();
}

Status infer_split(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 1, 2, 0));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {"axis", "split", "num_outputs"}));
  if (n.outputs.empty()) return node_error(n, "no outputs");
  int64_t axis;
  std::vector<int64_t> sizes;
  IRTRACK_RETURN_IF_ERROR(split_sizes(g, n, &axis, &sizes));
  const TensorInfo* x = input_tensor(g, n, 0);
  outs->clear();
  for (int64_t s : sizes) {
    TensorType t{x->dtype, x->shape};
    t.shape[static_cast<size_t>(axis)] = s;
    outs->push_back(t);
  }
  return Status::Ok();
}

class SplitKernel : public OpKernel {
 public:
  explicit SplitKernel(int64_t axis) : axis_(axis) {}
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t n_out, ThreadPool*) override {
    const NdShape& xs = in[0].shape;
    const size_t es = dtype_size(in[0].dtype);
    int64_t outer = 1, inner = 1;
    for (int j = 0; j < axis_; ++j) outer *= xs.d[j];
    for (int j = static_cast<int>(axis_) + 1; j < xs.rank; ++j) inner *= xs.d[j];
    const size_t in_block = static_cast<size_t>(xs.d[axis_] * inner) * es;
    const uint8_t* src = in[0].as<const uint8_t>();
    size_t at = 0;
    for (size_t i = 0; i < n_out; ++i) {
      const size_t block = static_cast<size_t>(out[i].shape.d[axis_] * inner) * es;
      uint8_t* dst = out[i].as<uint8_t>();
      for (int64_t o = 0; o < outer; ++o) {
        uint8_t* to = dst + static_cast<size_t>(o) * block;
        const uint8_t* from = src + static_cast<size_t>(o) * in_block + at;
        if (block && to != from) std::memcpy(to, from, block);  // equal: the plan placed it there
      }
      at += block;
    }
    return Status::Ok();
  }

 private:
  int64_t axis_;
};

bool views_split(const Graph& g, const Node& n, ViewSpec* spec) {
  int64_t axis;
  std::vector<int64_t> sizes;
  if (!split_sizes(g, n, &axis, &sizes).ok()) return false;
  const TensorInfo* x = input_tensor(g, n, 0);
  spec->inputs_in_output = false;
  return piece_offsets(x->shape, x->dtype, axis, sizes, &spec->offsets);
}

Status create_split(const Graph& g, const Node& n, const KernelOptions&, std::unique_ptr<OpKernel>* out) {
  int64_t axis;
  std::vector<int64_t> sizes;
  IRTRACK_RETURN_IF_ERROR(split_sizes(g, n, &axis, &sizes));
  out->reset(new SplitKernel(axis));
  return Status::Ok();
}

// ---- Slice ----
}  // namespace

Status slice_plan(const Graph& g, const Node& n, SlicePlan* p) {
  const TensorInfo* x = input_tensor(g, n, 0);
  const int64_t r = static_cast<int64_t>(x->shape.size());
  std::vector<int64_t> starts, ends, axes, steps;
  IRTRACK_RETURN_IF_ERROR(const_ints(g, n, 1, &starts));
  IRTRACK_RETURN_IF_ERROR(const_ints(g, n, 2, &ends));
  if (input_tensor(g, n, 3)) {
    IRTRACK_RETURN_IF_ERROR(const_ints(g, n, 3, &axes));
  } else {
    for (size_t i = 0; i < starts.size(); ++i) axes.push_back(static_cast<int64_t>(i));
  }
  if (input_tensor(g, n, 4)) IRTRACK_RETURN_IF_ERROR(const_ints(g, n, 4, &steps));
  else steps.assign(starts.size(), 1);
  if (ends.size() != starts.size() || axes.size() != starts.size() || steps.size() != starts.size())
    return node_error(n, "starts, ends, axes and steps differ in length");
  p->start.assign(static_cast<size_t>(r), 0);
  p->step.assign(static_cast<size_t>(r), 1);
  p->len.assign(x->shape.begin(), x->shape.end());
  std::vector<bool> seen(static_cast<size_t>(r), false);
  for (size_t i = 0; i < starts.size(); ++i) {
    int64_t a;
    IRTRACK_RETURN_IF_ERROR(normalize_axis(n, axes[i], r, &a));
    if (seen[static_cast<size_t>(a)]) return node_error(n, "axis repeated");
    seen[static_cast<size_t>(a)] = true;
    const int64_t dim = x->shape[static_cast<size_t>(a)], step = steps[i];
    if (step == 0) return node_error(n, "step 0");
    int64_t s = starts[i], e = ends[i];
    if (s < 0) s = s < -dim ? 0 - (step < 0) : s + dim;  // far-negative: before the first element
    if (e < 0) e = e < -dim ? -1 : e + dim;
    if (step > 0) {
      s = std::clamp<int64_t>(s, 0, dim);
      e = std::clamp<int64_t>(e, 0, dim);
    } else {
      s = std::clamp<int64_t>(s, -1, dim - 1);
      e = std::clamp<int64_t>(e, -1, dim - 1);
    }
    int64_t len = step > 0 ? (e - s + step - 1) / step : (s - e + (-step) - 1) / (-step);
    len = std::max<int64_t>(len, 0);
    p->start[static_cast<size_t>(a)] = len ? s : 0;
    p->step[static_cast<size_t>(a)] = step;
    p->len[static_cast<size_t>(a)] = len;
  }
  return Status::Ok();
}

namespace {

Status infer_slice(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 3, 5, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {}));
  SlicePlan p;
  IRTRACK_RETURN_IF_ERROR(slice_plan(g, n, &p));
  outs->assign(1, TensorType{input_tensor(g, n, 0)->dtype, p.len});
  return Status::Ok();
}

// The byte offset of a slice that is one contiguous range of its input, or -1: every axis
// before the first cut axis has size 1, the cut axis has step 1 (or keeps one element), and
// every axis after it is whole with step 1. (The C2f / C3k2 halves of a batch-1 NCHW tensor.)
int64_t contiguous_slice_offset(const std::vector<int64_t>& dims, DType dt, const SlicePlan& p) {
  const size_t r = dims.size();
  size_t cut = 0;
  while (cut < r && p.len[cut] == dims[cut] && (p.step[cut] == 1 || dims[cut] == 1)) ++cut;
  if (cut == r) return 0;  // the whole input
  for (size_t j = 0; j < cut; ++j)
    if (dims[j] != 1) return -1;
  if (p.len[cut] == 0 || (p.step[cut] != 1 && p.len[cut] != 1)) return -1;
  int64_t inner = static_cast<int64_t>(dtype_size(dt));
  for (size_t j = cut + 1; j < r; ++j) {
    if (p.len[j] != dims[j] || (p.step[j] != 1 && dims[j] != 1)) return -1;
    inner *= dims[j];
  }
  return p.start[cut] * inner;
}

class SliceKernel : public OpKernel {
 public:
  explicit SliceKernel(SlicePlan p) : p_(std::move(p)) {}
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t, ThreadPool* pool) override {
    const NdShape& xs = in[0].shape;
    int64_t st[kMaxRank], ss[kMaxRank], off = 0;
    xs.strides(st);
    for (int j = 0; j < xs.rank; ++j) {
      off += p_.start[static_cast<size_t>(j)] * st[j];
      ss[j] = st[j] * p_.step[static_cast<size_t>(j)];
    }
    const size_t es = dtype_size(in[0].dtype);
    const uint8_t* src = in[0].as<const uint8_t>() + off * static_cast<int64_t>(es);
    // The plan placed a contiguous slice's output where it lies in the input (views_slice):
    // nothing to copy. Only a contiguous slice can have src == dst with other data beside it.
    if (src == out[0].as<uint8_t>()) return Status::Ok();
    parallel_strided_copy(pool, es, out[0].shape, src, ss, out[0].as<uint8_t>());
    return Status::Ok();
  }

 private:
  SlicePlan p_;
};

bool views_slice(const Graph& g, const Node& n, ViewSpec* spec) {
  SlicePlan p;
  if (!slice_plan(g, n, &p).ok()) return false;
  const TensorInfo* x = input_tensor(g, n, 0);
  const int64_t at = contiguous_slice_offset(x->shape, x->dtype, p);
  if (at < 0) return false;
  spec->inputs_in_output = false;
  spec->offsets.assign(1, at);
  return true;
}

Status create_slice(const Graph& g, const Node& n, const KernelOptions&, std::unique_ptr<OpKernel>* out) {
  SlicePlan p;
  IRTRACK_RETURN_IF_ERROR(slice_plan(g, n, &p));
  out->reset(new SliceKernel(std::move(p)));
  return Status::Ok();
}

// ---- Transpose ----
Status transpose_perm(const Graph& g, const Node& n, std::vector<int64_t>* perm) {
  const int64_t r = static_cast<int64_t>(input_tensor(g, n, 0)->shape.size());
  std::vector<int64_t> dflt;
  for (int64_t i = r - 1; i >= 0; --i) dflt.push_back(i);
  *perm = attr_ints(n, "perm", dflt);
  if (static_cast<int64_t>(perm->size()) != r) return node_error(n, "perm length differs from the rank");
  std::vector<bool> seen(static_cast<size_t>(r), false);
  for (int64_t& p : *perm) {
    IRTRACK_RETURN_IF_ERROR(normalize_axis(n, p, r, &p));
    if (seen[static_cast<size_t>(p)]) return node_error(n, "perm repeats an axis");
    seen[static_cast<size_t>(p)] = true;
  }
  return Status::Ok();
}

Status infer_transpose(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 1, 1, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {"perm"}));
  std::vector<int64_t> perm;
  IRTRACK_RETURN_IF_ERROR(transpose_perm(g, n, &perm));
  const TensorInfo* x = input_tensor(g, n, 0);
  TensorType t{x->dtype, {}};
  for (int64_t p : perm) t.shape.push_back(x->shape[static_cast<size_t>(p)]);
  outs->assign(1, t);
  return Status::Ok();
}

class TransposeKernel : public OpKernel {
 public:
  explicit TransposeKernel(std::vector<int64_t> perm) : perm_(std::move(perm)) {}
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t, ThreadPool* pool) override {
    int64_t st[kMaxRank], ss[kMaxRank];
    in[0].shape.strides(st);
    for (size_t j = 0; j < perm_.size(); ++j) ss[j] = st[perm_[j]];
    parallel_strided_copy(pool, dtype_size(in[0].dtype), out[0].shape, in[0].as<const uint8_t>(), ss, out[0].as<uint8_t>());
    return Status::Ok();
  }

 private:
  std::vector<int64_t> perm_;
};

Status create_transpose(const Graph& g, const Node& n, const KernelOptions&, std::unique_ptr<OpKernel>* out) {
  std::vector<int64_t> perm;
  IRTRACK_RETURN_IF_ERROR(transpose_perm(g, n, &perm));
  out->reset(new TransposeKernel(std::move(perm)));
  return Status::Ok();
}

// ---- Expand ----
Status infer_expand(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 2, 2, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {}));
  std::vector<int64_t> shape;
  IRTRACK_RETURN_IF_ERROR(const_ints(g, n, 1, &shape));
  const TensorInfo* x = input_tensor(g, n, 0);
  TensorType t{x->dtype, {}};
  IRTRACK_RETURN_IF_ERROR(broadcast_shapes(n, x->shape, shape, &t.shape));
  outs->assign(1, t);
  return Status::Ok();
}

class ExpandKernel : public OpKernel {
 public:
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t, ThreadPool* pool) override {
    int64_t ss[kMaxRank];
    broadcast_strides(in[0].shape, out[0].shape, ss);
    parallel_strided_copy(pool, dtype_size(in[0].dtype), out[0].shape, in[0].as<const uint8_t>(), ss, out[0].as<uint8_t>());
    return Status::Ok();
  }
};

Status create_expand(const Graph&, const Node&, const KernelOptions&, std::unique_ptr<OpKernel>* out) {
  out->reset(new ExpandKernel);
  return Status::Ok();
}

// ---- Gather ----
Status infer_gather(const Graph& g, const Node& n, std::vector<TensorType>* outs) {
  IRTRACK_RETURN_IF_ERROR(check_arity(n, 2, 2, 1));
  IRTRACK_RETURN_IF_ERROR(check_attrs(n, {"axis"}));
  const TensorInfo* x = input_tensor(g, n, 0);
  const TensorInfo* idx = input_tensor(g, n, 1);
  if (idx->dtype != DType::kInt64 && idx->dtype != DType::kInt32) return node_error(n, "indices must be int64 or int32");
  int64_t axis;
  IRTRACK_RETURN_IF_ERROR(normalize_axis(n, attr_int(n, "axis", 0), static_cast<int64_t>(x->shape.size()), &axis));
  TensorType t{x->dtype, {}};
  for (int64_t i = 0; i < axis; ++i) t.shape.push_back(x->shape[static_cast<size_t>(i)]);
  for (int64_t d : idx->shape) t.shape.push_back(d);
  for (size_t i = static_cast<size_t>(axis) + 1; i < x->shape.size(); ++i) t.shape.push_back(x->shape[i]);
  outs->assign(1, t);
  return Status::Ok();
}

class GatherKernel : public OpKernel {
 public:
  GatherKernel(int64_t axis, std::string label) : axis_(axis), label_(std::move(label)) {}
  Status run(const TensorRef* in, size_t, const TensorRef* out, size_t, ThreadPool*) override {
    const NdShape& xs = in[0].shape;
    const size_t es = dtype_size(in[0].dtype);
    int64_t outer = 1, inner = 1;
    for (int j = 0; j < axis_; ++j) outer *= xs.d[j];
    for (int j = static_cast<int>(axis_) + 1; j < xs.rank; ++j) inner *= xs.d[j];
    const int64_t dim = xs.d[axis_], n_idx = in[1].shape.count();
    const size_t block = static_cast<size_t>(inner) * es;
    const uint8_t* src = in[0].as<const uint8_t>();
    uint8_t* dst = out[0].as<uint8_t>();
    for (int64_t k = 0; k < n_idx; ++k) {
      int64_t i = in[1].dtype == DType::kInt64 ? in[1].as<const int64_t>()[k] : in[1].as<const int32_t>()[k];
      if (i < -dim || i >= dim) return Status::Error(label_ + ": index " + std::to_string(i) + " out of range [" + std::to_string(-dim) + ", " + std::to_string(dim) + ")");
      if (i < 0) i += dim;
      for (int64_t o = 0; o < outer; ++o)
        if (block)
          std::memcpy(dst + static_cast<size_t>(o * n_idx + k) * block, src + static_cast<size_t>(o * dim + i) * block, block);
    }
    return Status::Ok();
  }

 private:
  int64_t axis_;
  std::string label_;
};

Status create_gather(const Graph& g, const Node& n, const KernelOptions&, std::unique_ptr<OpKernel>* out) {
  int64_t axis;
  IRTRACK_RETURN_IF_ERROR(normalize_axis(n, attr_int(n, "axis", 0), static_cast<int64_t>(input_tensor(g, n, 0)->shape.size()), &axis));
  out->reset(new GatherKernel(axis, node_label(n)));
  return Status::Ok();
}

}  // namespace

void register_movement_ops(std::vector<OpDef>* ops) {
  ops->push_back({"Concat", infer_concat, create_concat, nullptr, nullptr, views_concat});
  ops->push_back({"Split", infer_split, create_split, nullptr, nullptr, views_split});
  ops->push_back({"Slice", infer_slice, create_slice, nullptr, nullptr, views_slice});
  ops->push_back({"Transpose", infer_transpose, create_transpose, nullptr});
  ops->push_back({"Expand", infer_expand, create_expand, nullptr});
  ops->push_back({"Gather", infer_gather, create_gather, nullptr});
}

}  // namespace irtrack

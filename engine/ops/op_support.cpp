// Op definition helpers (see op_support.h).
#include "engine/ops/op_support.h"

#include <cstring>

namespace irtrack {

std::string node_label(const Node& n) { return "node '" + n.name + "' (" + n.op + ")"; }
Status node_error(const Node& n, const std::string& what) { return Status::Error(node_label(n) + ": " + what); }

namespace {
const Attribute* find_attr(const Node& n, const char* name) {
  const auto it = n.attributes.find(name);
  return it == n.attributes.end() ? nullptr : &it->second;
}
}  // namespace

bool has_attr(const Node& n, const char* name) { return find_attr(n, name) != nullptr; }

int64_t attr_int(const Node& n, const char* name, int64_t dflt) {
  const Attribute* a = find_attr(n, name);
  return a && a->kind == Attribute::kInt ? a->i : dflt;
}
double attr_float(const Node& n, const char* name, double dflt) {
  const Attribute* a = find_attr(n, name);
  return a && a->kind == Attribute::kFloat ? a->f : dflt;
}
std::string attr_string(const Node& n, const char* name, const std::string& dflt) {
  const Attribute* a = find_attr(n, name);
  return a && a->kind == Attribute::kString ? a->s : dflt;
}
std::vector<int64_t> attr_ints(const Node& n, const char* name, const std::vector<int64_t>& dflt) {
  const Attribute* a = find_attr(n, name);
  return a && a->kind == Attribute::kInts ? a->ints : dflt;
}

Status check_attrs(const Node& n, const std::vector<const char*>& known) {
  for (const auto& kv : n.attributes) {
    bool ok = false;
    for (const char* k : known) ok = ok || kv.first == k;
    if (!ok) return node_error(n, "attribute '" + kv.first + "' is not supported");
  }
  return Status::Ok();
}

const TensorInfo* input_tensor(const Graph& g, const Node& n, size_t i) {
  if (i >= n.inputs.size() || n.inputs[i] < 0) return nullptr;
  return &g.tensors[static_cast<size_t>(n.inputs[i])];
}

Status check_arity(const Node& n, size_t min_in, size_t max_in, size_t n_out) {
  if (n.inputs.size() < min_in || n.inputs.size() > max_in)
    return node_error(n, std::to_string(n.inputs.size()) + " inputs (expected " + std::to_string(min_in) +
                             (max_in != min_in ? " to " + std::to_string(max_in) : std::string()) + ")");
  for (size_t i = 0; i < min_in; ++i)
    if (n.inputs[i] < 0) return node_error(n, "required input " + std::to_string(i) + " is omitted");
  if (n_out && n.outputs.size() != n_out)
    return node_error(n, std::to_string(n.outputs.size()) + " outputs (expected " + std::to_string(n_out) + ")");
  return Status::Ok();
}

Status const_ints(const Graph& g, const Node& n, size_t i, std::vector<int64_t>* out) {
  const TensorInfo* t = input_tensor(g, n, i);
  if (!t || t->kind != TensorKind::kConstant || (!t->data && t->count() > 0))
    return node_error(n, "input " + std::to_string(i) + " must be a constant (it sets a shape or an index)");
  const int64_t c = t->count();
  out->resize(static_cast<size_t>(c));
  for (int64_t k = 0; k < c; ++k) {
    if (t->dtype == DType::kInt64) {
      int64_t v;
      std::memcpy(&v, t->data + k * 8, 8);
      (*out)[static_cast<size_t>(k)] = v;
    } else if (t->dtype == DType::kInt32) {
      int32_t v;
      std::memcpy(&v, t->data + k * 4, 4);
      (*out)[static_cast<size_t>(k)] = v;
    } else {
      return node_error(n, "input " + std::to_string(i) + " must be int64 or int32, not " + dtype_name(t->dtype));
    }
  }
  return Status::Ok();
}

Status const_floats(const Graph& g, const Node& n, size_t i, std::vector<double>* out) {
  const TensorInfo* t = input_tensor(g, n, i);
  if (!t || t->kind != TensorKind::kConstant || (!t->data && t->count() > 0))
    return node_error(n, "input " + std::to_string(i) + " must be a constant");
  const int64_t c = t->count();
  out->resize(static_cast<size_t>(c));
  for (int64_t k = 0; k < c; ++k) {
    if (t->dtype == DType::kFloat32) {
      float v;
      std::memcpy(&v, t->data + k * 4, 4);
      (*out)[static_cast<size_t>(k)] = v;
    } else if (t->dtype == DType::kFloat64) {
      double v;
      std::memcpy(&v, t->data + k * 8, 8);
      (*out)[static_cast<size_t>(k)] = v;
    } else {
      return node_error(n, "input " + std::to_string(i) + " must be float32 or float64");
    }
  }
  return Status::Ok();
}

Status normalize_axis(const Node& n, int64_t axis, int64_t rank, int64_t* out) {
  if (axis < -rank || axis >= rank)
    return node_error(n, "axis " + std::to_string(axis) + " out of range for rank " + std::to_string(rank));
  *out = axis < 0 ? axis + rank : axis;
  return Status::Ok();
}

Status broadcast_shapes(const Node& n, const std::vector<int64_t>& a, const std::vector<int64_t>& b,
                        std::vector<int64_t>* out) {
  const size_t r = std::max(a.size(), b.size());
  std::vector<int64_t> s(r);
  for (size_t i = 0; i < r; ++i) {
    const int64_t da = i < r - a.size() ? 1 : a[i - (r - a.size())];
    const int64_t db = i < r - b.size() ? 1 : b[i - (r - b.size())];
    if (da != db && da != 1 && db != 1)
      return node_error(n, "shapes do not broadcast (dimension " + std::to_string(i) + ": " + std::to_string(da) +
                               " vs " + std::to_string(db) + ")");
    s[i] = da == 1 ? db : da;
  }
  *out = std::move(s);
  return Status::Ok();
}

Status to_nd(const Node& n, const std::vector<int64_t>& shape, NdShape* out) {
  if (shape.size() > static_cast<size_t>(kMaxRank))
    return node_error(n, "rank " + std::to_string(shape.size()) + " exceeds " + std::to_string(kMaxRank));
  out->rank = static_cast<int>(shape.size());
  for (size_t i = 0; i < shape.size(); ++i) out->d[i] = shape[i];
  return Status::Ok();
}

void broadcast_strides(const NdShape& in, const NdShape& out, int64_t* strides) {
  int64_t own[kMaxRank];
  in.strides(own);
  const int off = out.rank - in.rank;
  for (int i = 0; i < out.rank; ++i) {
    const int j = i - off;
    strides[i] = (j < 0 || in.d[j] == 1) ? 0 : own[j];
  }
}

std::string shape_text(const std::vector<int64_t>& s) {
  std::string t = "[";
  for (size_t i = 0; i < s.size(); ++i) t += (i ? "," : "") + std::to_string(s[i]);
  return t + "]";
}

int64_t shape_count(const std::vector<int64_t>& s) {
  int64_t c = 1;
  for (int64_t d : s) c *= d;
  return c;
}

}  // namespace irtrack

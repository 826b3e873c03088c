// Test helper: builds small graphs by hand (inputs, float constants, nodes).
#pragma once

#include <cstring>
#include <string>
#include <vector>

#include "engine/graph/graph.h"

namespace irtrack::testing_graph {

inline int32_t input(Graph* g, const std::string& name, std::vector<int64_t> shape, DType dt = DType::kFloat32) {
  TensorInfo t;
  t.name = name;
  t.kind = TensorKind::kInput;
  t.dtype = dt;
  t.shape = std::move(shape);
  const int32_t id = g->add_tensor(std::move(t));
  g->inputs.push_back(id);
  return id;
}

template <class T>
int32_t constant(Graph* g, const std::string& name, std::vector<int64_t> shape, const std::vector<T>& values, DType dt) {
  TensorInfo t;
  t.name = name;
  t.kind = TensorKind::kConstant;
  t.dtype = dt;
  t.shape = std::move(shape);
  t.owned.resize(values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(t.owned.data(), values.data(), t.owned.size());
  t.data = t.owned.data();
  t.bytes = t.owned.size();
  return g->add_tensor(std::move(t));
}

inline int32_t fconst(Graph* g, const std::string& name, std::vector<int64_t> shape, const std::vector<float>& v) {
  return constant<float>(g, name, std::move(shape), v, DType::kFloat32);
}
inline int32_t iconst(Graph* g, const std::string& name, std::vector<int64_t> shape, const std::vector<int64_t>& v) {
  return constant<int64_t>(g, name, std::move(shape), v, DType::kInt64);
}

inline int32_t activation(Graph* g, const std::string& name) {
  TensorInfo t;
  t.name = name;
  return g->add_tensor(std::move(t));
}

inline Node& node(Graph* g, const std::string& op, std::vector<int32_t> in, std::vector<int32_t> out,
                  const std::string& name = "") {
  Node n;
  n.op = op;
  n.name = name.empty() ? "/" + op : name;
  n.inputs = std::move(in);
  n.outputs = std::move(out);
  g->nodes.push_back(std::move(n));
  return g->nodes.back();
}

// Graph outputs carry their declared shape (the session checks it against the computed one).
inline void output(Graph* g, int32_t id, std::vector<int64_t> shape) {
  g->tensors[static_cast<size_t>(id)].kind = TensorKind::kOutput;
  g->tensors[static_cast<size_t>(id)].shape = std::move(shape);
  g->outputs.push_back(id);
}

inline Attribute ints(std::vector<int64_t> v) {
  Attribute a;
  a.kind = Attribute::kInts;
  a.ints = std::move(v);
  return a;
}
inline Attribute integer(int64_t v) {
  Attribute a;
  a.kind = Attribute::kInt;
  a.i = v;
  return a;
}
inline Attribute text(const std::string& s) {
  Attribute a;
  a.kind = Attribute::kString;
  a.s = s;
  return a;
}

}  // namespace irtrack::testing_graph

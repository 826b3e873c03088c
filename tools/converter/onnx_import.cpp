// ONNX import (see onnx_import.h).
#include "tools/converter/onnx_import.h"

#include <onnx/onnx_pb.h>

#include <cstring>
#include <map>
#include <set>

#include "engine/io/file_io.h"

namespace irtrack {
namespace {

// The ops the YOLO11 / P2 / AFPN exports need, and the Shape/Gather/Cast chains other
// exporters emit (issue 2's list).
const std::set<std::string>& supported_ops() {
  static const std::set<std::string> ops = {
      "Add", "BatchNormalization", "Cast", "Concat", "Constant", "Conv", "Div", "Expand", "Flatten",
      "Gather", "Identity", "MatMul", "MaxPool", "Mul", "Reshape", "Resize", "Shape", "Sigmoid",
      "Slice", "Softmax", "Split", "Squeeze", "Sub", "Transpose", "Unsqueeze"};
  return ops;
}

Status dtype_of(int onnx_type, const std::string& tensor, DType* out) {
  switch (onnx_type) {
    case onnx::TensorProto::FLOAT: *out = DType::kFloat32; return Status::Ok();
    case onnx::TensorProto::DOUBLE: *out = DType::kFloat64; return Status::Ok();
    case onnx::TensorProto::INT64: *out = DType::kInt64; return Status::Ok();
    case onnx::TensorProto::INT32: *out = DType::kInt32; return Status::Ok();
    case onnx::TensorProto::UINT8: *out = DType::kUint8; return Status::Ok();
    case onnx::TensorProto::INT8: *out = DType::kInt8; return Status::Ok();
    case onnx::TensorProto::BOOL: *out = DType::kBool; return Status::Ok();
    default:
      return Status::Error("tensor '" + tensor + "': unsupported element type " + std::to_string(onnx_type));
  }
}

// An initializer / Constant value: its bytes from raw_data or the typed repeated fields.
Status constant_of(const onnx::TensorProto& t, const std::string& name, TensorInfo* out) {
  out->name = name;
  out->kind = TensorKind::kConstant;
  IRTRACK_RETURN_IF_ERROR(dtype_of(t.data_type(), name, &out->dtype));
  if (t.has_data_location() && t.data_location() == onnx::TensorProto::EXTERNAL)
    return Status::Error("tensor '" + name + "': external data is not supported (save the model in one file)");
  out->shape.assign(t.dims().begin(), t.dims().end());
  for (int64_t d : out->shape)
    if (d < 0) return Status::Error("tensor '" + name + "': negative dimension");
  const size_t count = static_cast<size_t>(out->count()), es = dtype_size(out->dtype);
  std::vector<uint8_t>& bytes = out->owned;
  bytes.resize(count * es);
  if (!t.raw_data().empty()) {
    if (t.raw_data().size() != bytes.size())
      return Status::Error("tensor '" + name + "': raw data holds " + std::to_string(t.raw_data().size()) +
                           " bytes, its shape needs " + std::to_string(bytes.size()));
    std::memcpy(bytes.data(), t.raw_data().data(), bytes.size());
  } else {
    auto fill = [&](const auto& field, auto convert) -> Status {
      if (static_cast<size_t>(field.size()) != count)
        return Status::Error("tensor '" + name + "': " + std::to_string(field.size()) + " values for " +
                             std::to_string(count) + " elements");
      for (size_t i = 0; i < count; ++i) convert(field.Get(static_cast<int>(i)), bytes.data() + i * es);
      return Status::Ok();
    };
    auto as = [](auto type_tag) {
      using T = decltype(type_tag);
      return [](auto v, uint8_t* dst) {
        const T x = static_cast<T>(v);
        std::memcpy(dst, &x, sizeof x);
      };
    };
    switch (out->dtype) {
      case DType::kFloat32: IRTRACK_RETURN_IF_ERROR(fill(t.float_data(), as(float{}))); break;
      case DType::kFloat64: IRTRACK_RETURN_IF_ERROR(fill(t.double_data(), as(double{}))); break;
      case DType::kInt64: IRTRACK_RETURN_IF_ERROR(fill(t.int64_data(), as(int64_t{}))); break;
      case DType::kInt32: IRTRACK_RETURN_IF_ERROR(fill(t.int32_data(), as(int32_t{}))); break;
      case DType::kUint8: IRTRACK_RETURN_IF_ERROR(fill(t.int32_data(), as(uint8_t{}))); break;
      case DType::kInt8: IRTRACK_RETURN_IF_ERROR(fill(t.int32_data(), as(int8_t{}))); break;
      case DType::kBool: IRTRACK_RETURN_IF_ERROR(fill(t.int32_data(), as(uint8_t{}))); break;
    }
  }
  out->data = bytes.data();
  out->bytes = bytes.size();
  return Status::Ok();
}

Status static_shape(const onnx::ValueInfoProto& v, TensorInfo* out) {
  if (!v.type().has_tensor_type()) return Status::Error("'" + v.name() + "' is not a tensor");
  const auto& tt = v.type().tensor_type();
  IRTRACK_RETURN_IF_ERROR(dtype_of(tt.elem_type(), v.name(), &out->dtype));
  out->shape.clear();
  for (const auto& d : tt.shape().dim()) {
    if (!d.has_dim_value() || d.dim_value() <= 0)
      return Status::Error("'" + v.name() + "' has a dynamic dimension" +
                           (d.has_dim_param() ? " '" + d.dim_param() + "'" : std::string()) +
                           " (export with static shapes)");
    out->shape.push_back(d.dim_value());
  }
  return Status::Ok();
}

Status attribute_of(const onnx::AttributeProto& a, const onnx::NodeProto& n, Attribute* out) {
  switch (a.type()) {
    case onnx::AttributeProto::INT: out->kind = Attribute::kInt; out->i = a.i(); return Status::Ok();
    case onnx::AttributeProto::FLOAT: out->kind = Attribute::kFloat; out->f = a.f(); return Status::Ok();
    case onnx::AttributeProto::INTS:
      out->kind = Attribute::kInts;
      out->ints.assign(a.ints().begin(), a.ints().end());
      return Status::Ok();
    case onnx::AttributeProto::FLOATS:
      out->kind = Attribute::kFloats;
      out->floats.assign(a.floats().begin(), a.floats().end());
      return Status::Ok();
    case onnx::AttributeProto::STRING: out->kind = Attribute::kString; out->s = a.s(); return Status::Ok();
    default:
      return Status::Error("node '" + n.name() + "' (" + n.op_type() + "): attribute '" + a.name() +
                           "' has a kind the engine does not support");
  }
}

}  // namespace

bool onnx_op_supported(const std::string& op) { return supported_ops().count(op) > 0; }

Status import_onnx_bytes(const std::string& bytes, const std::string& what, Graph* out) {
  onnx::ModelProto model;
  if (!model.ParseFromString(bytes)) return Status::Error(what + ": not an ONNX model (protobuf parse failed)");
  int64_t opset = 0;
  for (const auto& o : model.opset_import())
    if (o.domain().empty() || o.domain() == "ai.onnx") opset = o.version();
  // Opsets 11 and 12 differ from 13 only in forms the ops here accept both of (Split, Squeeze
  // and Unsqueeze take attributes or inputs) and in Softmax, which refuses them.
  if (opset < 11) return Status::Error(what + ": opset " + std::to_string(opset) + " (need 11 or newer; 13+ preferred)");
  const onnx::GraphProto& g = model.graph();
  Graph graph;
  std::map<std::string, int32_t> ids;
  Status st;
  for (const auto& init : g.initializer()) {
    TensorInfo t;
    st = constant_of(init, init.name(), &t);
    if (!st.ok()) return st.prefix(what);
    ids[init.name()] = graph.add_tensor(std::move(t));
  }
  for (const auto& in : g.input()) {
    if (ids.count(in.name())) continue;  // an initializer also listed as an input
    TensorInfo t;
    t.name = in.name();
    t.kind = TensorKind::kInput;
    st = static_shape(in, &t);
    if (!st.ok()) return st.prefix(what + ": input");
    const int32_t id = graph.add_tensor(std::move(t));
    ids[in.name()] = id;
    graph.inputs.push_back(id);
  }
  auto tensor_id = [&](const std::string& name) {
    const auto it = ids.find(name);
    if (it != ids.end()) return it->second;
    TensorInfo t;
    t.name = name;
    const int32_t id = graph.add_tensor(std::move(t));
    ids[name] = id;
    return id;
  };
  for (const auto& n : g.node()) {
    const std::string label = "node '" + n.name() + "' (" + n.op_type() + ")";
    if (!n.domain().empty() && n.domain() != "ai.onnx")
      return Status::Error(what + ": " + label + ": operator domain '" + n.domain() + "' is not supported");
    if (!onnx_op_supported(n.op_type()))
      return Status::Error(what + ": unsupported op '" + n.op_type() + "' in node '" + n.name() + "'");
    if (n.op_type() == "Constant") {
      // Constant nodes become constants right away (no node is kept).
      if (n.output_size() != 1 || n.attribute_size() != 1 || n.attribute(0).name() != "value" ||
          n.attribute(0).type() != onnx::AttributeProto::TENSOR)
        return Status::Error(what + ": " + label + ": only a tensor 'value' is supported");
      TensorInfo t;
      st = constant_of(n.attribute(0).t(), n.output(0), &t);
      if (!st.ok()) return st.prefix(what);
      ids[n.output(0)] = graph.add_tensor(std::move(t));
      continue;
    }
    Node node;
    node.op = n.op_type();
    node.name = n.name();
    for (const auto& i : n.input()) node.inputs.push_back(i.empty() ? -1 : tensor_id(i));
    for (const auto& o : n.output()) {
      if (o.empty()) return Status::Error(what + ": " + label + ": an omitted output is not supported");
      node.outputs.push_back(tensor_id(o));
    }
    for (const auto& a : n.attribute()) {
      Attribute attr;
      st = attribute_of(a, n, &attr);
      if (!st.ok()) return st.prefix(what);
      node.attributes[a.name()] = std::move(attr);
    }
    graph.nodes.push_back(std::move(node));
  }
  for (const auto& o : g.output()) {
    const auto it = ids.find(o.name());
    if (it == ids.end()) return Status::Error(what + ": output '" + o.name() + "' is produced by no node");
    TensorInfo& t = graph.tensors[static_cast<size_t>(it->second)];
    st = static_shape(o, &t);
    if (!st.ok()) return st.prefix(what + ": output");
    if (t.kind == TensorKind::kActivation) t.kind = TensorKind::kOutput;
    graph.outputs.push_back(it->second);
  }
  for (const auto& p : model.metadata_props()) graph.metadata[p.key()] = p.value();
  if (!model.producer_name().empty())
    graph.metadata["onnx.producer"] = model.producer_name() + " " + model.producer_version();
  graph.metadata["onnx.opset"] = std::to_string(opset);
  *out = std::move(graph);
  return Status::Ok();
}

Status parse_onnx_tensor(const std::string& bytes, const std::string& what, TensorInfo* out) {
  onnx::TensorProto t;
  if (!t.ParseFromString(bytes)) return Status::Error(what + ": not an ONNX tensor (protobuf parse failed)");
  return constant_of(t, t.name(), out).prefix(what);
}

Status import_onnx_file(const std::string& path, Graph* out) {
  std::string bytes;
  IRTRACK_RETURN_IF_ERROR(read_text_file(path, &bytes));
  return import_onnx_bytes(bytes, path, out);
}

}  // namespace irtrack

// The graph IR: what a model file holds and the executor will run.
//
// Tensors are numbered; a node reads and writes tensors by number. Constant tensors own
// their bytes here (the model writer lays them out 64-byte aligned; the loader points them
// into the mapped file instead of copying). Shapes are static (the converter folds them).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace irtrack {

enum class DType : uint8_t { kFloat32 = 1, kFloat64 = 2, kInt64 = 3, kInt32 = 4, kUint8 = 5, kInt8 = 6, kBool = 7 };

size_t dtype_size(DType d);
const char* dtype_name(DType d);
bool dtype_valid(uint8_t raw);

enum class TensorKind : uint8_t { kActivation = 0, kInput = 1, kOutput = 2, kConstant = 3 };

struct TensorInfo {
  std::string name;  // the ONNX name, kept for per-layer dumps
  DType dtype = DType::kFloat32;
  TensorKind kind = TensorKind::kActivation;
  std::vector<int64_t> shape;
  // Constants: their bytes (count * dtype_size), either owned or pointing into a mapped file.
  std::vector<uint8_t> owned;
  const uint8_t* data = nullptr;
  size_t bytes = 0;

  int64_t count() const;
};

// Node attributes, as ONNX has them (the scalar and list kinds the supported ops use).
struct Attribute {
  enum Kind : uint8_t { kInt = 1, kFloat = 2, kInts = 3, kFloats = 4, kString = 5 };
  Kind kind = kInt;
  int64_t i = 0;
  double f = 0;
  std::vector<int64_t> ints;
  std::vector<double> floats;
  std::string s;
};

struct Node {
  std::string op;    // operator type, e.g. "Conv"
  std::string name;  // the ONNX node name, for error messages
  std::vector<int32_t> inputs;   // tensor numbers; -1 for an omitted optional input
  std::vector<int32_t> outputs;
  std::map<std::string, Attribute> attributes;
};

struct Graph {
  std::vector<TensorInfo> tensors;
  std::vector<Node> nodes;       // in execution (topological) order
  std::vector<int32_t> inputs;   // graph inputs, in order
  std::vector<int32_t> outputs;  // graph outputs, in order
  // What running the model needs besides the graph: input size, channel order, mean/std,
  // strides, class names... as text key/value pairs (the model file's metadata).
  std::map<std::string, std::string> metadata;

  int32_t add_tensor(TensorInfo t) {
    tensors.push_back(std::move(t));
    return static_cast<int32_t>(tensors.size() - 1);
  }
};

}  // namespace irtrack

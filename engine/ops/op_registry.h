// The op registry: for every op the engine runs, its shape rule and its kernel factory.
//
//  * infer: each output's dtype and shape from the node's attributes and its inputs' dtypes and
//    shapes (and the values of constant inputs, e.g. Reshape's shape); an inconsistency is an
//    error naming the node. Used by shape inference and constant folding at conversion, and
//    again when a model file is loaded (a file is never trusted).
//  * create: a kernel object with its attributes parsed and its constant inputs bound; its
//    run() allocates nothing and splits work over the thread pool by independent outputs
//    only, so results do not depend on the thread count.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/graph/graph.h"
#include "kernels/common/status.h"
#include "kernels/common/thread_pool.h"
#include "kernels/tensor/nd_shape.h"

namespace irtrack {

struct TensorType {
  DType dtype = DType::kFloat32;
  std::vector<int64_t> shape;
};

// A tensor as a kernel sees it: dtype, shape and the bytes (contiguous, row-major).
struct TensorRef {
  DType dtype = DType::kFloat32;
  NdShape shape;
  void* data = nullptr;
  template <class T>
  T* as() const { return static_cast<T*>(data); }
};

class OpKernel {
 public:
  virtual ~OpKernel() = default;
  virtual Status run(const TensorRef* in, size_t n_in, const TensorRef* out, size_t n_out, ThreadPool* pool) = 0;
  // Working memory a kernel needs during run() (all threads together). Nodes run one at a
  // time, so the session gives every kernel the same buffer, sized to the largest request.
  virtual size_t scratch_floats() const { return 0; }
  virtual void bind_scratch(float* scratch) { (void)scratch; }
};

// Which implementation an op's kernel uses: the scalar reference, or the fastest the CPU runs
// (SIMD kernels choose their ISA and may prepack weights in create(); until they exist every
// op creates its reference kernel for both). Reference kernels stay selectable: fast kernels
// are tested against them.
enum class KernelSet { kReference, kFast };

struct KernelOptions {
  KernelSet set = KernelSet::kReference;
  int threads = 1;  // the pool's size: kernels size their per-thread scratch by it
  // With kFast: Winograd for the 3x3 stride-1 convolutions where it wins (not the reference's
  // bits; within a stated tolerance). Off: every fast kernel is bit-identical to the reference.
  bool winograd = true;
};

// Where a view op's tensors lie inside one another (memory plan; see OpDef::views).
struct ViewSpec {
  bool inputs_in_output = false;  // true: Concat (inputs inside the output); false: Split, Slice
  std::vector<int64_t> offsets;   // byte offset of each input (Concat) / output (Split, Slice)
};

struct OpDef {
  const char* op;
  Status (*infer)(const Graph& g, const Node& n, std::vector<TensorType>* outs);
  Status (*create)(const Graph& g, const Node& n, const KernelOptions& k, std::unique_ptr<OpKernel>* out);
  // Floating-point operations of one run (multiply-add = 2); 0 for data movement.
  int64_t (*flops)(const Graph& g, const Node& n);
  // The input whose bytes the output may take over when that input dies at this node (the
  // memory plan's in-place ops), or -1. Only for kernels that read element i of that input
  // before writing element i of the output and nothing of it after (elementwise, copies).
  int (*inplace)(const Graph& g, const Node& n) = nullptr;
  // View ops: when the pieces are contiguous byte ranges of the whole (every axis before the
  // cut has size 1), fills their offsets and returns true; the memory plan may then place the
  // pieces inside the whole, and the kernel's copies become no-ops (source == destination).
  bool (*views)(const Graph& g, const Node& n, ViewSpec* spec) = nullptr;
};

// Null when the engine does not run `op`.
const OpDef* find_op(const std::string& op);
std::vector<std::string> registered_ops();

}  // namespace irtrack

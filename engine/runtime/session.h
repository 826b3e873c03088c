// The engine's C++ API: load a model, set inputs, run, read outputs.
//
//   irtrack::Session s;
//   irtrack::SessionOptions o;  o.threads = 2;
//   Status st = s.load("model.irm", o);          // mmap, validate, plan memory, create kernels
//   st = s.set_input(0, DType::kFloat32, {1, 3, 512, 640}, data);  // or write s.input_data(0)
//   st = s.run();                                // allocates nothing
//   const float* y = static_cast<const float*>(s.output_data(0));
//
// Lifecycle (DESIGN.md): load -> validate shapes against the op rules (a file is never
// trusted) -> plan one arena -> create the kernels (attributes parsed, constants bound) ->
// run any number of times. Results are bit-identical for any thread count: every kernel
// splits only over independent outputs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/graph/graph.h"
#include "engine/model/model_file.h"
#include "engine/ops/op_registry.h"
#include "engine/runtime/memory_plan.h"
#include "kernels/common/status.h"
#include "kernels/common/thread_pool.h"

namespace irtrack {

struct SessionOptions {
  int threads = 1;
  // kFast selects the SIMD kernels where they exist (bit-identical to the reference unless
  // `winograd` is on); kReference the scalar reference kernels.
  KernelSet kernels = KernelSet::kReference;
  // With kFast: Winograd F(2x2, 3x3) for wide 3x3 stride-1 convolutions — faster, but not the
  // reference's bits (kernels/conv/winograd.h states the tolerance). false keeps every fast
  // kernel bit-identical to the reference.
  bool winograd = true;
  // Give every tensor its own bytes so all intermediates can be read after run() (--dump-all).
  bool keep_intermediates = false;
  // Refuse a model whose arena would exceed this many bytes (0: no limit) — for devices with
  // a memory budget, and for fuzzing.
  size_t max_arena_bytes = 0;
};

class Session {
 public:
  Session();
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  Status load(const std::string& path, const SessionOptions& options);
  // A model file image already in memory (`bytes` must outlive the session).
  Status load_image(const uint8_t* bytes, size_t size, const std::string& what, const SessionOptions& options);
  // Takes a graph already in memory (constants owned by it), e.g. from the converter.
  Status load_graph(Graph graph, const SessionOptions& options);

  const Graph& graph() const { return *graph_; }
  size_t input_count() const { return graph_->inputs.size(); }
  size_t output_count() const { return graph_->outputs.size(); }
  const TensorInfo& input_info(size_t i) const { return graph_->tensors[static_cast<size_t>(graph_->inputs[i])]; }
  const TensorInfo& output_info(size_t i) const { return graph_->tensors[static_cast<size_t>(graph_->outputs[i])]; }
  void* input_data(size_t i) { return tensor_data(graph_->inputs[i]); }
  const void* output_data(size_t i) const { return tensor_data(graph_->outputs[i]); }

  // Copies `data` into input i after checking dtype and shape (a mismatch is an error naming
  // the input and both shapes).
  Status set_input(size_t i, DType dtype, const std::vector<int64_t>& shape, const void* data);
  Status run();
  // With profiling on, run() also records each node's wall time (node_ms()[i] for
  // graph().nodes[i]) and each thread's busy time inside it (node_thread_ms(i)[t]: its share
  // of the node's parallel work, ThreadPool::busy_time), accumulated over runs until
  // reset_profile().
  void set_profiling(bool on);
  const std::vector<double>& node_ms() const { return node_ms_; }
  const double* node_thread_ms(size_t node) const { return node_thread_ms_.data() + node * static_cast<size_t>(threads()); }
  int threads() const { return options_.threads; }
  void reset_profile() {
    node_ms_.assign(node_ms_.size(), 0.0);
    node_thread_ms_.assign(node_thread_ms_.size(), 0.0);
  }

  // Any tensor's bytes after run(): constants always, activations only with
  // keep_intermediates (otherwise null, as their bytes are shared).
  const void* tensor_bytes(int32_t id) const;

  size_t arena_bytes() const { return plan_.arena_bytes; }
  // The kernels' shared working memory (packed weights are not counted).
  size_t scratch_bytes() const { return scratch_.size() * sizeof(float); }
  const MemoryPlan& memory_plan() const { return plan_; }
  int64_t flops() const;

 private:
  Status prepare();
  void* tensor_data(int32_t id) const;

  SessionOptions options_;
  std::unique_ptr<ModelFile> file_;
  Graph owned_graph_;
  const Graph* graph_ = &owned_graph_;
  MemoryPlan plan_;
  uint8_t* arena_ = nullptr;
  std::unique_ptr<ThreadPool> pool_;
  struct Step {
    std::unique_ptr<OpKernel> kernel;
    std::vector<TensorRef> in, out;
  };
  std::vector<Step> steps_;
  std::vector<float> scratch_;
  bool profiling_ = false;
  std::vector<double> node_ms_;
  std::vector<double> node_thread_ms_;  // [node][thread]
};

}  // namespace irtrack

// `irtrack infer`: run a model file on .npy inputs, write every graph output (and with
// --dump-all every intermediate tensor) as .npy under its ONNX name; --repeat N times run()
// after a warm-up and prints the min and median.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "engine/formats/npy.h"
#include "engine/runtime/session.h"
#include "kernels/common/isa.h"
#include "tools/irtrack/args.h"
#include "tools/irtrack/commands.h"
#include "tools/irtrack/resident_memory.h"
#include "tools/irtrack/tensor_files.h"

namespace irtrack::cli {
namespace {

// Each thread's busy time per run (its shares of the nodes' parallel work) and the imbalance:
// per node, the busiest thread's time minus the threads' mean, which is how much sooner the
// node would end with its work spread evenly; summed, and the nodes with the most.
void print_thread_balance(const Session& s, double runs, size_t top) {
  const int threads = s.threads();
  const size_t nodes = s.graph().nodes.size();
  std::vector<double> busy(static_cast<size_t>(threads), 0.0);
  std::vector<std::pair<double, size_t>> imbalance;
  double total_imbalance = 0;
  for (size_t k = 0; k < nodes; ++k) {
    const double* t = s.node_thread_ms(k);
    double most = 0, sum = 0;
    for (int i = 0; i < threads; ++i) {
      busy[static_cast<size_t>(i)] += t[i];
      most = std::max(most, t[i]);
      sum += t[i];
    }
    const double over = most - sum / threads;
    total_imbalance += over;
    imbalance.emplace_back(over, k);
  }
  std::printf("threads (ms per run busy in parallel work):");
  for (int i = 0; i < threads; ++i) std::printf(" %d: %.3f", i, busy[static_cast<size_t>(i)] / runs);
  std::printf("\nimbalance (per node, busiest thread minus the mean, summed): %.3f ms per run\n", total_imbalance / runs);
  std::sort(imbalance.rbegin(), imbalance.rend());
  std::printf("most imbalanced nodes (ms per run: imbalance, then each thread's busy time):\n");
  for (size_t r = 0; r < std::min(top, imbalance.size()); ++r) {
    const size_t k = imbalance[r].second;
    const Node& n = s.graph().nodes[k];
    std::printf("  %8.3f ", imbalance[r].first / runs);
    for (int i = 0; i < threads; ++i) std::printf(" %8.3f", s.node_thread_ms(k)[i] / runs);
    std::printf("  %-10s %s\n", n.op.c_str(), n.name.c_str());
  }
}

bool npy_dtype_of(DType d, NpyDtype* out) {
  switch (d) {
    case DType::kFloat32: *out = NpyDtype::kFloat32; return true;
    case DType::kFloat64: *out = NpyDtype::kFloat64; return true;
    case DType::kInt64: *out = NpyDtype::kInt64; return true;
    case DType::kInt32: *out = NpyDtype::kInt32; return true;
    case DType::kUint8: *out = NpyDtype::kUint8; return true;
    case DType::kInt8: *out = NpyDtype::kInt8; return true;
    default: return false;
  }
}

bool dtype_of_npy(NpyDtype d, DType* out) {
  switch (d) {
    case NpyDtype::kFloat32: *out = DType::kFloat32; return true;
    case NpyDtype::kFloat64: *out = DType::kFloat64; return true;
    case NpyDtype::kInt64: *out = DType::kInt64; return true;
    case NpyDtype::kInt32: *out = DType::kInt32; return true;
    case NpyDtype::kUint8: *out = DType::kUint8; return true;
    case NpyDtype::kInt8: *out = DType::kInt8; return true;
    default: return false;
  }
}

Status write_tensor(const std::string& dir, const TensorInfo& t, const void* data) {
  NpyDtype nd;
  if (!npy_dtype_of(t.dtype, &nd)) return Status::Error(std::string("tensor '") + t.name + "': dtype " + dtype_name(t.dtype) + " has no .npy form here");
  return write_npy(dir + "/" + tensor_file_name(t.name), nd, t.shape, data);
}

int fail(const Status& st) {
  std::fprintf(stderr, "irtrack infer: %s\n", st.message().c_str());
  return 1;
}

}  // namespace

int cmd_infer(int argc, char** argv) {
  ArgSpec spec;
  spec.value_flags = {"--input", "--output-dir", "--threads", "--kernels", "--dump-all", "--repeat", "--isa",
                      "--profile-nodes"};
  spec.repeated_flags = {"--input"};
  spec.switches = {"--help", "--profile", "--no-winograd"};
  Args args;
  Status st = parse_args(argc, argv, 2, spec, &args);
  const bool help = args.switches.count("--help") > 0;
  if (help || (st.ok() && (args.positional.size() != 1 || !args.has("--input")))) {
    std::fprintf(help ? stdout : stderr,
                 "usage: irtrack infer MODEL.irm --input X.npy [--input Y.npy ...] [--output-dir DIR]\n"
                 "                     [--threads N] [--kernels reference|fast] [--no-winograd] [--dump-all DIR]\n"
                 "                     [--repeat N] [--profile] [--profile-nodes N] [--isa NAME]\n"
                 "  inputs in graph-input order; writes DIR/<output name>.npy for each graph output;\n"
                 "  --dump-all writes every tensor the run computes under its ONNX name;\n"
                 "  --repeat N runs N more times after the first and prints min / median ms of run()\n"
                 "  --profile prints the time per op type over the repeats (or the one run) and the 12\n"
                 "  slowest nodes (--profile-nodes N: the N slowest; a fused group shows under the node that\n"
                 "  runs it: the depthwise of a depthwise + 1x1 pair, the last Add of an ASFF sum, the DFL Conv);\n"
                 "  with --threads N > 1 also each thread's busy time and the imbalance (per node, the busiest\n"
                 "  thread's time minus the mean, summed; and the N most imbalanced nodes)\n"
                 "  --kernels fast: SIMD kernels where they exist (convolution, softmax, MatMul, max pooling),\n"
                 "  bit-identical to the reference, except Winograd for wide 3x3 stride-1 convolutions (other\n"
                 "  bits, within tolerance); --no-winograd keeps every fast kernel bit-identical\n"
                 "  --isa scalar|sse4|avx2|avx512|neon forces the fast kernels' instruction set\n");
    return help ? 0 : 2;
  }
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack infer: %s\n", st.message().c_str());
    return 2;
  }
  SessionOptions o;
  long long threads = 1, repeat = 0;
  if (args.has("--threads")) {
    st = to_int("--threads", args.get("--threads", ""), &threads);
    if (!st.ok() || threads < 1 || threads > 256) return fail(st.ok() ? Status::Error("--threads must be 1..256") : st);
  }
  if (args.has("--repeat")) {
    st = to_int("--repeat", args.get("--repeat", ""), &repeat);
    if (!st.ok() || repeat < 0) return fail(st.ok() ? Status::Error("--repeat must be >= 0") : st);
  }
  o.threads = static_cast<int>(threads);
  const std::string kernels = args.get("--kernels", "reference");
  if (kernels == "reference") o.kernels = KernelSet::kReference;
  else if (kernels == "fast") o.kernels = KernelSet::kFast;
  else return fail(Status::Error("--kernels must be reference or fast, not '" + kernels + "'"));
  o.winograd = args.switches.count("--no-winograd") == 0;
  st = apply_isa_flag(args);
  if (!st.ok()) return fail(st);
  const std::string dump_dir = args.get("--dump-all", "");
  o.keep_intermediates = !dump_dir.empty();

  const long long rss_before_load = current_rss_bytes();
  Session s;
  st = s.load(args.positional[0], o);
  if (!st.ok()) return fail(st);
  const auto& inputs = args.values.at("--input");
  if (inputs.size() != s.input_count())
    return fail(Status::Error("the model has " + std::to_string(s.input_count()) + " inputs, " +
                              std::to_string(inputs.size()) + " given"));
  for (size_t i = 0; i < inputs.size(); ++i) {
    NpyArray a;
    st = read_npy(inputs[i], &a);
    if (!st.ok()) return fail(st);
    DType d;
    if (!dtype_of_npy(a.dtype, &d)) return fail(Status::Error(inputs[i] + ": dtype " + npy_dtype_name(a.dtype) + " is not a model dtype"));
    st = s.set_input(i, d, a.shape, a.data.data());
    if (!st.ok()) return fail(st.prefix(inputs[i]));
  }
  long long profile_nodes = 12;
  if (args.has("--profile-nodes")) {
    st = to_int("--profile-nodes", args.get("--profile-nodes", ""), &profile_nodes);
    if (!st.ok() || profile_nodes < 0) return fail(st.ok() ? Status::Error("--profile-nodes must be >= 0") : st);
  }
  const bool profile = args.switches.count("--profile") > 0 || args.has("--profile-nodes");
  s.set_profiling(profile);
  const auto t0 = std::chrono::steady_clock::now();
  st = s.run();
  const double first_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!st.ok()) return fail(st);
  std::vector<double> times;
  if (repeat > 0) s.reset_profile();  // profile the timed repeats, not the first run
  for (long long r = 0; r < repeat; ++r) {
    const auto a = std::chrono::steady_clock::now();
    st = s.run();
    times.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
    if (!st.ok()) return fail(st);
  }
  const std::string out_dir = args.get("--output-dir", "");
  if (!out_dir.empty()) {
    for (size_t i = 0; i < s.output_count(); ++i) {
      st = write_tensor(out_dir, s.output_info(i), s.output_data(i));
      if (!st.ok()) return fail(st);
    }
  }
  if (!dump_dir.empty()) {
    const Graph& g = s.graph();
    size_t written = 0;
    for (size_t id = 0; id < g.tensors.size(); ++id) {
      const TensorInfo& t = g.tensors[id];
      if (t.kind == TensorKind::kConstant) continue;
      const void* p = s.tensor_bytes(static_cast<int32_t>(id));
      if (!p) continue;
      st = write_tensor(dump_dir, t, p);
      if (!st.ok()) return fail(st);
      ++written;
    }
    std::printf("dumped %zu tensors to %s\n", written, dump_dir.c_str());
  }
  for (size_t i = 0; i < s.output_count(); ++i) {
    const TensorInfo& t = s.output_info(i);
    std::printf("output %s [", t.name.c_str());
    for (size_t k = 0; k < t.shape.size(); ++k) std::printf("%s%lld", k ? ", " : "", static_cast<long long>(t.shape[k]));
    std::printf("] %s\n", dtype_name(t.dtype));
  }
  std::printf("first run %.2f ms (%d thread%s, %s kernels, isa %s, arena %zu bytes)\n", first_ms, o.threads,
              o.threads == 1 ? "" : "s", kernels.c_str(), isa_name(active_isa()), s.arena_bytes());
  if (profile) {
    std::map<std::string, std::pair<double, int>> by_op;
    double total = 0;
    for (size_t k = 0; k < s.graph().nodes.size(); ++k) {
      auto& e = by_op[s.graph().nodes[k].op];
      e.first += s.node_ms()[k];
      e.second += 1;
      total += s.node_ms()[k];
    }
    const double runs = repeat > 0 ? static_cast<double>(repeat) : 1.0;
    std::vector<std::pair<double, std::string>> rows;
    for (const auto& kv : by_op) rows.emplace_back(kv.second.first, kv.first);
    std::sort(rows.rbegin(), rows.rend());
    std::printf("profile (ms per run, by op type):\n");
    for (const auto& r : rows)
      std::printf("  %-20s %9.3f ms  %5.1f %%  (%d nodes)\n", r.second.c_str(), r.first / runs, 100.0 * r.first / total,
                  by_op[r.second].second);
    // The slowest nodes, with the shapes that make them slow.
    std::vector<size_t> order(s.graph().nodes.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return s.node_ms()[a] > s.node_ms()[b]; });
    std::printf("slowest nodes (ms per run):\n");
    for (size_t r = 0; r < std::min<size_t>(static_cast<size_t>(profile_nodes), order.size()); ++r) {
      const Node& n = s.graph().nodes[order[r]];
      std::string shapes;
      for (int32_t id : n.inputs) {
        if (id < 0) continue;
        const TensorInfo& t = s.graph().tensors[static_cast<size_t>(id)];
        shapes += " [";
        for (size_t d = 0; d < t.shape.size(); ++d) shapes += (d ? "," : "") + std::to_string(t.shape[d]);
        shapes += "]";
      }
      std::printf("  %8.3f  %-10s %s%s\n", s.node_ms()[order[r]] / runs, n.op.c_str(), n.name.c_str(), shapes.c_str());
    }
    if (s.threads() > 1) print_thread_balance(s, runs, static_cast<size_t>(profile_nodes));
  }
  if (!times.empty()) {
    std::sort(times.begin(), times.end());
    std::printf("run() over %zu repeats: min %.3f ms, median %.3f ms\n", times.size(), times.front(),
                times[times.size() / 2]);
  }
  // What loading and running added to the resident set (inputs read from disk included).
  const long long peak = peak_rss_bytes();
  if (peak > 0 && rss_before_load > 0)
    std::printf("resident memory: +%.1f MB from load to the end (arena %.1f MB, scratch %.1f MB)\n",
                static_cast<double>(peak - rss_before_load) / 1048576.0, static_cast<double>(s.arena_bytes()) / 1048576.0,
                static_cast<double>(s.scratch_bytes()) / 1048576.0);
  return 0;
}

}  // namespace irtrack::cli

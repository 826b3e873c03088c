// `irtrack info`: what a model file holds — inputs, outputs, ops, parameters, metadata.
#include <cstdio>
#include <map>
#include <string>

#include "engine/model/model_file.h"
#include "engine/runtime/session.h"
#include "tools/irtrack/args.h"
#include "tools/irtrack/commands.h"

namespace irtrack::cli {
namespace {

std::string shape_text(const TensorInfo& t) {
  std::string s = "[";
  for (size_t i = 0; i < t.shape.size(); ++i) s += (i ? ", " : "") + std::to_string(t.shape[i]);
  return s + "] " + dtype_name(t.dtype);
}

}  // namespace

int cmd_info(int argc, char** argv) {
  ArgSpec spec;
  spec.switches = {"--help"};
  Args args;
  Status st = parse_args(argc, argv, 2, spec, &args);
  if (args.switches.count("--help") || (st.ok() && args.positional.size() != 1)) {
    std::fprintf(args.switches.count("--help") ? stdout : stderr, "usage: irtrack info MODEL.irm\n");
    return args.switches.count("--help") ? 0 : 2;
  }
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack info: %s\n", st.message().c_str());
    return 2;
  }
  ModelFile m;
  st = m.open(args.positional[0]);
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack info: %s\n", st.message().c_str());
    return 1;
  }
  const Graph& g = m.graph();
  std::printf("%s: format version %u, %zu bytes, %zu tensors, %zu nodes\n", args.positional[0].c_str(),
              kModelFormatVersion, m.file_bytes(), g.tensors.size(), g.nodes.size());
  for (int32_t id : g.inputs) std::printf("  input  %-24s %s\n", g.tensors[static_cast<size_t>(id)].name.c_str(),
                                          shape_text(g.tensors[static_cast<size_t>(id)]).c_str());
  for (int32_t id : g.outputs) std::printf("  output %-24s %s\n", g.tensors[static_cast<size_t>(id)].name.c_str(),
                                           shape_text(g.tensors[static_cast<size_t>(id)]).c_str());
  int64_t params = 0;
  size_t constants = 0;
  for (const TensorInfo& t : g.tensors)
    if (t.kind == TensorKind::kConstant) {
      ++constants;
      params += t.count();
    }
  std::printf("  constants: %zu tensors, %lld parameters\n", constants, static_cast<long long>(params));
  std::map<std::string, int> ops;
  for (const Node& n : g.nodes) ++ops[n.op];
  std::printf("  ops:");
  for (const auto& kv : ops) std::printf(" %s x%d", kv.first.c_str(), kv.second);
  std::printf("\n");
  for (const auto& kv : g.metadata) std::printf("  meta %s = %s\n", kv.first.c_str(), kv.second.c_str());
  // FLOPs and the arena need a validated, planned session.
  Session s;
  st = s.load(args.positional[0], SessionOptions());
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack info: %s\n", st.message().c_str());
    return 1;
  }
  std::printf("  FLOPs per run: %lld (%.3f G; multiply-add = 2)\n", static_cast<long long>(s.flops()),
              static_cast<double>(s.flops()) * 1e-9);
  const MemoryPlan& plan = s.memory_plan();
  std::printf("  arena: %zu bytes peak (%zu without sharing; %d ops in place, %d Concat/Split/Slice pieces placed as views)\n",
              s.arena_bytes(), plan.unshared_bytes, plan.in_place, plan.views);
  if (plan.live_peak_step >= 0 && plan.live_peak_step < static_cast<int>(g.nodes.size()))
    std::printf("  most bytes live at one step: %zu, at node '%s'\n", plan.live_peak_bytes,
                g.nodes[static_cast<size_t>(plan.live_peak_step)].name.c_str());
  SessionOptions fast;
  fast.kernels = KernelSet::kFast;
  Session f;
  if (f.load(args.positional[0], fast).ok())
    std::printf("  fast kernels, 1 thread: %zu bytes of shared scratch\n", f.scratch_bytes());
  return 0;
}

}  // namespace irtrack::cli

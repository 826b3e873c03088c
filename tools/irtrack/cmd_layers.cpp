// `irtrack layers`: the convolution layers of a model file as CSV — shape, activation, MFLOPs,
// the kernel the chosen kernel set runs on this CPU and, for a depthwise convolution the fast
// kernels run fused with its 1x1 consumer, that 1x1's node. bench/dump_layer_shapes.sh
// collects the bench models' layers into bench/layer_shapes.csv, which bench_kernels times.
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "engine/ops/conv_layers.h"
#include "engine/runtime/conv_fusion.h"
#include "engine/runtime/session.h"
#include "kernels/common/isa.h"
#include "tools/irtrack/args.h"
#include "tools/irtrack/commands.h"

namespace irtrack::cli {
namespace {

const char kUsage[] =
    "usage: irtrack layers MODEL.irm [--kernels fast|reference] [--no-winograd] [--isa NAME] [--name NAME]\n"
    "  one CSV row per Conv node: model name (--name, default the file's stem), node, shape,\n"
    "  activation, bias, MFLOPs (multiply-add = 2), the kernel path it runs and fused_into: for a\n"
    "  depthwise convolution the fast kernels run as one kernel with the 1x1 that reads it, that\n"
    "  1x1's node; for that 1x1, the second 1x1 run in the same pass, if any (else empty)\n";

const char* act_name(Activation a) {
  switch (a) {
    case Activation::kSilu: return "silu";
    case Activation::kSigmoid: return "sigmoid";
    default: return "none";
  }
}

std::string stem_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t dot = base.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
}

int fail(const Status& st, int code) {
  std::fprintf(stderr, "irtrack layers: %s\n", st.message().c_str());
  return code;
}

}  // namespace

int cmd_layers(int argc, char** argv) {
  ArgSpec spec;
  spec.value_flags = {"--kernels", "--isa", "--name"};
  spec.switches = {"--help", "--no-winograd"};
  Args args;
  Status st = parse_args(argc, argv, 2, spec, &args);
  if (args.switches.count("--help") || (st.ok() && args.positional.size() != 1)) {
    std::fputs(kUsage, args.switches.count("--help") ? stdout : stderr);
    return args.switches.count("--help") ? 0 : 2;
  }
  if (!st.ok()) return fail(st, 2);
  KernelOptions k;
  const std::string kernels = args.get("--kernels", "fast");
  if (kernels == "fast") k.set = KernelSet::kFast;
  else if (kernels != "reference") return fail(Status::Error("--kernels must be reference or fast, not '" + kernels + "'"), 2);
  k.winograd = !args.switches.count("--no-winograd");
  st = apply_isa_flag(args);
  if (!st.ok()) return fail(st, 2);
  const std::string& path = args.positional[0];
  Session s;  // load() validates the file and re-infers every shape
  st = s.load(path, SessionOptions());
  if (!st.ok()) return fail(st, 1);
  std::vector<ConvLayer> layers;
  st = conv_layers(s.graph(), k, &layers);
  if (!st.ok()) return fail(st, 1);
  const std::string model = args.get("--name", stem_of(path));
  // depthwise node -> the 1x1 node it runs with; that 1x1 -> the second 1x1 run in its pass
  std::map<std::string, std::string> fused_into;
  if (k.set == KernelSet::kFast)
    for (const FusedConvPair& p : find_depthwise_pointwise_pairs(s.graph(), k)) {
      const auto name = [&](int node) { return s.graph().nodes[static_cast<size_t>(node)].name; };
      fused_into[name(p.dw)] = name(p.pw);
      if (p.after >= 0) fused_into[name(p.pw)] = name(p.after);
    }
  std::printf(
      "model,node,n,ic,ih,iw,oc,oh,ow,kh,kw,stride_h,stride_w,dil_h,dil_w,pad_top,pad_left,groups,act,bias,mflop,kernel,"
      "fused_into\n");
  for (const ConvLayer& l : layers) {
    const Conv2dShape& c = l.s;
    const auto fused = fused_into.find(l.node);
    std::printf("%s,%s,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%s,%d,%.3f,%s,%s\n",
                model.c_str(), l.node.c_str(), static_cast<long long>(c.n), static_cast<long long>(c.ic),
                static_cast<long long>(c.ih), static_cast<long long>(c.iw), static_cast<long long>(c.oc),
                static_cast<long long>(c.oh), static_cast<long long>(c.ow), static_cast<long long>(c.kh),
                static_cast<long long>(c.kw), static_cast<long long>(c.stride_h), static_cast<long long>(c.stride_w),
                static_cast<long long>(c.dil_h), static_cast<long long>(c.dil_w), static_cast<long long>(c.pad_top),
                static_cast<long long>(c.pad_left), static_cast<long long>(c.groups), act_name(l.act), l.bias ? 1 : 0,
                static_cast<double>(conv2d_flops(c)) * 1e-6, conv_path_name(l.path),
                fused == fused_into.end() ? "" : fused->second.c_str());
  }
  return 0;
}

}  // namespace irtrack::cli

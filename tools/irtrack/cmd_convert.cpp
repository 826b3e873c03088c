// `irtrack convert`: an ONNX model to an irtrack model file.
#include <cstdio>

#include "engine/model/model_file.h"
#include "tools/converter/convert_pipeline.h"
#include "tools/irtrack/args.h"
#include "tools/irtrack/commands.h"

namespace irtrack::cli {

int cmd_convert(int argc, char** argv) {
  ArgSpec spec;
  spec.value_flags = {"-o", "--output"};
  spec.switches = {"--help"};
  // "-o" is short; parse_args wants "--" flags, so accept it by rewriting.
  for (int i = 2; i < argc; ++i)
    if (std::string(argv[i]) == "-o") argv[i] = const_cast<char*>("--output");
  Args args;
  Status st = parse_args(argc, argv, 2, spec, &args);
  if (args.switches.count("--help") || (st.ok() && (args.positional.size() != 1 || !args.has("--output")))) {
    std::fprintf(args.switches.count("--help") ? stdout : stderr,
                 "usage: irtrack convert MODEL.onnx -o MODEL.irm\n"
                 "  static shapes, opset >= 13; unsupported ops are an error naming the node\n");
    return args.switches.count("--help") ? 0 : 2;
  }
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack convert: %s\n", st.message().c_str());
    return 2;
  }
  Graph g;
  ConvertReport r;
  st = convert_onnx_file(args.positional[0], &g, &r);
  if (st.ok()) st = write_model_file(g, args.get("--output", ""));
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack convert: %s\n", st.message().c_str());
    return 1;
  }
  std::printf("%s -> %s: %zu tensors, %zu nodes (%d nodes folded to constants, %d BatchNorm folded, %d SiLU "
              "recognised, %d activations fused into Conv, %d dead nodes removed)\n",
              args.positional[0].c_str(), args.get("--output", "").c_str(), g.tensors.size(), g.nodes.size(),
              r.folded_constants, r.folded_batchnorms, r.fused_silus, r.fused_activations, r.removed_nodes);
  return 0;
}

}  // namespace irtrack::cli

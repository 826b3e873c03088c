// `irtrack compare`: how two .npy tensors differ, for validation against reference outputs.
#include <cinttypes>
#include <cstdio>

#include "engine/eval/tensor_compare.h"
#include "tools/irtrack/args.h"
#include "tools/irtrack/commands.h"

namespace irtrack::cli {

int cmd_compare(int argc, char** argv) {
  ArgSpec spec;
  spec.switches = {"--help"};
  Args args;
  Status st = parse_args(argc, argv, 2, spec, &args);
  if (args.switches.count("--help") || (st.ok() && args.positional.size() != 2)) {
    std::fprintf(args.switches.count("--help") ? stdout : stderr,
                 "usage: irtrack compare A.npy B.npy\n"
                 "  prints max abs / max rel / max ULP difference and the share of bit-identical elements\n");
    return args.switches.count("--help") ? 0 : 2;
  }
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack compare: %s\n", st.message().c_str());
    return 2;
  }
  NpyArray a, b;
  TensorDiff d;
  st = read_npy(args.positional[0], &a);
  if (st.ok()) st = read_npy(args.positional[1], &b);
  if (st.ok()) st = compare_tensors(a, b, &d).prefix(args.positional[0] + " vs " + args.positional[1]);
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack compare: %s\n", st.message().c_str());
    return 1;
  }
  std::printf("%zu elements (%s): max abs %.9g, max rel %.9g, max ULP %" PRIu64 ", bit-identical %.6f%% (%zu)\n",
              d.count, npy_dtype_name(a.dtype), d.max_abs, d.max_rel, d.max_ulp,
              d.count ? 100.0 * static_cast<double>(d.identical) / static_cast<double>(d.count) : 100.0, d.identical);
  if (d.identical != d.count) std::printf("largest difference at flat index %zu\n", d.worst_index);
  return 0;
}

}  // namespace irtrack::cli

// irtrack: the command-line front end. `irtrack help` lists the subcommands.
#include <cstdio>
#include <cstring>

#include "tools/irtrack/commands.h"

namespace {

const char kUsage[] =
    "usage: irtrack <command> [options]\n"
    "\n"
    "commands:\n"
    "  fuse DET.json [DET.json ...] --output-dir DIR [options]\n"
    "        replay NMS'd detections through WBF, best box and TC-Filtering\n"
    "  score RESULTS_DIR LABELS_DIR [--json]\n"
    "        Anti-UAV challenge score of result files against IR_label.json files\n"
    "  convert MODEL.onnx -o MODEL.irm\n"
    "        ONNX (static shapes, opset >= 13) to an irtrack model file\n"
    "  info MODEL.irm\n"
    "        inputs, outputs, ops, parameters and metadata of a model file\n"
    "  infer MODEL.irm --input X.npy [--output-dir DIR] [--threads N] [--kernels K] [--dump-all DIR]\n"
    "        run a model file on .npy inputs and write its outputs as .npy\n"
    "  layers MODEL.irm [--kernels K] [--no-winograd] [--isa NAME]\n"
    "        the convolution layers as CSV: shape, activation, MFLOPs, the kernel that runs\n"
    "  detect MODEL.irm --image FRAME.npy [--threads N] [--conf C] [--iou I] [--max-det K]\n"
    "        one detector on one H x W x 3 uint8 frame: letterbox, run, decode + NMS, timing\n"
    "  compare A.npy B.npy | compare DIR_A DIR_B [--model MODEL.irm] [--atol X]\n"
    "        max abs / rel / ULP difference and share of bit-identical elements; for two\n"
    "        --dump-all folders every shared tensor, in the model's order, first difference marked\n"
    "  dynamics --mode fd|of --video PATH --output-dir DIR [options]\n"
    "        frame-difference or optical-flow detector inputs of a video, as .npy\n"
    "\n"
    "Run `irtrack <command> --help` for a command's options.\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "help") || !std::strcmp(argv[1], "--help")) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const char* cmd = argv[1];
  if (!std::strcmp(cmd, "fuse")) return irtrack::cli::cmd_fuse(argc, argv);
  if (!std::strcmp(cmd, "score")) return irtrack::cli::cmd_score(argc, argv);
  if (!std::strcmp(cmd, "compare")) return irtrack::cli::cmd_compare(argc, argv);
  if (!std::strcmp(cmd, "info")) return irtrack::cli::cmd_info(argc, argv);
  if (!std::strcmp(cmd, "infer")) return irtrack::cli::cmd_infer(argc, argv);
  if (!std::strcmp(cmd, "layers")) return irtrack::cli::cmd_layers(argc, argv);
  if (!std::strcmp(cmd, "detect")) return irtrack::cli::cmd_detect(argc, argv);
  if (!std::strcmp(cmd, "convert")) {
#ifdef IRTRACK_TOOLS_HAVE_ONNX
    return irtrack::cli::cmd_convert(argc, argv);
#else
    std::fprintf(stderr, "irtrack convert: this build has no ONNX support (configure with -DIRTRACK_WITH_ONNX=ON)\n");
    return 2;
#endif
  }
  if (!std::strcmp(cmd, "dynamics")) {
#ifdef IRTRACK_TOOLS_HAVE_OPENCV
    return irtrack::cli::cmd_dynamics(argc, argv);
#else
    std::fprintf(stderr, "irtrack dynamics: this build has no OpenCV (configure with -DIRTRACK_WITH_OPENCV=ON)\n");
    return 2;
#endif
  }
  std::fprintf(stderr, "irtrack: unknown command '%s'\n\n%s", cmd, kUsage);
  return 2;
}

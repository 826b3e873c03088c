// The irtrack subcommands; each returns a process exit code (0 ok, 1 error, 2 usage).
#pragma once

namespace irtrack::cli {

int cmd_fuse(int argc, char** argv);
int cmd_score(int argc, char** argv);
int cmd_compare(int argc, char** argv);
int cmd_info(int argc, char** argv);
int cmd_infer(int argc, char** argv);
int cmd_layers(int argc, char** argv);
int cmd_detect(int argc, char** argv);
int cmd_convert(int argc, char** argv);  // built with ONNX only
int cmd_dynamics(int argc, char** argv);  // built with OpenCV only (video decoding)

}  // namespace irtrack::cli

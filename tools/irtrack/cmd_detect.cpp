// `irtrack detect`: one detector on one frame — an H x W x 3 uint8 input image (what
// `irtrack dynamics` writes: [g, d1, d2] or [g, v, u]) letterboxed into the model's input,
// the model run, decode + NMS, boxes mapped back to frame pixels. Prints the detections and
// the time of each stage.
#include <chrono>
#include <cstdio>
#include <vector>

#include "engine/formats/npy.h"
#include "engine/runtime/session.h"
#include "kernels/boxes/decode.h"
#include "kernels/framediff/fused_input.h"
#include "tools/irtrack/args.h"
#include "tools/irtrack/commands.h"

namespace irtrack::cli {
namespace {

int fail(const Status& st) {
  std::fprintf(stderr, "irtrack detect: %s\n", st.message().c_str());
  return 1;
}

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

int cmd_detect(int argc, char** argv) {
  ArgSpec spec;
  spec.value_flags = {"--image", "--threads", "--conf", "--iou", "--max-det", "--repeat", "--kernels"};
  spec.switches = {"--help", "--no-winograd"};
  Args args;
  Status st = parse_args(argc, argv, 2, spec, &args);
  const bool help = args.switches.count("--help") > 0;
  if (help || (st.ok() && (args.positional.size() != 1 || !args.has("--image")))) {
    std::fprintf(help ? stdout : stderr,
                 "usage: irtrack detect MODEL.irm --image FRAME.npy [--threads N] [--conf 0.2] [--iou 0.2]\n"
                 "                      [--max-det 5] [--repeat N] [--kernels reference|fast] [--no-winograd]\n"
                 "  FRAME.npy: H x W x 3 uint8 (as `irtrack dynamics` writes); letterboxed to the model\n"
                 "  input (pad 114; (v - mean) / std from the model's metadata, default /255);\n"
                 "  prints boxes in frame pixels (x1 y1 x2 y2 score)\n");
    return help ? 0 : 2;
  }
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack detect: %s\n", st.message().c_str());
    return 2;
  }
  long long threads = 1, max_det = 5, repeat = 0;
  double conf = 0.2, iou = 0.2;
  if (args.has("--threads")) st = to_int("--threads", args.get("--threads", ""), &threads);
  if (st.ok() && args.has("--max-det")) st = to_int("--max-det", args.get("--max-det", ""), &max_det);
  if (st.ok() && args.has("--repeat")) st = to_int("--repeat", args.get("--repeat", ""), &repeat);
  if (st.ok() && args.has("--conf")) st = to_double("--conf", args.get("--conf", ""), &conf);
  if (st.ok() && args.has("--iou")) st = to_double("--iou", args.get("--iou", ""), &iou);
  if (!st.ok()) return fail(st);
  if (threads < 1 || threads > 256) return fail(Status::Error("--threads must be 1..256"));
  if (max_det < 1 || repeat < 0 || !(conf >= 0 && conf <= 1) || !(iou > 0 && iou <= 1))
    return fail(Status::Error("--max-det must be >= 1, --repeat >= 0, --conf in [0, 1], --iou in (0, 1]"));

  SessionOptions o;
  o.threads = static_cast<int>(threads);
  const std::string kernels = args.get("--kernels", "fast");
  if (kernels != "reference" && kernels != "fast") return fail(Status::Error("--kernels must be reference or fast"));
  o.kernels = kernels == "fast" ? KernelSet::kFast : KernelSet::kReference;
  o.winograd = args.switches.count("--no-winograd") == 0;
  Session s;
  auto t = std::chrono::steady_clock::now();
  st = s.load(args.positional[0], o);
  if (!st.ok()) return fail(st);
  const double load_ms = ms_since(t);
  const TensorInfo& in = s.input_info(0);
  if (s.input_count() != 1 || in.dtype != DType::kFloat32 || in.shape.size() != 4 || in.shape[0] != 1 || in.shape[1] != 3)
    return fail(Status::Error("the model's input must be one float32 [1, 3, H, W] tensor"));
  const TensorInfo& out = s.output_info(0);
  if (out.shape.size() != 3 || out.shape[0] != 1 || out.shape[1] < 5)
    return fail(Status::Error("the model's first output must be [1, 4 + classes, anchors]"));

  NpyArray img;
  st = read_npy(args.get("--image", ""), &img);
  if (!st.ok()) return fail(st);
  if (img.dtype != NpyDtype::kUint8 || img.shape.size() != 3 || img.shape[2] != 3)
    return fail(Status::Error(args.get("--image", "") + ": need an H x W x 3 uint8 image"));
  const int h = static_cast<int>(img.shape[0]), w = static_cast<int>(img.shape[1]);
  std::vector<uint8_t> planes(static_cast<size_t>(3) * static_cast<size_t>(w) * static_cast<size_t>(h));
  for (size_t p = 0; p < static_cast<size_t>(w) * static_cast<size_t>(h); ++p)
    for (size_t c = 0; c < 3; ++c) planes[c * static_cast<size_t>(w) * static_cast<size_t>(h) + p] = img.data[p * 3 + c];
  ConstPlane8 src[3];
  for (int c = 0; c < 3; ++c) src[c] = {planes.data() + static_cast<size_t>(c) * static_cast<size_t>(w) * static_cast<size_t>(h), w, h, w};
  InputLayout layout;
  layout.width = static_cast<int>(in.shape[3]);
  layout.height = static_cast<int>(in.shape[2]);
  // Normalisation as the model file declares it (the converter always writes both keys).
  for (const char* key : {"irtrack.mean", "irtrack.std"}) {
    const auto it = s.graph().metadata.find(key);
    if (it == s.graph().metadata.end()) continue;
    const std::vector<std::string> parts = split_list(it->second);
    const bool is_mean = std::string(key) == "irtrack.mean";
    float* dst = is_mean ? layout.mean : layout.std;
    if (parts.size() != 3) return fail(Status::Error(std::string("metadata ") + key + " = '" + it->second + "' is not three numbers"));
    for (int c = 0; c < 3; ++c) {
      double v = 0;
      st = to_double(key, parts[static_cast<size_t>(c)], &v);
      if (!st.ok() || (!is_mean && !(v > 0))) return fail(Status::Error(std::string("metadata ") + key + " = '" + it->second + "' is invalid"));
      dst[c] = static_cast<float>(v);
    }
  }
  FusedInputBuilder builder;
  t = std::chrono::steady_clock::now();
  st = builder.build(src, layout, static_cast<float*>(s.input_data(0)));
  if (!st.ok()) return fail(st);
  const double input_ms = ms_since(t);
  t = std::chrono::steady_clock::now();
  st = s.run();
  if (!st.ok()) return fail(st);
  double run_ms = ms_since(t);
  for (long long r = 0; r < repeat; ++r) {
    t = std::chrono::steady_clock::now();
    st = s.run();
    if (!st.ok()) return fail(st);
    run_ms = std::min(run_ms, ms_since(t));
  }
  Letterbox lb;
  st = make_letterbox(w, h, layout.width, layout.height, &lb);
  if (!st.ok()) return fail(st);
  DecodeParams p;
  p.conf_thr = static_cast<float>(conf);
  p.iou_thr = static_cast<float>(iou);
  p.max_det = static_cast<size_t>(max_det);
  DetectionDecoder dec;
  std::vector<Detection> dets;
  t = std::chrono::steady_clock::now();
  st = dec.decode(static_cast<const float*>(s.output_data(0)), static_cast<size_t>(out.shape[1] - 4),
                  static_cast<size_t>(out.shape[2]), p, &lb, &dets);
  if (!st.ok()) return fail(st);
  const double decode_ms = ms_since(t);
  std::printf("%zu detection%s (frame %dx%d, model input %dx%d):\n", dets.size(), dets.size() == 1 ? "" : "s", w, h,
              layout.width, layout.height);
  for (const Detection& d : dets)
    std::printf("  %8.2f %8.2f %8.2f %8.2f  score %.4f  class %d\n", d.x1, d.y1, d.x2, d.y2, d.score, d.label);
  std::printf("timing: load %.1f ms, input %.3f ms, run %.1f ms%s (%d thread%s, %s kernels), decode+NMS %.3f ms\n",
              load_ms, input_ms, run_ms, repeat ? " (best of runs)" : "", o.threads, o.threads == 1 ? "" : "s",
              kernels.c_str(), decode_ms);
  return 0;
}

}  // namespace irtrack::cli

// `irtrack fuse`: offline replay of detections through WBF, best box and TC-Filtering.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "engine/formats/json_file.h"
#include "engine/replay/fuse_replay.h"
#include "tools/irtrack/args.h"
#include "tools/irtrack/commands.h"

namespace irtrack::cli {
namespace {

const char kHelp[] =
    "usage: irtrack fuse DET.json [DET.json ...] --output-dir DIR [options]\n"
    "  DET.json: COCO-style result list (image_id .../<sequence>/<frame>.<ext>,\n"
    "            bbox [x, y, w, h] pixels, score); one file per source (model or fold)\n"
    "  --image-size WxH            frame size of every sequence (default 640x512)\n"
    "  --image-size-for SEQ=WxH    frame size of one sequence (repeatable)\n"
    "  --min-score S[,S...]        per-source score cut, keep >= S (default 0)\n"
    "  --top-k K[,K...]            per-source boxes kept per frame (default 3)\n"
    "  --weights W[,W...]          per-source WBF weights (default 1)\n"
    "  --wbf-iou X                 WBF IoU threshold (default 0.5)\n"
    "  --wbf-skip X                WBF skip threshold (default 0.3)\n"
    "  --wbf-conf avg|max          WBF confidence type (default avg)\n"
    "  --best-min X                keep the best fused box if score > X (default 0.1)\n"
    "  --tc none|paper|authors     TC-Filtering form (default none)\n"
    "  --tc-distance D             d_max / max_movement (default 0.09)\n"
    "  --tc-units normalized|pixels  units of --tc-distance (default normalized)\n"
    "  --hold N                    hold the predicted position N frames on TC reject (0)\n"
    "  --fill-gaps                 offline linear interpolation across empty frames\n"
    "  --convention standard|authors  fusion convention (see README; default standard)\n"
    "writes DIR/<sequence>.json = {\"res\": [[x, y, w, h] | [] ...], \"frames\": [...]}\n";

// A per-source list: one value for all sources, or exactly one per source.
Status per_source(const Args& args, const std::string& flag, size_t n, const std::string& fallback,
                  std::vector<std::string>* out) {
  *out = split_list(args.get(flag, fallback));
  if (out->size() == 1) out->assign(n, out->front());
  if (out->size() != n)
    return Status::Error(flag + ": give one value or one per source (" + std::to_string(n) + ")");
  return Status::Ok();
}

Status build_options(const Args& args, size_t n_sources, ReplayOptions* o,
                     std::vector<ReplaySource>* sources) {
  IRTRACK_RETURN_IF_ERROR(to_size("--image-size", args.get("--image-size", "640x512"),
                                  &o->default_width, &o->default_height));
  const auto sf = args.values.find("--image-size-for");
  if (sf != args.values.end()) {
    for (const std::string& v : sf->second) {
      const size_t eq = v.find('=');
      if (eq == std::string::npos || eq == 0)
        return Status::Error("--image-size-for: expected SEQ=WxH, got '" + v + "'");
      int w, h;
      IRTRACK_RETURN_IF_ERROR(to_size("--image-size-for", v.substr(eq + 1), &w, &h));
      o->size_for[v.substr(0, eq)] = {w, h};
    }
  }
  std::vector<std::string> mins, ks, ws;
  IRTRACK_RETURN_IF_ERROR(per_source(args, "--min-score", n_sources, "0", &mins));
  IRTRACK_RETURN_IF_ERROR(per_source(args, "--top-k", n_sources, "3", &ks));
  IRTRACK_RETURN_IF_ERROR(per_source(args, "--weights", n_sources, "1", &ws));
  sources->resize(n_sources);
  for (size_t s = 0; s < n_sources; ++s) {
    ReplaySource& src = (*sources)[s];
    long long k;
    IRTRACK_RETURN_IF_ERROR(to_double("--min-score", mins[s], &src.min_score));
    IRTRACK_RETURN_IF_ERROR(to_int("--top-k", ks[s], &k));
    IRTRACK_RETURN_IF_ERROR(to_double("--weights", ws[s], &src.weight));
    if (k < 1) return Status::Error("--top-k must be >= 1");
    if (!(src.weight > 0)) return Status::Error("--weights must be > 0");
    src.top_k = static_cast<size_t>(k);
  }
  IRTRACK_RETURN_IF_ERROR(to_double("--wbf-iou", args.get("--wbf-iou", "0.5"), &o->wbf.iou_thr));
  IRTRACK_RETURN_IF_ERROR(to_double("--wbf-skip", args.get("--wbf-skip", "0.3"), &o->wbf.skip_thr));
  const std::string conf = args.get("--wbf-conf", "avg");
  if (conf == "avg") o->wbf.conf_type = WbfConfType::kAvg;
  else if (conf == "max") o->wbf.conf_type = WbfConfType::kMax;
  else return Status::Error("--wbf-conf: expected avg or max, got '" + conf + "'");
  IRTRACK_RETURN_IF_ERROR(to_double("--best-min", args.get("--best-min", "0.1"), &o->tracker.best_min));
  const std::string tc = args.get("--tc", "none");
  if (tc == "none") o->tracker.tc.mode = TcMode::kNone;
  else if (tc == "paper") o->tracker.tc.mode = TcMode::kPaper;
  else if (tc == "authors") o->tracker.tc.mode = TcMode::kAuthors;
  else return Status::Error("--tc: expected none, paper or authors, got '" + tc + "'");
  IRTRACK_RETURN_IF_ERROR(to_double("--tc-distance", args.get("--tc-distance", "0.09"),
                                    &o->tracker.tc.max_distance));
  if (o->tracker.tc.max_distance < 0) return Status::Error("--tc-distance must be >= 0");
  const std::string units = args.get("--tc-units", "normalized");
  if (units == "normalized") o->tracker.tc.units = TcUnits::kNormalized;
  else if (units == "pixels") o->tracker.tc.units = TcUnits::kPixels;
  else return Status::Error("--tc-units: expected normalized or pixels, got '" + units + "'");
  long long hold;
  IRTRACK_RETURN_IF_ERROR(to_int("--hold", args.get("--hold", "0"), &hold));
  if (hold < 0 || hold > 1000000) return Status::Error("--hold must be in [0, 1000000]");
  o->tracker.hold_frames = static_cast<int>(hold);
  o->fill_gaps = args.switches.count("--fill-gaps") > 0;
  const std::string conv = args.get("--convention", "standard");
  if (conv == "standard") o->convention = FusionConvention::kStandard;
  else if (conv == "authors") o->convention = FusionConvention::kAuthors;
  else return Status::Error("--convention: expected standard or authors, got '" + conv + "'");
  return Status::Ok();
}

}  // namespace

int cmd_fuse(int argc, char** argv) {
  ArgSpec spec;
  spec.value_flags = {"--output-dir", "--image-size", "--min-score", "--top-k", "--weights",
                      "--wbf-iou", "--wbf-skip", "--wbf-conf", "--best-min", "--tc",
                      "--tc-distance", "--tc-units", "--hold", "--convention"};
  spec.repeated_flags = {"--image-size-for"};
  spec.switches = {"--fill-gaps", "--help"};
  Args args;
  Status st = parse_args(argc, argv, 2, spec, &args);
  if (args.switches.count("--help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (st.ok() && args.positional.empty()) st = Status::Error("give at least one DET.json");
  if (st.ok() && !args.has("--output-dir")) st = Status::Error("--output-dir is required");
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack fuse: %s\n\n%s", st.message().c_str(), kHelp);
    return 2;
  }
  ReplayOptions options;
  std::vector<ReplaySource> sources;
  st = build_options(args, args.positional.size(), &options, &sources);
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack fuse: %s\n", st.message().c_str());
    return 2;
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::vector<CocoDetection>> lists(args.positional.size());
  for (size_t s = 0; s < args.positional.size(); ++s) {
    st = read_coco_detections(args.positional[s], &lists[s]);
    if (!st.ok()) {
      std::fprintf(stderr, "irtrack fuse: %s\n", st.message().c_str());
      return 1;
    }
    sources[s].name = args.positional[s];
    sources[s].detections = &lists[s];
    std::fprintf(stderr, "read %s: %zu detections\n", args.positional[s].c_str(), lists[s].size());
  }
  const auto t1 = std::chrono::steady_clock::now();
  std::vector<SequenceTrack> tracks;
  st = replay_fusion(sources, options, &tracks,
                     [](const std::string& m) { std::fprintf(stderr, "%s\n", m.c_str()); });
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack fuse: %s\n", st.message().c_str());
    return 1;
  }
  const auto t2 = std::chrono::steady_clock::now();
  const std::string dir = args.get("--output-dir", "");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "irtrack fuse: cannot create %s: %s\n", dir.c_str(), ec.message().c_str());
    return 1;
  }
  size_t frames = 0;
  for (const SequenceTrack& t : tracks) {
    st = write_text_file_atomic(dir + "/" + t.sequence + ".json", results_to_json(t.track));
    if (!st.ok()) {
      std::fprintf(stderr, "irtrack fuse: %s\n", st.message().c_str());
      return 1;
    }
    frames += t.track.res.size();
    std::printf("%-28s %6zu frames %6zu with a target\n", t.sequence.c_str(), t.track.res.size(),
                t.frames_with_box);
  }
  const auto ms = [](auto a, auto b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  std::printf("%zu sequences, %zu frames: read %.1f ms, fuse+track %.1f ms (%.2f us/frame)\n",
              tracks.size(), frames, ms(t0, t1), ms(t1, t2),
              frames ? 1000.0 * ms(t1, t2) / static_cast<double>(frames) : 0.0);
  return 0;
}

}  // namespace irtrack::cli

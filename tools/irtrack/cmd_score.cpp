// `irtrack score`: Anti-UAV challenge score of a results folder against its labels.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "engine/eval/antiuav_score.h"
#include "engine/formats/challenge_format.h"
#include "tools/irtrack/args.h"
#include "tools/irtrack/commands.h"

namespace irtrack::cli {
namespace {

const char kHelp[] =
    "usage: irtrack score RESULTS_DIR LABELS_DIR [--json]\n"
    "  RESULTS_DIR/<seq>.json: {\"res\": [[x, y, w, h] | [] ...]}\n"
    "  labels: LABELS_DIR/<seq>/IR_label.json or LABELS_DIR/<seq>.json\n"
    "  prints each sequence's score (mean IoU term - 0.2 (M/T*)^0.3) and the mean;\n"
    "  --json prints the same as one JSON object\n";

namespace fs = std::filesystem;

Status find_label(const fs::path& labels_dir, const std::string& seq, fs::path* out) {
  for (const fs::path& p : {labels_dir / seq / "IR_label.json", labels_dir / (seq + ".json")}) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) {
      *out = p;
      return Status::Ok();
    }
  }
  return Status::Error("no labels for sequence '" + seq + "' under " + labels_dir.string());
}

}  // namespace

int cmd_score(int argc, char** argv) {
  ArgSpec spec;
  spec.switches = {"--json", "--help"};
  Args args;
  Status st = parse_args(argc, argv, 2, spec, &args);
  if (args.switches.count("--help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (st.ok() && args.positional.size() != 2) st = Status::Error("give RESULTS_DIR and LABELS_DIR");
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack score: %s\n\n%s", st.message().c_str(), kHelp);
    return 2;
  }
  const fs::path results_dir = args.positional[0], labels_dir = args.positional[1];
  std::error_code ec;
  if (!fs::is_directory(results_dir, ec)) {
    std::fprintf(stderr, "irtrack score: %s is not a directory\n", results_dir.c_str());
    return 1;
  }
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(results_dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::fprintf(stderr, "irtrack score: no .json results in %s\n", results_dir.c_str());
    return 1;
  }
  nlohmann::json report = {{"sequences", nlohmann::json::object()}};
  double total = 0;
  for (const fs::path& f : files) {
    const std::string seq = f.stem().string();
    TrackResult result;
    std::vector<LabelFrame> labels;
    fs::path label_path;
    SequenceScore score;
    st = read_results(f.string(), &result);
    if (st.ok()) st = find_label(labels_dir, seq, &label_path);
    if (st.ok()) st = read_labels(label_path.string(), &labels);
    if (st.ok()) st = score_sequence(result.res, labels, &score).prefix(f.string());
    if (!st.ok()) {
      std::fprintf(stderr, "irtrack score: %s\n", st.message().c_str());
      return 1;
    }
    total += score.score;
    report["sequences"][seq] = {{"score", score.score},           {"mean", score.mean},
                                {"penalty", score.penalty},       {"frames", score.scored_frames},
                                {"present", score.present_frames}, {"missed", score.missed_frames}};
    if (!args.switches.count("--json"))
      std::printf("%-28s score %.6f  (mean %.6f - penalty %.6f; T=%d T*=%d M=%d)\n", seq.c_str(),
                  score.score, score.mean, score.penalty, score.scored_frames,
                  score.present_frames, score.missed_frames);
  }
  const double mean = total / static_cast<double>(files.size());
  report["mean"] = mean;
  if (args.switches.count("--json"))
    std::printf("%s\n", report.dump(2).c_str());
  else
    std::printf("mean over %zu sequences: %.6f\n", files.size(), mean);
  return 0;
}

}  // namespace irtrack::cli

// `irtrack compare`: how two .npy tensors differ, or every tensor two folders of .npy files
// share (two `irtrack infer --dump-all` runs: kernel sets, ISAs, thread counts, or another
// engine's dump under the same names), for validation against reference outputs. With
// --model the folders' tensors are listed in the order the model computes them, so the first
// tensor that differs is the first layer that does.
#include <cinttypes>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "engine/eval/tensor_compare.h"
#include "engine/runtime/session.h"
#include "tools/irtrack/args.h"
#include "tools/irtrack/commands.h"
#include "tools/irtrack/tensor_files.h"

namespace irtrack::cli {
namespace {

namespace fs = std::filesystem;

const char kUsage[] =
    "usage: irtrack compare A.npy B.npy\n"
    "       irtrack compare DIR_A DIR_B [--model MODEL.irm] [--atol X]\n"
    "  prints max abs / max rel / max ULP difference and the share of bit-identical elements;\n"
    "  for two folders, one line per .npy file both hold (in the model's order of computation\n"
    "  with --model: its inputs, then each node's outputs; files it does not name follow, by\n"
    "  name), the first tensor whose max abs difference exceeds --atol (default 0: any bit\n"
    "  differs) marked, and the files only one folder holds; a file that cannot be read or\n"
    "  compared is named and skipped, and the exit code is then 1\n";

int fail(const Status& st, int code) {
  std::fprintf(stderr, "irtrack compare: %s\n", st.message().c_str());
  return code;
}

double identical_percent(const TensorDiff& d) {
  return d.count ? 100.0 * static_cast<double>(d.identical) / static_cast<double>(d.count) : 100.0;
}

// The .npy file names in `dir` (not recursive).
Status npy_files(const std::string& dir, std::set<std::string>* out) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_regular_file() && e.path().extension() == ".npy") out->insert(e.path().filename().string());
  }
  if (ec) return Status::Error(dir + ": cannot list the folder (" + ec.message() + ")");
  return Status::Ok();
}

// The model's tensors as file names in the order it computes them, each with what makes it.
Status model_order(const std::string& path, std::vector<std::pair<std::string, std::string>>* out) {
  Session s;
  IRTRACK_RETURN_IF_ERROR(s.load(path, SessionOptions()).prefix(path));
  const Graph& g = s.graph();
  std::set<std::string> listed;
  const auto add = [&](int32_t t, const std::string& what) {
    if (t < 0) return;
    const std::string f = tensor_file_name(g.tensors[static_cast<size_t>(t)].name);
    if (listed.insert(f).second) out->emplace_back(f, what);
  };
  for (int32_t t : g.inputs) add(t, "input");
  for (const Node& n : g.nodes)
    for (int32_t t : n.outputs) add(t, n.op + " " + n.name);
  return Status::Ok();
}

int compare_files(const std::string& a_path, const std::string& b_path) {
  NpyArray a, b;
  TensorDiff d;
  Status st = read_npy(a_path, &a);
  if (st.ok()) st = read_npy(b_path, &b);
  if (st.ok()) st = compare_tensors(a, b, &d).prefix(a_path + " vs " + b_path);
  if (!st.ok()) return fail(st, 1);
  std::printf("%zu elements (%s): max abs %.9g, max rel %.9g, max ULP %" PRIu64 ", bit-identical %.6f%% (%zu)\n",
              d.count, npy_dtype_name(a.dtype), d.max_abs, d.max_rel, d.max_ulp, identical_percent(d), d.identical);
  if (d.identical != d.count) std::printf("largest difference at flat index %zu\n", d.worst_index);
  return 0;
}

int compare_dirs(const std::string& a_dir, const std::string& b_dir, const std::string& model, double atol) {
  std::set<std::string> in_a, in_b;
  Status st = npy_files(a_dir, &in_a);
  if (st.ok()) st = npy_files(b_dir, &in_b);
  if (!st.ok()) return fail(st, 1);
  std::vector<std::pair<std::string, std::string>> order;  // file, what makes it
  if (!model.empty()) {
    st = model_order(model, &order);
    if (!st.ok()) return fail(st, 1);
  }
  std::set<std::string> ordered;
  for (const auto& o : order) ordered.insert(o.first);
  for (const std::string& f : in_a)
    if (in_b.count(f) && !ordered.count(f)) order.emplace_back(f, model.empty() ? "" : "not in the model");
  size_t compared = 0, identical = 0, unreadable = 0;
  std::string first;
  for (const auto& o : order) {
    const std::string& f = o.first;
    if (!in_a.count(f) || !in_b.count(f)) continue;
    NpyArray a, b;
    TensorDiff d;
    st = read_npy(a_dir + "/" + f, &a);
    if (st.ok()) st = read_npy(b_dir + "/" + f, &b);
    if (st.ok()) st = compare_tensors(a, b, &d).prefix(f);
    if (!st.ok()) {  // reported, and the other tensors still compared
      std::fprintf(stderr, "irtrack compare: %s\n", st.message().c_str());
      ++unreadable;
      continue;
    }
    ++compared;
    if (d.identical == d.count) ++identical;
    const bool beyond = d.identical != d.count && !(d.max_abs <= atol);
    const bool is_first = beyond && first.empty();
    if (is_first) first = f + (o.second.empty() ? "" : " (" + o.second + ")");
    std::printf("%s%s: %zu elements, max abs %.6g, max ULP %" PRIu64 ", bit-identical %.4f%%%s\n", f.c_str(),
                o.second.empty() ? "" : (" [" + o.second + "]").c_str(), d.count, d.max_abs, d.max_ulp,
                identical_percent(d), is_first ? "  <- first difference" : "");
  }
  std::printf("%zu tensors in both folders, %zu bit-identical; ", compared + unreadable, identical);
  if (first.empty()) std::printf("none differs by more than %g\n", atol);
  else std::printf("first beyond %g: %s\n", atol, first.c_str());
  for (const auto& side : {std::make_pair(&in_a, &in_b), std::make_pair(&in_b, &in_a)}) {
    std::vector<std::string> only;
    for (const std::string& f : *side.first)
      if (!side.second->count(f)) only.push_back(f);
    if (only.empty()) continue;
    std::printf("only in %s (%zu):", (side.first == &in_a ? a_dir : b_dir).c_str(), only.size());
    for (const std::string& f : only) std::printf(" %s", f.c_str());
    std::printf("\n");
  }
  if (unreadable > 0) {
    std::fprintf(stderr, "irtrack compare: %zu tensor%s not compared (above)\n", unreadable, unreadable == 1 ? "" : "s");
    return 1;
  }
  return 0;
}

}  // namespace

int cmd_compare(int argc, char** argv) {
  ArgSpec spec;
  spec.value_flags = {"--model", "--atol"};
  spec.switches = {"--help"};
  Args args;
  Status st = parse_args(argc, argv, 2, spec, &args);
  if (args.switches.count("--help") || (st.ok() && args.positional.size() != 2)) {
    std::fputs(kUsage, args.switches.count("--help") ? stdout : stderr);
    return args.switches.count("--help") ? 0 : 2;
  }
  if (!st.ok()) return fail(st, 2);
  const std::string& a = args.positional[0];
  const std::string& b = args.positional[1];
  std::error_code ec;
  for (const std::string* path : {&a, &b})
    if (!fs::exists(*path, ec)) return fail(Status::Error(*path + ": no such file or folder"), 1);
  const bool a_dir = fs::is_directory(a, ec), b_dir = fs::is_directory(b, ec);
  if (a_dir != b_dir)
    return fail(Status::Error("compare two .npy files or two folders, not a " + std::string(a_dir ? "folder" : "file") +
                              " (" + a + ") and a " + (b_dir ? "folder" : "file") + " (" + b + ")"),
                2);
  if (!a_dir) {
    if (args.has("--model") || args.has("--atol")) return fail(Status::Error("--model and --atol are for two folders"), 2);
    return compare_files(a, b);
  }
  double atol = 0;
  if (args.has("--atol")) {
    const std::string v = args.get("--atol", "");
    char* end = nullptr;
    atol = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !(atol >= 0) || atol == HUGE_VAL)
      return fail(Status::Error("--atol: '" + v + "' is not a finite number >= 0"), 2);
  }
  return compare_dirs(a, b, args.get("--model", ""), atol);
}

}  // namespace irtrack::cli

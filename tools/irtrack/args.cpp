// Command-line parsing (see args.h).
#include "tools/irtrack/args.h"

#include "kernels/common/isa.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace irtrack::cli {

std::string Args::get(const std::string& flag, const std::string& fallback) const {
  const auto it = values.find(flag);
  return it == values.end() ? fallback : it->second.back();
}

Status parse_args(int argc, char** argv, int first, const ArgSpec& spec, Args* out) {
  for (int i = first; i < argc; ++i) {
    std::string a = argv[i];
    if (a.size() < 3 || a.compare(0, 2, "--") != 0) {
      out->positional.push_back(a);
      continue;
    }
    std::string value;
    bool inline_value = false;
    const size_t eq = a.find('=');
    if (eq != std::string::npos) {
      value = a.substr(eq + 1);
      a = a.substr(0, eq);
      inline_value = true;
    }
    if (spec.switches.count(a)) {
      if (inline_value) return Status::Error(a + " takes no value");
      out->switches.insert(a);
    } else if (spec.value_flags.count(a) || spec.repeated_flags.count(a)) {
      if (!inline_value) {
        if (i + 1 >= argc) return Status::Error(a + " needs a value");
        value = argv[++i];
      }
      auto& slot = out->values[a];
      if (!slot.empty() && !spec.repeated_flags.count(a)) return Status::Error(a + " given twice");
      slot.push_back(value);
    } else {
      return Status::Error("unknown option " + a);
    }
  }
  return Status::Ok();
}

Status to_double(const std::string& flag, const std::string& text, double* out) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno != 0 || !std::isfinite(v))
    return Status::Error(flag + ": '" + text + "' is not a finite number");
  *out = v;
  return Status::Ok();
}

Status to_int(const std::string& flag, const std::string& text, long long* out) {
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno != 0)
    return Status::Error(flag + ": '" + text + "' is not an integer");
  *out = v;
  return Status::Ok();
}

Status to_size(const std::string& flag, const std::string& text, int* w, int* h) {
  const size_t x = text.find('x');
  long long lw = 0, lh = 0;
  if (x == std::string::npos || !to_int(flag, text.substr(0, x), &lw).ok() ||
      !to_int(flag, text.substr(x + 1), &lh).ok() || lw <= 0 || lh <= 0 || lw > 1 << 16 ||
      lh > 1 << 16)
    return Status::Error(flag + ": '" + text + "' is not a size WxH (e.g. 640x512)");
  *w = static_cast<int>(lw);
  *h = static_cast<int>(lh);
  return Status::Ok();
}

std::vector<std::string> split_list(const std::string& text, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t p = text.find(sep, start);
    out.push_back(text.substr(start, p == std::string::npos ? std::string::npos : p - start));
    if (p == std::string::npos) break;
    start = p + 1;
  }
  return out;
}

Status apply_isa_flag(const Args& args) {
  if (!args.has("--isa")) return Status::Ok();
  Isa isa;
  Status st = parse_isa(args.get("--isa", ""), &isa);
  return st.ok() ? set_isa_override(isa) : st;
}

}  // namespace irtrack::cli

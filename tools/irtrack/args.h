// A small command-line parser for the irtrack subcommands: positionals plus --flag VALUE,
// --flag=VALUE and boolean --switch; unknown flags are errors, never ignored.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "kernels/common/status.h"

namespace irtrack::cli {

struct ArgSpec {
  std::set<std::string> value_flags;     // take a value
  std::set<std::string> repeated_flags;  // value flags that may repeat
  std::set<std::string> switches;        // take none
};

struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::vector<std::string>> values;
  std::set<std::string> switches;

  bool has(const std::string& flag) const { return values.count(flag) || switches.count(flag); }
  std::string get(const std::string& flag, const std::string& fallback) const;
};

Status parse_args(int argc, char** argv, int first, const ArgSpec& spec, Args* out);

// Typed conversions with messages naming the flag.
Status to_double(const std::string& flag, const std::string& text, double* out);
Status to_int(const std::string& flag, const std::string& text, long long* out);
// "640x512" -> (640, 512)
Status to_size(const std::string& flag, const std::string& text, int* w, int* h);
// With --isa NAME present: forces that ISA for the dispatched kernels (an error naming the
// ISA if it is unknown or not available here). Without it: nothing.
Status apply_isa_flag(const Args& args);
// "a,b,c" -> {"a", "b", "c"}
std::vector<std::string> split_list(const std::string& text, char sep = ',');

}  // namespace irtrack::cli

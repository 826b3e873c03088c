// A console reporter that also remembers each benchmark's real time per iteration, so a
// benchmark binary can print "ours vs peer, measured in this run" ratios at the end.
#pragma once

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace irtrack::bench {

class PeerRatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.error_occurred) continue;
      // With repetitions, keep the median aggregate; otherwise the single run.
      const std::string name = r.run_name.str();
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name != "median") continue;
      ms_[name] = r.GetAdjustedRealTime() * unit_to_ms(r.time_unit);
    }
  }
  // The remembered time of a benchmark in ms, or -1 if it did not run.
  double ms(const std::string& name) const {
    const auto it = ms_.find(name);
    return it == ms_.end() ? -1.0 : it->second;
  }
  // Prints "label: ours A ms, peer B ms -> B/A x" for each (ours, peer) pair that ran.
  void print_ratios(const std::vector<std::pair<std::string, std::string>>& pairs, const char* label) const {
    for (const auto& p : pairs) {
      const double a = ms(p.first), b = ms(p.second);
      if (a < 0 || b < 0) continue;
      std::printf("%s: %s %.3f ms vs %s %.3f ms -> %.2fx\n", label, p.first.c_str(), a, p.second.c_str(), b, b / a);
    }
  }

 private:
  static double unit_to_ms(benchmark::TimeUnit u) {
    switch (u) {
      case benchmark::kNanosecond: return 1e-6;
      case benchmark::kMicrosecond: return 1e-3;
      case benchmark::kMillisecond: return 1.0;
      default: return 1e3;
    }
  }
  std::map<std::string, double> ms_;
};

}  // namespace irtrack::bench

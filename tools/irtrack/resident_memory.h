// Resident memory of this process, for `irtrack infer`'s report of what loading and running a
// model added (the same measure bench/peers/ort_latency.js takes of ONNX Runtime): the peak
// resident set at the end minus the resident set before loading. Linux; 0 where unknown.
#pragma once

#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>

namespace irtrack::cli {

// Current resident set in bytes (/proc/self/statm), 0 if unreadable.
inline long long current_rss_bytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  long long total = 0, resident = 0;
  const int got = std::fscanf(f, "%lld %lld", &total, &resident);
  std::fclose(f);
  return got == 2 ? resident * static_cast<long long>(sysconf(_SC_PAGESIZE)) : 0;
}

// Peak resident set since the process started, in bytes (getrusage reports kilobytes on Linux).
inline long long peak_rss_bytes() {
  rusage u{};
  return getrusage(RUSAGE_SELF, &u) == 0 ? static_cast<long long>(u.ru_maxrss) * 1024 : 0;
}

}  // namespace irtrack::cli

// CPU feature detection and the process-wide ISA choice.
#include "kernels/common/isa.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace irtrack {
namespace {

bool compiled_in(Isa isa) {
  switch (isa) {
    case Isa::kScalar: return true;
#ifdef IRTRACK_HAVE_ISA_SSE4
    case Isa::kSse4: return true;
#endif
#ifdef IRTRACK_HAVE_ISA_AVX2
    case Isa::kAvx2: return true;
#endif
#ifdef IRTRACK_HAVE_ISA_AVX512
    case Isa::kAvx512: return true;
#endif
#ifdef IRTRACK_HAVE_ISA_NEON
    case Isa::kNeon: return true;
#endif
    default: return false;
  }
}

bool cpu_runs(Isa isa) {
  switch (isa) {
    case Isa::kScalar: return true;
#if defined(__x86_64__) || defined(__i386__)
    case Isa::kSse4: return __builtin_cpu_supports("sse4.2");
    case Isa::kAvx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    // The AVX-512 variants are built for F+BW+DQ+VL (Skylake-SP and later).
    case Isa::kAvx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
#endif
#if defined(__aarch64__)
    case Isa::kNeon: return true;  // Advanced SIMD is mandatory on AArch64.
#endif
    default: return false;
  }
}

constexpr int kNoOverride = -1;
constexpr int kUnread = -2;
std::atomic<int> g_override{kUnread};

int read_env_override() {
  const char* env = std::getenv("IRTRACK_ISA");
  if (env == nullptr || *env == '\0') return kNoOverride;
  Isa isa;
  // A bad or unavailable IRTRACK_ISA is reported, not obeyed: the best ISA runs instead,
  // which gives the same bits (every variant matches the reference), so nothing is wrong
  // but the speed the user asked to see.
  Status st = parse_isa(env, &isa);
  if (st.ok() && !isa_available(isa)) st = Status::Error(std::string("ISA not available here: ") + env);
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack: IRTRACK_ISA ignored: %s\n", st.message().c_str());
    return kNoOverride;
  }
  return static_cast<int>(isa);
}

}  // namespace

const char* isa_name(Isa isa) {
  switch (isa) {
    case Isa::kScalar: return "scalar";
    case Isa::kSse4: return "sse4";
    case Isa::kAvx2: return "avx2";
    case Isa::kAvx512: return "avx512";
    case Isa::kNeon: return "neon";
  }
  return "unknown";
}

Status parse_isa(const std::string& name, Isa* out) {
  static const struct { const char* name; Isa isa; } kNames[] = {
      {"scalar", Isa::kScalar}, {"reference", Isa::kScalar}, {"sse4", Isa::kSse4},
      {"avx2", Isa::kAvx2},     {"avx512", Isa::kAvx512},    {"neon", Isa::kNeon}};
  for (const auto& n : kNames) {
    if (name == n.name) {
      *out = n.isa;
      return Status::Ok();
    }
  }
  return Status::Error("unknown ISA '" + name + "' (expected scalar|sse4|avx2|avx512|neon)");
}

bool isa_available(Isa isa) { return compiled_in(isa) && cpu_runs(isa); }

std::vector<Isa> available_isas() {
  std::vector<Isa> out;
  for (Isa isa : {Isa::kScalar, Isa::kSse4, Isa::kAvx2, Isa::kAvx512, Isa::kNeon})
    if (isa_available(isa)) out.push_back(isa);
  return out;
}

Isa active_isa() {
  int v = g_override.load(std::memory_order_acquire);
  if (v == kUnread) {
    int expected = kUnread;
    g_override.compare_exchange_strong(expected, read_env_override());
    v = g_override.load(std::memory_order_acquire);
  }
  if (v >= 0) return static_cast<Isa>(v);
  // The best available without building available_isas()'s vector: the per-frame kernels
  // (flow, frame dynamics, score scan) look their table up on every call, which must not
  // allocate (tests/flow/test_farneback_allocations.cpp).
  for (Isa isa : {Isa::kNeon, Isa::kAvx512, Isa::kAvx2, Isa::kSse4})
    if (isa_available(isa)) return isa;
  return Isa::kScalar;
}

Status set_isa_override(Isa isa) {
  if (!isa_available(isa))
    return Status::Error(std::string("ISA not available on this CPU/build: ") + isa_name(isa));
  g_override.store(static_cast<int>(isa), std::memory_order_release);
  return Status::Ok();
}

void clear_isa_override() { g_override.store(kNoOverride, std::memory_order_release); }

}  // namespace irtrack

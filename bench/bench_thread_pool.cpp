// The thread pool's hand-offs: a sequence of short balanced jobs, as a detector run is (a few
// hundred parallel_for calls per run, tens of microseconds to milliseconds each), at 1 and 2
// threads, with the pool's threads either free to use every CPU or all pinned to one
// (shared_core:1 — what a 2-thread run meets when another process, or the VM's host, takes the
// other CPU). Every setting runs the same items, so a job at shared_core:1 should take about
// as long as at threads:1 (the same CPU time on one core), not longer. Counter: jobs/s.
//   build/bench/bench_thread_pool
#include <benchmark/benchmark.h>
#include <sched.h>

#include <cstddef>
#include <vector>

#include "kernels/common/thread_pool.h"

namespace irtrack {
namespace {

// Dependent arithmetic, ~0.65 µs per item here (a 64-item job ~41 µs at 1 thread); the exact
// figure does not matter: the same items run at every setting.
float item_work(size_t item, float seed) {
  float x = seed + static_cast<float>(item);
  for (int k = 0; k < 400; ++k) x = x * 0.999f + 0.5f;
  return x;
}

// Pins the calling thread (and the threads it creates later) to the CPU it runs on, and
// restores the previous affinity on destruction.
class PinToThisCpu {
 public:
  explicit PinToThisCpu(bool on) : on_(on) {
    if (!on_) return;
    sched_getaffinity(0, sizeof before_, &before_);
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(sched_getcpu(), &one);
    on_ = sched_setaffinity(0, sizeof one, &one) == 0;
  }
  ~PinToThisCpu() {
    if (on_) sched_setaffinity(0, sizeof before_, &before_);
  }
  bool pinned() const { return on_; }

 private:
  bool on_;
  cpu_set_t before_{};
};

void BM_HandOffs(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const bool shared_core = state.range(1) != 0;
  constexpr int kJobs = 200;
  constexpr size_t kItems = 64;
  PinToThisCpu pin(shared_core);
  if (shared_core && !pin.pinned()) {
    state.SkipWithError("could not pin the benchmark to one CPU");
    return;
  }
  ThreadPool pool(threads);  // created after the pin: its workers inherit it
  std::vector<float> out(kItems);
  float seed = 1.0f;
  for (auto _ : state) {
    for (int j = 0; j < kJobs; ++j) {
      pool.parallel_for_balanced(kItems, 4, [&](size_t b, size_t e, int) {
        for (size_t i = b; i < e; ++i) out[i] = item_work(i, seed);
      });
      seed = out[kItems - 1] * 1e-6f;  // the next job depends on this one, as layers do
    }
    benchmark::DoNotOptimize(seed);
  }
  state.counters["jobs/s"] = benchmark::Counter(kJobs, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_HandOffs)
    ->ArgNames({"threads", "shared_core"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace irtrack

BENCHMARK_MAIN();

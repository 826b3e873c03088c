// Memory access probes behind two design choices of the Farneback flow at several threads
// (kernels/flow/farneback.h), measured so anyone can rerun them (GB/s of bytes read):
//  * BM_PlaneRead: one thread reading half of 5 float planes of 640x512 — rows 0..255
//    (contiguous) or columns 0..319 of every row (1280-byte runs 2560 bytes apart). The
//    column half reads slower on one thread alone: the access pattern, not sharing, is
//    what the column parts' own blocks (ColumnBlock) avoid.
//  * BM_ReadWrittenBy: one thread reading 2.5 MB just written by itself or by a thread on
//    the other CPU. The row pipeline moves every matrix row across cores; in some minutes
//    this VM reads the other core's data at the speed of its own, in others at a third.
#include <benchmark/benchmark.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <thread>
#include <vector>

#if defined(__linux__)
#include <pthread.h>
#include <sched.h>
#endif

namespace {

// Reads n 64-bit words with 8 independent sums (integer adds reorder freely, so the
// compiler vectorises the loop).
uint64_t read_words(const uint64_t* p, size_t n) {
  uint64_t s[8] = {};
  for (size_t i = 0; i + 8 <= n; i += 8)
    for (int j = 0; j < 8; ++j) s[j] += p[i + j];
  uint64_t t = 0;
  for (uint64_t v : s) t += v;
  return t;
}

void BM_PlaneRead(benchmark::State& state) {
  constexpr int kW = 640, kH = 512, kPlanes = 5;
  const bool columns = state.range(0) == 1;
  std::vector<float> planes(static_cast<size_t>(kW) * kH * kPlanes, 1.0f);
  for (auto _ : state) {
    uint64_t sum = 0;
    for (int p = 0; p < kPlanes; ++p) {
      const float* plane = planes.data() + static_cast<size_t>(p) * kW * kH;
      if (columns) {
        for (int y = 0; y < kH; ++y)
          sum += read_words(reinterpret_cast<const uint64_t*>(plane + static_cast<size_t>(y) * kW), kW / 4);
      } else {
        sum += read_words(reinterpret_cast<const uint64_t*>(plane), static_cast<size_t>(kW) * kH / 4);
      }
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["GB/s"] = benchmark::Counter(static_cast<double>(kW) * kH * kPlanes * 2.0,
                                              benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(columns ? "columns 0..319 of every row" : "rows 0..255");
}
BENCHMARK(BM_PlaneRead)->ArgName("column_half")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

#if defined(__linux__)
bool pin_to(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

void BM_ReadWrittenBy(benchmark::State& state) {
  const bool other = state.range(0) == 1;
  const size_t words = (2560u << 10) / sizeof(uint64_t);
  std::vector<uint64_t> buf(words, 1);
  const int here = sched_getcpu();
  const int there = here == 0 ? 1 : 0;
  if (static_cast<int>(std::thread::hardware_concurrency()) < 2 || !pin_to(here)) {
    state.SkipWithError("needs two CPUs and affinity");
    return;
  }
  // The writer: pinned to the other CPU, writes the buffer each time `turn` becomes 1.
  std::atomic<int> turn{0};
  std::thread writer([&] {
    pin_to(there);
    for (uint64_t round = 1;; ++round) {
      int t;
      while ((t = turn.load(std::memory_order_acquire)) == 0) {
      }
      if (t < 0) return;
      for (size_t i = 0; i < words; ++i) buf[i] = round + i;
      turn.store(0, std::memory_order_release);
    }
  });
  uint64_t round = 0;
  for (auto _ : state) {
    if (other) {
      turn.store(1, std::memory_order_release);
      while (turn.load(std::memory_order_acquire) != 0) {
      }
    } else {
      ++round;
      for (size_t i = 0; i < words; ++i) buf[i] = round + i;
    }
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(read_words(buf.data(), words));
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  turn.store(-1, std::memory_order_release);
  writer.join();
  cpu_set_t all;
  CPU_ZERO(&all);
  for (unsigned c = 0; c < std::thread::hardware_concurrency(); ++c) CPU_SET(c, &all);
  pthread_setaffinity_np(pthread_self(), sizeof all, &all);
  state.counters["GB/s"] = benchmark::Counter(static_cast<double>(words * sizeof(uint64_t)),
                                              benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(other ? "written by the other CPU" : "written by this CPU");
}
BENCHMARK(BM_ReadWrittenBy)->ArgName("other_cpu")->Arg(0)->Arg(1)->UseManualTime()->Unit(benchmark::kMicrosecond);
#endif

}  // namespace

BENCHMARK_MAIN();

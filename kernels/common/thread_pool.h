// ThreadPool: a fixed set of workers running one parallel_for at a time.
//
// Hand-off: a detector run is hundreds of parallel_for calls a few microseconds to a few
// milliseconds apart, and waking a sleeping thread costs tens of microseconds (more in a VM),
// so workers and the caller spin on atomics for a short while (kSpin) before sleeping on a
// condition variable. Idle pools therefore sleep. After its first few microseconds a spin
// also yields the core now and then: with more threads than free cores (another process, or
// the VM's other CPU taken away) a pure spin held the core the awaited thread needed — two
// threads on one CPU ran the hidden-256 + v11 detector at 1.73x one thread's time, now 1.07x
// (bench/bench_thread_pool times the hand-offs both ways).
//
// The work split is deterministic — [0, n) is cut into `threads` contiguous chunks, chunk t
// to thread t (the caller runs chunk 0) — and kernels only split over independent outputs,
// so results never depend on the thread count or on scheduling.
//
// parallel_for_balanced starts from the same chunks but lets a thread that has finished its
// own take work from the end of another's: on this VM one of two threads often ran its even
// half of a layer 15-35 % slower than the other (per-thread timers in a throwaway build, the
// 2-thread hidden-256 + v11 detector; which thread changed between runs), and an even split
// waits for the slower. Which thread runs an item then depends on timing, so it is only for
// work whose every item's result is independent of the thread and of how the items are
// grouped into calls (the convolution kernels' rows, pixel blocks and tile rows).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace irtrack {

// A non-owning reference to a callable fn(begin, end, thread_index): unlike std::function it
// never allocates, so a parallel_for per row pass costs no heap traffic.
class RangeFn {
 public:
  template <class F>
  RangeFn(const F& f)  // NOLINT: implicit by design, like std::function
      : obj_(&f), call_([](const void* o, size_t b, size_t e, int t) { (*static_cast<const F*>(o))(b, e, t); }) {}
  void operator()(size_t b, size_t e, int t) const { call_(obj_, b, e, t); }

 private:
  const void* obj_;
  void (*call_)(const void*, size_t, size_t, int);
};

class ThreadPool {
 public:
  // threads >= 1; threads - 1 workers are started.
  explicit ThreadPool(int threads = 1);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  // fn(begin, end, thread_index) over contiguous chunks of [0, n). Blocks until done.
  void parallel_for(size_t n, RangeFn fn);
  // Every item of [0, n) exactly once, over calls fn(begin, end, thread_index), several per
  // thread: each thread takes pieces from the front of its chunk (a quarter of what is left,
  // at least `grain` items), then `grain` items at a time from the back of the chunk with the
  // most left. Blocks until done; allocates nothing.
  void parallel_for_balanced(size_t n, size_t grain, RangeFn fn);

  // Busy time per thread, for profiles: with timing on, each thread adds the wall time of its
  // share of every job (its fn calls, and any waiting inside them) to busy_time(thread). Set
  // between jobs; read between jobs (a job's times are complete when its call returns).
  void set_busy_timing(bool on) { timing_ = on; }
  std::chrono::steady_clock::duration busy_time(int thread) const { return busy_[static_cast<size_t>(thread)].total; }
  void reset_busy_time() {
    for (Busy& b : busy_) b.total = std::chrono::steady_clock::duration{0};
  }

 private:
  // How long a worker waits for the next job, and the caller for the workers, spinning.
  static constexpr std::chrono::microseconds kSpin{200};
  void worker(int index);
  void start(size_t n, const RangeFn& fn, bool balanced, size_t grain);
  // Runs the current job's share of thread `index`: its chunk, or (balanced_) its claims.
  void run_share(int index);
  // f(), its wall time added to busy_[index] when timing_ is on.
  template <class F>
  void timed(int index, const F& f) {
    if (!timing_) {
      f();
      return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    f();
    busy_[static_cast<size_t>(index)].total += std::chrono::steady_clock::now() - t0;
  }
  struct alignas(64) Busy {  // one cache line per thread: each writes only its own
    std::chrono::steady_clock::duration total{0};
  };
  std::vector<Busy> busy_;
  bool timing_ = false;
  // Thread t's unclaimed items [begin, end) of a balanced job, packed as begin | end << 32
  // so one compare-and-swap claims from either end; a cache line each.
  struct alignas(64) Unclaimed {
    std::atomic<uint64_t> range{0};
  };
  std::vector<Unclaimed> unclaimed_;
  bool balanced_ = false;
  size_t grain_ = 1;
  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable start_cv_, done_cv_;
  // Written before generation_ is advanced (release), read after it is seen (acquire).
  const RangeFn* job_ = nullptr;
  size_t n_ = 0;
  std::atomic<unsigned> generation_{0};
  std::atomic<int> pending_{0};
  int sleepers_ = 0;        // workers waiting on start_cv_ (guarded by mu_)
  bool caller_asleep_ = false;  // the caller waits on done_cv_ (guarded by mu_)
  std::atomic<bool> stop_{false};
};

// Inside a parallel_for whose threads hand work to each other: returns once counter >= value
// (acquire). Spins briefly, then yields, since with more threads than cores a spinning waiter
// would hold the core that the thread it waits for needs.
void wait_for_at_least(const std::atomic<int>& counter, int value);

// Chunk t of [0, n) split into `parts` contiguous pieces.
inline void chunk_range(size_t n, int parts, int t, size_t* begin, size_t* end) {
  *begin = n * static_cast<size_t>(t) / static_cast<size_t>(parts);
  *end = n * static_cast<size_t>(t + 1) / static_cast<size_t>(parts);
}

}  // namespace irtrack

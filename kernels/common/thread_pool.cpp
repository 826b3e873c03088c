// ThreadPool (see thread_pool.h).
#include "kernels/common/thread_pool.h"

#include <algorithm>

namespace irtrack {
namespace {

// A hint to the core that this is a spin-wait loop.
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

// Spins until done() or `limit` elapsed; returns done(). After the first kPauseOnly of it,
// every 64 pauses also yield the core: where the thread waited for shares this core (more
// threads than free cores: another process, or the VM's other CPU taken away), a pure spin
// holds the core that thread needs until the scheduler's time slice ends. With a free core
// each, a yield returns at once.
constexpr std::chrono::microseconds kPauseOnly{5};

template <class Done>
bool spin_until(const Done& done, std::chrono::microseconds limit) {
  const auto start = std::chrono::steady_clock::now(), end = start + limit;
  for (int i = 0;; ++i) {
    if (done()) return true;
    cpu_relax();
    if ((i & 63) == 63) {
      const auto now = std::chrono::steady_clock::now();
      if (now > end) return done();
      if (now - start > kPauseOnly) std::this_thread::yield();
    }
  }
}

}  // namespace

void wait_for_at_least(const std::atomic<int>& counter, int value) {
  constexpr int kSpins = 256;  // ~10 us of pause instructions here (4096 measured 159 us)
  for (int i = 0; counter.load(std::memory_order_acquire) < value; ++i) {
    if (i < kSpins) cpu_relax();
    else std::this_thread::yield();
  }
}

ThreadPool::ThreadPool(int threads)
    : busy_(static_cast<size_t>(std::max(threads, 1))), unclaimed_(static_cast<size_t>(std::max(threads, 1))) {
  for (int i = 1; i < threads; ++i) workers_.emplace_back(&ThreadPool::worker, this, i);
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_.store(true, std::memory_order_release);
  }
  start_cv_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadPool::worker(int index) {
  unsigned seen = 0;
  for (;;) {
    const auto has_job = [&] {
      return stop_.load(std::memory_order_acquire) || generation_.load(std::memory_order_acquire) != seen;
    };
    if (!spin_until(has_job, kSpin)) {
      std::unique_lock<std::mutex> lock(mu_);
      ++sleepers_;
      start_cv_.wait(lock, has_job);
      --sleepers_;
    }
    if (stop_.load(std::memory_order_acquire)) return;
    seen = generation_.load(std::memory_order_acquire);
    timed(index, [&] { run_share(index); });
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard<std::mutex> lock(mu_);
      if (caller_asleep_) done_cv_.notify_one();
    }
  }
}

namespace {

// A thread takes this fraction of what is left of its own chunk per piece: a slower thread's
// last piece in flight is what a faster one cannot take over. A quarter left 1.0-1.6 ms of the
// 2-thread hidden-256 + v11 detector's convolution time to imbalance (slower thread's busy time
// minus the mean, summed over layers) against 1.7-2.4 ms with a half and 4.2-5.8 ms with the
// even split (three runs each, throwaway per-call timers; `irtrack infer --threads 2 --profile`
// now reports this imbalance); an eighth was no better.
constexpr size_t kOwnShare = 4;

constexpr uint64_t pack_range(uint64_t begin, uint64_t end) { return begin | end << 32; }
constexpr size_t range_begin(uint64_t r) { return static_cast<size_t>(r & 0xffffffffu); }
constexpr size_t range_end(uint64_t r) { return static_cast<size_t>(r >> 32); }

}  // namespace

void ThreadPool::run_share(int index) {
  if (!balanced_) {
    size_t b, e;
    chunk_range(n_, threads(), index, &b, &e);
    if (b < e) (*job_)(b, e, index);
    return;
  }
  // Claims are compare-and-swaps on the packed range (relaxed: they only divide the items;
  // the items' results are published by pending_ and generation_ as in parallel_for).
  std::atomic<uint64_t>& own = unclaimed_[static_cast<size_t>(index)].range;
  for (uint64_t r = own.load(std::memory_order_relaxed);;) {
    const size_t b = range_begin(r), e = range_end(r);
    if (b >= e) break;
    const size_t take = std::min(e - b, std::max(grain_, (e - b) / kOwnShare));
    if (own.compare_exchange_weak(r, pack_range(b + take, e), std::memory_order_relaxed)) {
      (*job_)(b, b + take, index);
      r = own.load(std::memory_order_relaxed);
    }
  }
  for (;;) {
    // The chunk with the most left; from its end, so its owner keeps its front.
    int victim = -1;
    size_t most = 0;
    for (int t = 0; t < threads(); ++t) {
      const uint64_t r = unclaimed_[static_cast<size_t>(t)].range.load(std::memory_order_relaxed);
      if (range_end(r) > range_begin(r) && range_end(r) - range_begin(r) > most) {
        most = range_end(r) - range_begin(r);
        victim = t;
      }
    }
    if (victim < 0) return;
    std::atomic<uint64_t>& other = unclaimed_[static_cast<size_t>(victim)].range;
    uint64_t r = other.load(std::memory_order_relaxed);
    const size_t b = range_begin(r), e = range_end(r);
    if (b >= e) continue;
    const size_t take = std::min(e - b, grain_);
    if (other.compare_exchange_strong(r, pack_range(b, e - take), std::memory_order_relaxed))
      (*job_)(e - take, e, index);
  }
}

void ThreadPool::parallel_for(size_t n, RangeFn fn) { start(n, fn, false, 1); }

void ThreadPool::parallel_for_balanced(size_t n, size_t grain, RangeFn fn) {
  // Ranges are packed into 32 bits each; beyond that the even split.
  start(n, fn, n < (size_t{1} << 32), std::max<size_t>(grain, 1));
}

void ThreadPool::start(size_t n, const RangeFn& fn, bool balanced, size_t grain) {
  if (workers_.empty() || n < 2) {
    if (n > 0) timed(0, [&] { fn(0, n, 0); });
    return;
  }
  job_ = &fn;
  n_ = n;
  balanced_ = balanced;
  grain_ = grain;
  if (balanced)
    for (int t = 0; t < threads(); ++t) {
      size_t b, e;
      chunk_range(n, threads(), t, &b, &e);
      unclaimed_[static_cast<size_t>(t)].range.store(pack_range(b, e), std::memory_order_relaxed);
    }
  pending_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
  bool wake;
  {
    // Under the lock, so a worker between its last check and its wait cannot miss this.
    std::lock_guard<std::mutex> lock(mu_);
    generation_.fetch_add(1, std::memory_order_acq_rel);
    wake = sleepers_ > 0;
  }
  if (wake) start_cv_.notify_all();
  timed(0, [&] { run_share(0); });
  const auto all_done = [&] { return pending_.load(std::memory_order_acquire) == 0; };
  if (spin_until(all_done, kSpin)) return;
  std::unique_lock<std::mutex> lock(mu_);
  caller_asleep_ = true;
  done_cv_.wait(lock, all_done);
  caller_asleep_ = false;
}

}  // namespace irtrack

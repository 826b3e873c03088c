// ThreadPool (see thread_pool.h).
#include "kernels/common/thread_pool.h"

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

// Spins until done() or `limit` elapsed; returns done().
template <class Done>
bool spin_until(const Done& done, std::chrono::microseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  for (int i = 0;; ++i) {
    if (done()) return true;
    cpu_relax();
    if ((i & 63) == 63 && std::chrono::steady_clock::now() > end) return done();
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

ThreadPool::ThreadPool(int threads) {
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
    size_t b, e;
    chunk_range(n_, threads(), index, &b, &e);
    if (b < e) (*job_)(b, e, index);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard<std::mutex> lock(mu_);
      if (caller_asleep_) done_cv_.notify_one();
    }
  }
}

void ThreadPool::parallel_for(size_t n, RangeFn fn) {
  if (workers_.empty() || n < 2) {
    if (n > 0) fn(0, n, 0);
    return;
  }
  job_ = &fn;
  n_ = n;
  pending_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
  bool wake;
  {
    // Under the lock, so a worker between its last check and its wait cannot miss this.
    std::lock_guard<std::mutex> lock(mu_);
    generation_.fetch_add(1, std::memory_order_acq_rel);
    wake = sleepers_ > 0;
  }
  if (wake) start_cv_.notify_all();
  size_t b, e;
  chunk_range(n, threads(), 0, &b, &e);
  if (b < e) fn(b, e, 0);
  const auto all_done = [&] { return pending_.load(std::memory_order_acquire) == 0; };
  if (spin_until(all_done, kSpin)) return;
  std::unique_lock<std::mutex> lock(mu_);
  caller_asleep_ = true;
  done_cv_.wait(lock, all_done);
  caller_asleep_ = false;
}

}  // namespace irtrack

// ThreadPool: parallel_for's fixed chunks, and parallel_for_balanced running every item
// exactly once while a thread that finished early takes over a slow one's items.
#include "kernels/common/thread_pool.h"

#include <gtest/gtest.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

namespace irtrack {
namespace {

// Counts, per item, how often it ran, and which thread ran it last.
struct ItemLog {
  explicit ItemLog(size_t n) : runs(n), thread(n) {}
  std::vector<std::atomic<int>> runs;
  std::vector<std::atomic<int>> thread;
  void record(size_t b, size_t e, int t) {
    for (size_t i = b; i < e; ++i) {
      runs[i].fetch_add(1);
      thread[i].store(t);
    }
  }
};

TEST(ThreadPool, ParallelForGivesChunkTToThreadT) {
  ThreadPool pool(3);
  ItemLog log(10);
  pool.parallel_for(10, [&](size_t b, size_t e, int t) { log.record(b, e, t); });
  for (size_t i = 0; i < 10; ++i) {
    size_t b, e;
    const int t = i < 3 ? 0 : i < 6 ? 1 : 2;  // chunk_range(10, 3, t): [0,3) [3,6) [6,10)
    chunk_range(10, 3, t, &b, &e);
    ASSERT_TRUE(i >= b && i < e);
    EXPECT_EQ(log.runs[i].load(), 1) << i;
    EXPECT_EQ(log.thread[i].load(), t) << i;
  }
}

// More threads than cores (all of the pool's threads pinned to one CPU): the waits yield the
// core instead of holding it (thread_pool.cpp, spin_until), and every job still runs each item
// exactly once, the plain split still chunk t on thread t. bench/bench_thread_pool times it.
TEST(ThreadPool, AllThreadsOnOneCoreRunEveryJob) {
  cpu_set_t before, one;
  ASSERT_EQ(sched_getaffinity(0, sizeof before, &before), 0);
  CPU_ZERO(&one);
  CPU_SET(sched_getcpu(), &one);
  if (sched_setaffinity(0, sizeof one, &one) != 0) GTEST_SKIP() << "this process may not pin itself";
  {
    ThreadPool pool(3);  // its workers inherit the one-CPU affinity
    for (int job = 0; job < 300; ++job) {
      const size_t n = 2 + static_cast<size_t>(job % 17);  // n < 2 runs inline, on the caller
      ItemLog log(n);
      if (job % 2 == 0) {
        pool.parallel_for(n, [&](size_t b, size_t e, int t) { log.record(b, e, t); });
      } else {
        pool.parallel_for_balanced(n, 1, [&](size_t b, size_t e, int t) { log.record(b, e, t); });
      }
      for (size_t i = 0; i < n; ++i) {
        ASSERT_EQ(log.runs[i].load(), 1) << "job " << job << " item " << i;
        if (job % 2 != 0) continue;
        size_t b, e;
        chunk_range(n, 3, log.thread[i].load(), &b, &e);
        ASSERT_TRUE(i >= b && i < e) << "job " << job << " item " << i;
      }
    }
  }
  ASSERT_EQ(sched_setaffinity(0, sizeof before, &before), 0);
}

TEST(ThreadPool, BalancedRunsEveryItemOnceForAnySizeGrainAndThreads) {
  for (int threads : {1, 2, 3, 4})
    for (size_t n : {size_t{0}, size_t{1}, size_t{2}, size_t{7}, size_t{64}, size_t{1000}})
      for (size_t grain : {size_t{0}, size_t{1}, size_t{3}, size_t{50}}) {
        SCOPED_TRACE(::testing::Message() << threads << " threads, n " << n << ", grain " << grain);
        ThreadPool pool(threads);
        ItemLog log(n);
        std::atomic<int> bad_range{0};
        pool.parallel_for_balanced(n, grain, [&](size_t b, size_t e, int t) {
          if (b >= e || e > n || t < 0 || t >= threads) bad_range.fetch_add(1);
          log.record(b, e, t);
        });
        EXPECT_EQ(bad_range.load(), 0);
        for (size_t i = 0; i < n; ++i) ASSERT_EQ(log.runs[i].load(), 1) << "item " << i;
      }
}

TEST(ThreadPool, BalancedMovesItemsOfASlowThreadToAFastOne) {
  // Items take 1 ms on thread 0 and 3 ms on thread 1: thread 0 finishes its half first and
  // must take over part of thread 1's, from its end, while thread 1 goes on from its front —
  // so in each half the owner's items are a prefix and the other thread's a suffix (thread 1
  // claims again between thread 0's takes, so taking from the front would break this).
  ThreadPool pool(2);
  const size_t n = 40;
  ItemLog log(n);
  pool.parallel_for_balanced(n, 1, [&](size_t b, size_t e, int t) {
    std::this_thread::sleep_for(std::chrono::milliseconds((t == 1 ? 3 : 1) * static_cast<int>(e - b)));
    log.record(b, e, t);
  });
  for (size_t i = 0; i < n; ++i) ASSERT_EQ(log.runs[i].load(), 1) << i;
  for (int owner : {0, 1}) {
    const size_t b = owner * n / 2, e = b + n / 2;
    size_t i = b;
    while (i < e && log.thread[i].load() == owner) ++i;
    for (; i < e; ++i) EXPECT_NE(log.thread[i].load(), owner) << "item " << i << ": the owner's items are not a prefix";
  }
  int taken_over = 0;
  for (size_t i = n / 2; i < n; ++i) taken_over += log.thread[i].load() == 0;
  EXPECT_GE(taken_over, 3);
  // The pool is reusable after a balanced job, for either kind of job.
  ItemLog again(n);
  pool.parallel_for(n, [&](size_t b, size_t e, int t) { again.record(b, e, t); });
  for (size_t k = 0; k < n; ++k) EXPECT_EQ(again.thread[k].load(), k < n / 2 ? 0 : 1);
}

// Busy time: each thread's share of a job, timed only while timing is on. Item 0 (thread 0's
// chunk) sleeps 2 ms and item 1 (thread 1's) 30 ms, so each thread's time covers its own
// sleep and thread 0's stays below thread 1's; a job while timing is off adds nothing, and
// a reset clears both.
TEST(ThreadPool, BusyTimeIsEachThreadsShareWhileTimingIsOn) {
  using std::chrono::milliseconds;
  ThreadPool pool(2);
  const auto job = [&](size_t b, size_t e, int) {
    for (size_t i = b; i < e; ++i) std::this_thread::sleep_for(milliseconds(i == 0 ? 2 : 30));
  };
  pool.parallel_for(2, job);
  EXPECT_EQ(pool.busy_time(0).count(), 0);
  EXPECT_EQ(pool.busy_time(1).count(), 0);
  pool.set_busy_timing(true);
  pool.parallel_for(2, job);
  EXPECT_GE(pool.busy_time(0), milliseconds(2));
  EXPECT_GE(pool.busy_time(1), milliseconds(30));
  EXPECT_LT(pool.busy_time(0), pool.busy_time(1));
  const auto after_one = pool.busy_time(1);
  pool.parallel_for_balanced(2, 1, job);  // adds to the totals
  EXPECT_GE(pool.busy_time(0) + pool.busy_time(1), after_one + milliseconds(32));
  pool.parallel_for(1, job);  // one item: run by the caller, thread 0
  EXPECT_GE(pool.busy_time(0), milliseconds(4));
  pool.reset_busy_time();
  EXPECT_EQ(pool.busy_time(0).count(), 0);
  EXPECT_EQ(pool.busy_time(1).count(), 0);
  pool.set_busy_timing(false);
  pool.parallel_for(2, job);
  EXPECT_EQ(pool.busy_time(1).count(), 0);
}

}  // namespace
}  // namespace irtrack

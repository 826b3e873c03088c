// A video's flow allocates nothing once the stream is set up: every operator new in this test
// binary (plain and aligned) is counted, and compute_next on a stream of frames, after its
// first frames, must not call it — at 1 and 2 threads, while the 2-thread column parts'
// boundary moves to either end of its range, and after the box split changes. After
// reserve(), not even the stream's first frames allocate, and the flows keep their bits.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

#include "kernels/common/thread_pool.h"
#include "kernels/flow/farneback.h"

namespace {
std::atomic<long> g_allocations{0};

void* counted_alloc(std::size_t n, std::size_t align) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  n = n ? n : 1;
  void* p = align > alignof(std::max_align_t) ? std::aligned_alloc(align, (n + align - 1) / align * align)
                                              : std::malloc(n);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return counted_alloc(n, 0); }
void* operator new[](std::size_t n) { return counted_alloc(n, 0); }
void* operator new(std::size_t n, std::align_val_t a) { return counted_alloc(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_alloc(n, static_cast<std::size_t>(a)); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace irtrack {
namespace {

std::vector<uint8_t> texture(int w, int h, double dx, double dy) {
  std::vector<uint8_t> img(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double X = x - dx, Y = y - dy;
      const double v = 128 + 40 * std::sin(0.21 * X + 0.13 * Y) + 30 * std::cos(0.11 * X - 0.27 * Y);
      img[static_cast<size_t>(y) * w + x] = static_cast<uint8_t>(std::lrint(v));
    }
  return img;
}

// (Plain tests, not TEST_P: GCC 12 misreads the replaced new/delete pair inside gtest's
// parameter registry as mismatched.)
void expect_stream_allocates_nothing(int threads, FarnebackFlow::BoxSplit split) {
  const int w = 320, h = 96;  // at 2 threads the two widest levels (320, 160) split into column parts
  std::vector<std::vector<uint8_t>> frames;
  for (int t = 0; t < 8; ++t) frames.push_back(texture(w, h, 0.7 * t, -0.4 * t));
  std::vector<float> u(static_cast<size_t>(w) * h), v(u.size());
  ThreadPool pool(threads);
  FarnebackFlow flow;
  flow.set_thread_pool(&pool);
  flow.set_box_split(split);
  const FarnebackParams p;
  const auto next = [&](int t) {
    return flow.compute_next({frames[static_cast<size_t>(t)].data(), w, h, w}, p, {u.data(), w, h, w},
                             {v.data(), w, h, w});
  };
  ASSERT_TRUE(flow.push_frame({frames[0].data(), w, h, w}, p).ok());
  ASSERT_TRUE(next(1).ok());  // the stream's first flow sets its buffers up
  const long before = g_allocations.load();
  // The boundary of two column parts at the even split, then at both ends of its range (the
  // parts' widest), as the balancing may move it during a video.
  const int shifts[] = {0, w, -w, 0, w, -w};
  for (int t = 2; t < 8; ++t) {
    flow.set_split_shift(shifts[t - 2]);
    const Status st = next(t);
    ASSERT_TRUE(st.ok()) << st.message();
  }
  EXPECT_EQ(g_allocations.load() - before, 0) << "operator new calls in compute_next after the first flow";
  EXPECT_GT(before, 0);  // the counter does count (setting up allocated)
}

// reserve() before a stream: its first frame and flows allocate nothing (every split the
// chooser tries at 2 threads included), and give the bits of a flow without reserve().
void expect_reserved_stream_allocates_nothing(int threads) {
  const int w = 320, h = 96;
  std::vector<std::vector<uint8_t>> frames;
  for (int t = 0; t < 8; ++t) frames.push_back(texture(w, h, 0.7 * t, -0.4 * t));
  std::vector<float> u(static_cast<size_t>(w) * h), v(u.size()), u0(u.size()), v0(u.size());
  ThreadPool pool(threads);
  FarnebackFlow flow, plain;
  flow.set_thread_pool(&pool);
  plain.set_thread_pool(&pool);
  const FarnebackParams p;
  ASSERT_TRUE(flow.reserve(w, h, p).ok());
  EXPECT_FALSE(flow.compute_next({frames[0].data(), w, h, w}, p, {u.data(), w, h, w}, {v.data(), w, h, w}).ok())
      << "reserve() starts no stream";
  ASSERT_TRUE(plain.push_frame({frames[0].data(), w, h, w}, p).ok());
  const long before = g_allocations.load();
  ASSERT_TRUE(flow.push_frame({frames[0].data(), w, h, w}, p).ok());
  long during = 0;
  for (int t = 1; t < 8; ++t) {
    const long at = g_allocations.load();
    ASSERT_TRUE(flow.compute_next({frames[static_cast<size_t>(t)].data(), w, h, w}, p, {u.data(), w, h, w},
                                  {v.data(), w, h, w}).ok());
    during += g_allocations.load() - at;
    ASSERT_TRUE(plain.compute_next({frames[static_cast<size_t>(t)].data(), w, h, w}, p, {u0.data(), w, h, w},
                                   {v0.data(), w, h, w}).ok());
    ASSERT_EQ(0, std::memcmp(u.data(), u0.data(), u.size() * sizeof(float))) << "u, frame " << t;
    ASSERT_EQ(0, std::memcmp(v.data(), v0.data(), v.size() * sizeof(float))) << "v, frame " << t;
  }
  EXPECT_EQ(during, 0) << "operator new calls in compute_next after reserve()";
  EXPECT_GT(g_allocations.load() - before, 0) << "the plain flow's first frames allocate (the counter counts)";
  EXPECT_FALSE(flow.reserve(15, 64, p).ok());
}

TEST(FarnebackAllocations, OneThreadStreamAllocatesNothingAfterReserve) { expect_reserved_stream_allocates_nothing(1); }
TEST(FarnebackAllocations, TwoThreadStreamAllocatesNothingAfterReserve) { expect_reserved_stream_allocates_nothing(2); }

TEST(FarnebackAllocations, OneThreadStreamAllocatesNothing) {
  expect_stream_allocates_nothing(1, FarnebackFlow::BoxSplit::kAuto);
}
TEST(FarnebackAllocations, TwoThreadColumnPartsAllocateNothingWhileTheirBoundaryMoves) {
  expect_stream_allocates_nothing(2, FarnebackFlow::BoxSplit::kColumns);
}
TEST(FarnebackAllocations, TwoThreadPipelineAllocatesNothing) {
  expect_stream_allocates_nothing(2, FarnebackFlow::BoxSplit::kPipeline);
}
TEST(FarnebackAllocations, TwoThreadSweepsAllocateNothing) {
  expect_stream_allocates_nothing(2, FarnebackFlow::BoxSplit::kSweeps);
}
TEST(FarnebackAllocations, TwoThreadsChoosingTheSplitAllocateNothing) {
  // The default: each level's first frames try every split (the chooser in solve_levels).
  expect_stream_allocates_nothing(2, FarnebackFlow::BoxSplit::kAuto);
}

}  // namespace
}  // namespace irtrack

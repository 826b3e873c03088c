// Session::run allocates nothing, with either kernel set: every operator new in this test
// binary is counted, and a run of a whole detector (AFPN-P2345-C3k2: Conv, Resize, Softmax, MatMul, Concat, Split, Slice,
// Transpose, MaxPool, ...) at 2 threads, after a first run, must not call it once.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "engine/formats/npy.h"
#include "engine/runtime/session.h"
#include "tools/converter/convert_pipeline.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace irtrack {
namespace {

// (Plain tests, not TEST_P: GCC 12 misreads the replaced new/delete pair inside gtest's
// parameter registry as mismatched.)
void expect_run_allocates_nothing(KernelSet kernels) {
  const std::string dir = std::string(IRTRACK_SOURCE_DIR) + "/tests/fixtures/models/yolo11t-afpn-v11-h32";
  Graph g;
  ASSERT_TRUE(convert_onnx_file(dir + "/model.onnx", &g, nullptr).ok());
  NpyArray x;
  ASSERT_TRUE(read_npy(dir + "/input.npy", &x).ok());
  Session s;
  SessionOptions o;
  o.threads = 2;
  o.kernels = kernels;  // fast: SIMD convolution, Winograd, softmax, pooling too
  ASSERT_TRUE(s.load_graph(std::move(g), o).ok());
  ASSERT_TRUE(s.set_input(0, DType::kFloat32, x.shape, x.data.data()).ok());
  ASSERT_TRUE(s.run().ok());
  const long before = g_allocations.load();
  const Status st = s.run();
  const long during = g_allocations.load() - before;
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(during, 0) << "operator new calls inside run()";
  EXPECT_GT(before, 0);  // the counter does count (loading allocated)
}

TEST(Session, RunAllocatesNothingWithReferenceKernels) { expect_run_allocates_nothing(KernelSet::kReference); }
TEST(Session, RunAllocatesNothingWithFastKernels) { expect_run_allocates_nothing(KernelSet::kFast); }

}  // namespace
}  // namespace irtrack

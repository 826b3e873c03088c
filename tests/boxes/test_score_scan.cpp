// score_scan: every ISA's variant equals the scalar reference exactly, on the shape policy
// of DESIGN.md (sizes around the vector width, odd counts, strides, unaligned starts, NaNs).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "kernels/boxes/score_scan.h"

namespace irtrack {
namespace {

struct Hits {
  std::vector<uint32_t> index;
  std::vector<float> best;
  std::vector<int32_t> cls;
  size_t count = 0;
};

Hits run(const ScoreScanTable& t, const float* s, size_t nc, size_t n, size_t stride, float thr,
         size_t capacity) {
  Hits h;
  // Guard entries after the capacity must stay untouched.
  h.index.assign(capacity + 4, 0xDEADBEEFu);
  h.best.assign(capacity + 4, -7.0f);
  h.cls.assign(capacity + 4, -7);
  h.count = t.scan(s, nc, n, stride, thr, h.index.data(), h.best.data(), h.cls.data(), capacity);
  return h;
}

TEST(ScoreScan, EveryIsaMatchesTheReferenceExactly) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const size_t sizes[] = {1, 3, 7, 8, 9, 15, 16, 17, 31, 32, 33, 50, 64, 66, 1000, 27200};
  for (Isa isa : available_isas()) {
    const ScoreScanTable& fast = score_scan_for(isa);
    for (size_t n : sizes)
      for (size_t nc : {1u, 2u, 3u})
        for (size_t pad : {0u, 5u})
          for (size_t offset : {0u, 1u}) {
            const size_t stride = n + pad;
            std::vector<float> buf(offset + nc * stride);
            for (float& v : buf) v = u(rng) < 0.9f ? 0.1f * u(rng) : u(rng);
            if (n > 5) buf[offset + 3] = NAN;             // NaN in class 0
            if (nc > 1 && n > 4) buf[offset + stride + 4] = NAN;  // NaN in class 1
            const float* s = buf.data() + offset;
            for (size_t cap : {n, n / 3}) {
              const Hits ref = run(score_scan_reference(), s, nc, n, stride, 0.2f, cap);
              const Hits got = run(fast, s, nc, n, stride, 0.2f, cap);
              ASSERT_EQ(got.count, ref.count) << isa_name(isa) << " n=" << n << " nc=" << nc;
              for (size_t i = 0; i < cap + 4; ++i) {
                ASSERT_EQ(got.index[i], ref.index[i]) << isa_name(isa) << " n=" << n;
                ASSERT_EQ(got.cls[i], ref.cls[i]);
                ASSERT_TRUE(got.best[i] == ref.best[i]) << isa_name(isa) << " i=" << i;
              }
            }
          }
  }
}

TEST(ScoreScan, ReferenceFindsExactlyTheAnchorsAboveThreshold) {
  const float s[] = {0.1f, 0.2f, 0.21f, 0.9f, 0.0f, 0.2000001f};
  uint32_t idx[6];
  float best[6];
  int32_t cls[6];
  const size_t n = score_scan_reference().scan(s, 1, 6, 6, 0.2f, idx, best, cls, 6);
  ASSERT_EQ(n, 3u);
  EXPECT_EQ(idx[0], 2u);
  EXPECT_EQ(idx[1], 3u);
  EXPECT_EQ(idx[2], 5u);
  EXPECT_EQ(best[1], 0.9f);
}

}  // namespace
}  // namespace irtrack

// Frame-dynamics row kernels: every ISA's variant equals the scalar reference bit for bit,
// and the reference equals a plain per-pixel formula, on DESIGN.md's shape policy (sizes
// around every vector width, odd sizes, unaligned pointers, guard bytes after outputs).
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "kernels/framediff/dynamics_rows.h"

namespace irtrack {
namespace {

// Around 16 (SSE bytes / AVX-512 floats), 32, 64 (AVX-512 bytes), 3N+2, and a real row.
const size_t kSizes[] = {1, 2, 3, 7, 8, 9, 15, 16, 17, 31, 32, 33, 63, 64, 65, 50, 98, 194, 640, 641};
constexpr size_t kGuard = 8;
constexpr size_t kOffset = 3;  // misaligns every pointer

std::vector<uint8_t> random_bytes(std::mt19937* rng, size_t n) {
  std::vector<uint8_t> v(n);
  for (auto& b : v) b = static_cast<uint8_t>((*rng)());
  // Extremes matter for |a - b| and for the channel sum.
  if (n > 2) { v[0] = 0; v[1] = 255; }
  return v;
}

bool bits_equal(const float* a, const float* b, size_t n) { return std::memcmp(a, b, n * sizeof(float)) == 0; }

TEST(DynamicsRows, GrayFromBgrMatchesTheFormulaOnEveryIsa) {
  std::mt19937 rng(1);
  for (size_t n : kSizes) {
    auto bgr = random_bytes(&rng, 3 * n + kOffset);
    std::vector<uint8_t> want(n);
    for (size_t i = 0; i < n; ++i) {
      const uint8_t* p = bgr.data() + kOffset + 3 * i;
      want[i] = static_cast<uint8_t>((static_cast<double>(p[0]) + p[1] + p[2]) / 3.0);  // np.mean then astype
    }
    for (Isa isa : available_isas()) {
      std::vector<uint8_t> out(n + kOffset + kGuard, 0xA5);
      dynamics_rows_for(isa).gray_from_bgr8(bgr.data() + kOffset, out.data() + kOffset, n);
      ASSERT_EQ(0, std::memcmp(out.data() + kOffset, want.data(), n)) << isa_name(isa) << " n=" << n;
      for (size_t g = 0; g < kGuard; ++g) ASSERT_EQ(out[kOffset + n + g], 0xA5) << "guard overwritten";
    }
  }
}

TEST(DynamicsRows, Gray16WindowMatchesTheFormulaOnEveryIsa) {
  std::mt19937 rng(2);
  for (size_t n : kSizes) {
    std::vector<uint16_t> src(n + 1);
    for (auto& v : src) v = static_cast<uint16_t>(rng());
    src[1] = 0;
    if (n > 1) src[2] = 65535;
    for (auto window : {std::pair<uint16_t, uint16_t>{0, 65535}, {1000, 5000}, {30000, 30255}}) {
      const float scale = 255.0f / static_cast<float>(window.second - window.first);
      std::vector<uint8_t> want(n);
      for (size_t i = 0; i < n; ++i) {
        float f = (static_cast<float>(src[i + 1]) - static_cast<float>(window.first)) * scale;
        want[i] = static_cast<uint8_t>(f <= 0 ? 0 : (f >= 255 ? 255 : static_cast<int>(f)));
      }
      for (Isa isa : available_isas()) {
        std::vector<uint8_t> out(n + kGuard, 0xA5);
        dynamics_rows_for(isa).gray_from_u16(src.data() + 1, out.data(), n, window.first, scale);
        ASSERT_EQ(0, std::memcmp(out.data(), want.data(), n)) << isa_name(isa) << " n=" << n;
        ASSERT_EQ(out[n], 0xA5);
      }
    }
  }
}

TEST(DynamicsRows, AbsDiffMatchesTheFormulaOnEveryIsa) {
  std::mt19937 rng(3);
  for (size_t n : kSizes) {
    auto a = random_bytes(&rng, n + kOffset), b = random_bytes(&rng, n + 1), c = random_bytes(&rng, n);
    std::vector<uint8_t> w1(n), w2(n);
    for (size_t i = 0; i < n; ++i) {
      w1[i] = static_cast<uint8_t>(std::abs(int(a[kOffset + i]) - int(b[1 + i])));
      w2[i] = static_cast<uint8_t>(std::abs(int(a[kOffset + i]) - int(c[i])));
    }
    for (Isa isa : available_isas()) {
      std::vector<uint8_t> d1(n + kGuard, 0xA5), d2(n + kOffset + kGuard, 0xA5);
      dynamics_rows_for(isa).abs_diff2(a.data() + kOffset, b.data() + 1, c.data(), d1.data(),
                                       d2.data() + kOffset, n);
      ASSERT_EQ(0, std::memcmp(d1.data(), w1.data(), n)) << isa_name(isa) << " n=" << n;
      ASSERT_EQ(0, std::memcmp(d2.data() + kOffset, w2.data(), n)) << isa_name(isa);
      ASSERT_EQ(d1[n], 0xA5);
      ASSERT_EQ(d2[kOffset + n], 0xA5);
    }
  }
}

TEST(DynamicsRows, NormalizationIsBitIdenticalOnEveryIsa) {
  std::mt19937 rng(4);
  const float means[3] = {0.0f, 0.485f * 255, 12.5f}, stds[3] = {255.0f, 0.229f * 255, 3.0f};
  for (size_t n : kSizes) {
    auto cur = random_bytes(&rng, n + kOffset), p1 = random_bytes(&rng, n), p2 = random_bytes(&rng, n);
    for (int k = 0; k < 3; ++k) {
      std::vector<float> want(n);
      for (size_t i = 0; i < n; ++i) want[i] = (static_cast<float>(cur[kOffset + i]) - means[k]) / stds[k];
      for (Isa isa : available_isas()) {
        std::vector<float> out(n + kGuard, -1.0f);
        dynamics_rows_for(isa).normalize_u8(cur.data() + kOffset, out.data(), n, means[k], stds[k]);
        ASSERT_TRUE(bits_equal(out.data(), want.data(), n)) << isa_name(isa) << " n=" << n;
        ASSERT_EQ(out[n], -1.0f);
      }
    }
    // The fused FD row: three planes in one pass.
    std::vector<float> want[3];
    for (int k = 0; k < 3; ++k) want[k].resize(n);
    for (size_t i = 0; i < n; ++i) {
      const int g = cur[kOffset + i];
      want[0][i] = (static_cast<float>(g) - means[0]) / stds[0];
      want[1][i] = (static_cast<float>(std::abs(g - p1[i])) - means[1]) / stds[1];
      want[2][i] = (static_cast<float>(std::abs(g - p2[i])) - means[2]) / stds[2];
    }
    for (Isa isa : available_isas()) {
      std::vector<float> o[3];
      for (auto& v : o) v.assign(n + 1 + kGuard, -1.0f);
      float* const out[3] = {o[0].data(), o[1].data() + 1, o[2].data()};
      dynamics_rows_for(isa).fd_normalize3(cur.data() + kOffset, p1.data(), p2.data(), out, n, means, stds);
      for (int k = 0; k < 3; ++k) {
        ASSERT_TRUE(bits_equal(out[k], want[k].data(), n)) << isa_name(isa) << " n=" << n << " plane " << k;
        ASSERT_EQ(out[k][n], -1.0f);
      }
    }
  }
}

}  // namespace
}  // namespace irtrack

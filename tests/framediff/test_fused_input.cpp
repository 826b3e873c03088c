// Fused detector input: bit-identical across ISAs and to a plain per-pixel formula, with
// and without letterboxing; channel order; bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "kernels/framediff/fused_input.h"

namespace irtrack {
namespace {

struct Gray {
  std::vector<uint8_t> px;
  int w, h, stride;
  uint8_t at(int x, int y) const { return px[static_cast<size_t>(y * stride + x)]; }
  ConstPlane8 view() const { return {px.data(), w, h, stride}; }
};

Gray random_gray(std::mt19937* rng, int w, int h, int pad) {
  Gray g{std::vector<uint8_t>(static_cast<size_t>((w + pad) * h)), w, h, w + pad};
  for (auto& v : g.px) v = static_cast<uint8_t>((*rng)());
  return g;
}

// The per-pixel letterbox formula of fused_input.h, written out independently.
uint8_t bilinear(const std::vector<int>& src, int sw, int sh, int dw, int dh, int x, int y) {
  auto taps = [](int d, int s, int dn, int* i0, int* wgt) {
    float f = static_cast<float>((d + 0.5) * (static_cast<double>(s) / dn) - 0.5);
    int i = static_cast<int>(std::floor(f));
    f -= static_cast<float>(i);
    if (i < 0) { i = 0; f = 0; }
    if (i >= s - 1) { i = s - 1; f = 0; }
    *i0 = i;
    *wgt = static_cast<int>(std::lrint(f * 2048));
  };
  int x0, wx, y0, wy;
  taps(x, sw, dw, &x0, &wx);
  taps(y, sh, dh, &y0, &wy);
  const int x1 = std::min(x0 + 1, sw - 1), y1 = std::min(y0 + 1, sh - 1);
  auto s = [&](int xx, int yy) { return static_cast<int64_t>(src[static_cast<size_t>(yy * sw + xx)]); };
  const int64_t v = s(x0, y0) * (2048 - wx) * (2048 - wy) + s(x1, y0) * wx * (2048 - wy) +
                    s(x0, y1) * (2048 - wx) * wy + s(x1, y1) * wx * wy;
  return static_cast<uint8_t>((v + (1 << 21)) >> 22);
}

// Expected tensor for source planes given as full frames (already formed FD planes).
std::vector<float> expected(const std::vector<int> planes[3], int fw, int fh, const InputLayout& L) {
  Letterbox lb;
  make_letterbox(fw, fh, L.width, L.height, &lb);
  const bool same = fw == L.width && fh == L.height;
  std::vector<float> t(static_cast<size_t>(3 * L.width * L.height));
  for (int c = 0; c < 3; ++c) {
    const int s = L.source_of_channel[c];
    for (int y = 0; y < L.height; ++y)
      for (int x = 0; x < L.width; ++x) {
        int v = L.pad_value;
        const int sx = x - lb.pad_left, sy = y - lb.pad_top;
        if (same) v = planes[s][static_cast<size_t>(y * fw + x)];
        else if (sx >= 0 && sx < lb.scaled_w && sy >= 0 && sy < lb.scaled_h)
          v = bilinear(planes[s], fw, fh, lb.scaled_w, lb.scaled_h, sx, sy);
        t[static_cast<size_t>((c * L.height + y) * L.width + x)] = (static_cast<float>(v) - L.mean[s]) / L.std[s];
      }
  }
  return t;
}

void check_case(int fw, int fh, int iw, int ih, uint32_t seed) {
  std::mt19937 rng(seed);
  const Gray cur = random_gray(&rng, fw, fh, 3), prev = random_gray(&rng, fw, fh, 0),
             prev2 = random_gray(&rng, fw, fh, 1);
  InputLayout L;
  L.width = iw;
  L.height = ih;
  L.source_of_channel[0] = 2;  // ultralytics' BGR->RGB flip of an FD image
  L.source_of_channel[1] = 1;
  L.source_of_channel[2] = 0;
  L.mean[1] = 3.0f;
  L.std[2] = 17.0f;
  std::vector<int> fd[3];
  for (auto& p : fd) p.resize(static_cast<size_t>(fw * fh));
  for (int y = 0; y < fh; ++y)
    for (int x = 0; x < fw; ++x) {
      const int g = cur.at(x, y);
      fd[0][static_cast<size_t>(y * fw + x)] = g;
      fd[1][static_cast<size_t>(y * fw + x)] = std::abs(g - prev.at(x, y));
      fd[2][static_cast<size_t>(y * fw + x)] = std::abs(g - prev2.at(x, y));
    }
  const std::vector<float> want = expected(fd, fw, fh, L);
  for (Isa isa : available_isas()) {
    FusedInputBuilder b;
    b.set_rows(&dynamics_rows_for(isa));
    std::vector<float> got(want.size() + 4, -7.0f);
    ASSERT_TRUE(b.build_fd(cur.view(), prev.view(), prev2.view(), L, got.data()).ok());
    ASSERT_EQ(0, std::memcmp(got.data(), want.data(), want.size() * sizeof(float)))
        << isa_name(isa) << " " << fw << "x" << fh << " -> " << iw << "x" << ih;
    ASSERT_EQ(got[want.size()], -7.0f);
    // The same planes given explicitly (build) give the same tensor.
    std::vector<uint8_t> p1(fd[1].begin(), fd[1].end()), p2(fd[2].begin(), fd[2].end());
    const ConstPlane8 planes[3] = {cur.view(), {p1.data(), fw, fh, fw}, {p2.data(), fw, fh, fw}};
    std::vector<float> got2(want.size());
    ASSERT_TRUE(b.build(planes, L, got2.data()).ok());
    ASSERT_EQ(0, std::memcmp(got2.data(), want.data(), want.size() * sizeof(float))) << isa_name(isa);
  }
}

TEST(FusedInput, SameSizeIsBitIdenticalToTheFormula) {
  check_case(640, 8, 640, 8, 1);
  check_case(33, 5, 33, 5, 2);
  check_case(1, 1, 1, 1, 3);
}

TEST(FusedInput, LetterboxIsBitIdenticalToTheFormula) {
  check_case(640, 512, 64, 64, 4);    // downscale, pad top/bottom
  check_case(512, 512, 64, 48, 5);    // pad left/right
  check_case(37, 23, 80, 64, 6);      // upscale, odd sizes
  check_case(19, 40, 32, 32, 7);
}

TEST(FusedInput, BadInputIsAClearError) {
  std::vector<uint8_t> a(64), b(72);
  const ConstPlane8 pa{a.data(), 8, 8, 8}, pb{b.data(), 8, 9, 8};
  std::vector<float> t(3 * 64);
  InputLayout L;
  L.width = 8;
  L.height = 8;
  FusedInputBuilder f;
  Status st = f.build_fd(pa, pb, pa, L, t.data());
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("sizes differ"), std::string::npos);
  EXPECT_FALSE(f.build_fd(pa, pa, pa, L, nullptr).ok());
  L.source_of_channel[1] = 0;
  st = f.build_fd(pa, pa, pa, L, t.data());
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("permutation"), std::string::npos);
  L.source_of_channel[1] = 1;
  L.std[0] = 0;
  EXPECT_FALSE(f.build_fd(pa, pa, pa, L, t.data()).ok());
}

}  // namespace
}  // namespace irtrack

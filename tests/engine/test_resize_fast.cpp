// Fast resize against resize2d_reference, bit for bit, on every ISA this machine runs:
// bilinear and nearest, every coordinate transform, the AFPN's x2 / x4 / x8 upsampling,
// uneven up- and downscaling, widths around the vector width, 1-pixel planes, NaN and inf
// inputs, uneven plane splits, guard values after the output.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "kernels/common/isa.h"
#include "kernels/resize/resize_fast.h"

namespace irtrack {
namespace {

TEST(ResizeFast, BitIdenticalToTheReference) {
  int tested = 0;
  struct Size { int64_t ih, iw, oh, ow; };
  const Size sizes[] = {{4, 5, 8, 10},  {3, 7, 12, 28}, {2, 3, 16, 24}, {6, 9, 6, 9},  {5, 17, 10, 34},
                        {1, 1, 4, 4},   {1, 6, 1, 12},  {8, 13, 5, 20}, {9, 40, 4, 15}, {4, 33, 32, 264}};
  const ResizeCoord coords[] = {ResizeCoord::kHalfPixel, ResizeCoord::kPytorchHalfPixel, ResizeCoord::kAlignCorners,
                                ResizeCoord::kAsymmetric, ResizeCoord::kTfHalfPixelForNearest};
  for (Isa isa : available_isas()) {
    const ResizeFastTable* t = resize_fast_table(isa);
    if (!t) continue;
    ++tested;
    uint32_t seed = 1;
    for (const Size& z : sizes)
      for (bool linear : {true, false})
        for (ResizeCoord coord : coords) {
          SCOPED_TRACE(::testing::Message() << t->isa << " " << z.ih << "x" << z.iw << " -> " << z.oh << "x" << z.ow
                                            << (linear ? " linear" : " nearest") << " coord " << static_cast<int>(coord));
          const float sh = static_cast<float>(z.oh) / static_cast<float>(z.ih);
          const float sw = static_cast<float>(z.ow) / static_cast<float>(z.iw);
          const ResizeAxisTaps th = resize_axis_taps(linear, coord, ResizeNearest::kRoundPreferFloor, z.ih, z.oh, sh);
          const ResizeAxisTaps tw = resize_axis_taps(linear, coord, ResizeNearest::kFloor, z.iw, z.ow, sw);
          const int64_t planes = 3;
          std::mt19937 rng(seed++);
          std::uniform_real_distribution<float> u(-4.0f, 4.0f);
          std::vector<float> x(static_cast<size_t>(planes * z.ih * z.iw));
          for (float& v : x) v = u(rng);
          if (x.size() > 4) {
            x[1] = std::numeric_limits<float>::quiet_NaN();
            x[x.size() - 2] = std::numeric_limits<float>::infinity();
          }
          const size_t n_out = static_cast<size_t>(planes * z.oh * z.ow);
          std::vector<float> want(n_out), got(n_out + 16, 777.0f);
          resize2d_reference(linear, th, tw, x.data(), z.ih, z.iw, want.data(), 0, planes);
          std::vector<float> scratch(static_cast<size_t>(resize_fast_scratch_floats(z.ow)), -1.0f);
          t->resize2d(linear, th, tw, x.data(), z.ih, z.iw, got.data(), 0, 1, scratch.data());
          t->resize2d(linear, th, tw, x.data(), z.ih, z.iw, got.data(), 1, planes, scratch.data());
          ASSERT_EQ(0, std::memcmp(got.data(), want.data(), n_out * sizeof(float)));
          for (size_t i = n_out; i < got.size(); ++i) ASSERT_EQ(777.0f, got[i]);
        }
  }
  EXPECT_GT(tested, 0) << "no SIMD ISA available";
}

}  // namespace
}  // namespace irtrack

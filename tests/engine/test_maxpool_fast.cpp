// Fast max pooling against maxpool2d_reference, bit for bit (NaN payloads included), on every
// ISA this machine runs: SPPF's 5x5 / pad 2, 3x3, 2x2 without padding, dilation 2, widths
// around the vector width, NaN and -inf inputs, NaN at a border, +0 and -0 ties, uneven plane
// splits, planes that take the padded copy and (tall ones) the path without it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "kernels/common/isa.h"
#include "kernels/pool/maxpool_fast.h"

namespace irtrack {
namespace {

TEST(MaxPoolFast, BitIdenticalToTheReference) {
  int tested = 0;
  for (Isa isa : available_isas()) {
    const MaxPoolFastTable* t = maxpool_fast_table(isa);
    if (!t) continue;
    ++tested;
    for (int64_t ih : {6, 300})  // 300 rows: no padded copy
    for (int64_t iw : {1, 3, 7, 8, 9, 16, 17, 20, 35})
      for (int k : {5, 3, 2}) {
        const int64_t pad = k == 2 ? 0 : k / 2, dil = (iw % 2 == 1 && k == 3) ? 2 : 1;
        Pool2dShape s{2, 3, ih, iw, 0, 0, k, k, 1, 1, pad, pad, dil, dil};
        s.oh = s.ih + 2 * pad - dil * (k - 1);
        s.ow = s.iw + 2 * pad - dil * (k - 1);
        if (s.oh < 1 || s.ow < 1) continue;
        SCOPED_TRACE(::testing::Message() << t->isa << " ih=" << ih << " iw=" << iw << " k=" << k << " dil=" << dil);
        const size_t n_in = static_cast<size_t>(s.n * s.c * s.ih * s.iw), n_out = static_cast<size_t>(s.n * s.c * s.oh * s.ow);
        std::mt19937 rng(static_cast<uint32_t>(ih * 1000 + iw * 10 + k));
        std::uniform_real_distribution<float> u(-5.0f, 5.0f);
        std::vector<float> x(n_in);
        for (float& v : x) v = u(rng);
        x[n_in / 3] = std::numeric_limits<float>::quiet_NaN();
        x[n_in / 2] = -std::numeric_limits<float>::infinity();
        uint32_t payload = 0x7fc01234u;  // a second NaN with another payload: the first met must win
        std::memcpy(&x[n_in / 3 + 1], &payload, 4);
        // Border pixels: a NaN in the first column, and zeros of both signs side by side (the
        // first met of two equal values must stay).
        x[static_cast<size_t>(2 * s.iw)] = std::numeric_limits<float>::quiet_NaN();
        for (size_t i = n_in - static_cast<size_t>(2 * s.iw); i < n_in; ++i) x[i] = i % 2 ? -0.0f : 0.0f;
        std::vector<float> want(n_out), got(n_out);
        maxpool2d_reference(s, x.data(), want.data(), 0, s.n * s.c);
        t->maxpool(s, x.data(), got.data(), 0, 2);
        t->maxpool(s, x.data(), got.data(), 2, s.n * s.c);
        ASSERT_EQ(0, std::memcmp(got.data(), want.data(), n_out * 4));
      }
  }
  EXPECT_GT(tested, 0);
}

}  // namespace
}  // namespace irtrack

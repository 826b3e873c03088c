// Test helper: seeded uniform random float vectors.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace irtrack::testing_data {

inline std::vector<float> random_vec(size_t n, uint32_t seed, float scale = 1.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(-scale, scale);
  std::vector<float> v(n);
  for (float& x : v) x = d(rng);
  return v;
}

}  // namespace irtrack::testing_data

// Row kernels of the frame-dynamics family (gray conversion, frame difference, input
// normalisation). Each entry processes one row of `n` pixels; frame-level loops, strides and
// sequence rules live in frame_dynamics.h. All entries are exact: integer arithmetic, or
// float operations in the same order in every variant (IEEE-exact division included), so
// every ISA gives the same bits as the scalar reference.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "kernels/common/isa.h"

namespace irtrack {

struct DynamicsRowTable {
  // gray = floor((b + g + r) / 3): the mean of the three channels truncated, as
  // np.mean(img, axis=2).astype(uint8) gives. `bgr` holds 3n bytes.
  void (*gray_from_bgr8)(const uint8_t* bgr, uint8_t* gray, size_t n);
  // 16-bit raw IR to 8 bits through a window: out = trunc(clamp((v - lo) * scale, 0, 255))
  // in float32, with scale = 255 / (hi - lo) rounded to float32 once by the caller.
  void (*gray_from_u16)(const uint16_t* src, uint8_t* gray, size_t n, uint16_t lo, float scale);
  // d1 = |cur - prev|, d2 = |cur - prev2|.
  void (*abs_diff2)(const uint8_t* cur, const uint8_t* prev, const uint8_t* prev2, uint8_t* d1,
                    uint8_t* d2, size_t n);
  // dst = ((float)src - mean) / std, float32 (a true division, as `img / 255` in PyTorch).
  void (*normalize_u8)(const uint8_t* src, float* dst, size_t n, float mean, float std);
  // Frame-difference input in one pass: planes (g, |g - p1|, |g - p2|) normalised into
  // out[0..2] (out[k] receives source plane k; mean/std indexed by source plane).
  void (*fd_normalize3)(const uint8_t* cur, const uint8_t* prev, const uint8_t* prev2,
                        float* const out[3], size_t n, const float mean[3], const float std[3]);
};

const DynamicsRowTable& dynamics_rows_reference();
const DynamicsRowTable& dynamics_rows_for(Isa isa);
inline const DynamicsRowTable& dynamics_rows() { return dynamics_rows_for(active_isa()); }

// ---- Scalar definitions, shared by the reference table and the SIMD tails. ----
namespace dynamics_scalar {

inline uint8_t abs_diff(uint8_t a, uint8_t b) { return a > b ? a - b : b - a; }

inline void gray_from_bgr8(const uint8_t* bgr, uint8_t* gray, size_t n) {
  for (size_t i = 0; i < n; ++i)
    gray[i] = static_cast<uint8_t>((bgr[3 * i] + bgr[3 * i + 1] + bgr[3 * i + 2]) / 3);
}

inline uint8_t u16_to_u8(uint16_t v, uint16_t lo, float scale) {
  float f = static_cast<float>(static_cast<int32_t>(v) - static_cast<int32_t>(lo)) * scale;
  f = f < 0.0f ? 0.0f : (f > 255.0f ? 255.0f : f);
  return static_cast<uint8_t>(static_cast<int32_t>(f));
}

inline void gray_from_u16(const uint16_t* src, uint8_t* gray, size_t n, uint16_t lo, float scale) {
  for (size_t i = 0; i < n; ++i) gray[i] = u16_to_u8(src[i], lo, scale);
}

inline void abs_diff2(const uint8_t* cur, const uint8_t* prev, const uint8_t* prev2, uint8_t* d1,
                      uint8_t* d2, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    d1[i] = abs_diff(cur[i], prev[i]);
    d2[i] = abs_diff(cur[i], prev2[i]);
  }
}

inline void normalize_u8(const uint8_t* src, float* dst, size_t n, float mean, float std) {
  for (size_t i = 0; i < n; ++i) dst[i] = (static_cast<float>(src[i]) - mean) / std;
}

inline void fd_normalize3(const uint8_t* cur, const uint8_t* prev, const uint8_t* prev2,
                          float* const out[3], size_t n, const float mean[3], const float std[3]) {
  for (size_t i = 0; i < n; ++i) {
    out[0][i] = (static_cast<float>(cur[i]) - mean[0]) / std[0];
    out[1][i] = (static_cast<float>(abs_diff(cur[i], prev[i])) - mean[1]) / std[1];
    out[2][i] = (static_cast<float>(abs_diff(cur[i], prev2[i])) - mean[2]) / std[2];
  }
}

}  // namespace dynamics_scalar
}  // namespace irtrack

// Resize reference (see resize_reference.h).
#include "kernels/resize/resize_reference.h"

#include <algorithm>
#include <cmath>

namespace irtrack {

ResizeAxisTaps resize_axis_taps(bool linear, ResizeCoord coord, ResizeNearest nearest, int64_t in, int64_t out,
                                float scale) {
  ResizeAxisTaps t;
  t.i0.resize(static_cast<size_t>(out));
  t.i1.resize(static_cast<size_t>(out));
  t.w0.resize(static_cast<size_t>(out));
  t.w1.resize(static_cast<size_t>(out));
  for (int64_t x = 0; x < out; ++x) {
    const float xf = static_cast<float>(x);
    float src = 0.0f;
    switch (coord) {
      case ResizeCoord::kHalfPixel: src = (xf + 0.5f) / scale - 0.5f; break;
      case ResizeCoord::kPytorchHalfPixel: src = out > 1 ? (xf + 0.5f) / scale - 0.5f : 0.0f; break;
      case ResizeCoord::kAlignCorners: {
        // ONNX divides by the unrounded resized length, in * scale (= out when sizes are given).
        const float len = static_cast<float>(in) * scale;
        src = len > 1.0f ? xf * static_cast<float>(in - 1) / (len - 1.0f) : 0.0f;
        break;
      }
      case ResizeCoord::kAsymmetric: src = xf / scale; break;
      case ResizeCoord::kTfHalfPixelForNearest: src = (xf + 0.5f) / scale; break;
    }
    const size_t k = static_cast<size_t>(x);
    if (!linear) {
      float r = 0.0f;
      switch (nearest) {
        case ResizeNearest::kRoundPreferFloor:
          r = (src == std::floor(src) + 0.5f) ? std::floor(src) : std::round(src);
          break;
        case ResizeNearest::kRoundPreferCeil:
          r = (src == std::floor(src) + 0.5f) ? std::ceil(src) : std::round(src);
          break;
        case ResizeNearest::kFloor: r = std::floor(src); break;
        case ResizeNearest::kCeil: r = std::ceil(src); break;
      }
      const int64_t i = std::min<int64_t>(std::max<int64_t>(static_cast<int64_t>(r), 0), in - 1);
      t.i0[k] = t.i1[k] = static_cast<int32_t>(i);
      t.w0[k] = 1.0f;
      t.w1[k] = 0.0f;
      continue;
    }
    // Linear: coordinates outside [0, in - 1] take the edge value (clamped, as PyTorch).
    src = std::min(std::max(src, 0.0f), static_cast<float>(in - 1));
    const int64_t i0 = static_cast<int64_t>(src);
    const int64_t i1 = std::min<int64_t>(i0 + 1, in - 1);
    const float l1 = src - static_cast<float>(i0);
    t.i0[k] = static_cast<int32_t>(i0);
    t.i1[k] = static_cast<int32_t>(i1);
    t.w0[k] = 1.0f - l1;
    t.w1[k] = l1;
  }
  return t;
}

void resize2d_reference(bool linear, const ResizeAxisTaps& th, const ResizeAxisTaps& tw, const float* x,
                        int64_t ih, int64_t iw, float* y, int64_t plane_begin, int64_t plane_end) {
  const int64_t oh = static_cast<int64_t>(th.i0.size()), ow = static_cast<int64_t>(tw.i0.size());
  for (int64_t p = plane_begin; p < plane_end; ++p) {
    const float* xp = x + p * ih * iw;
    float* yp = y + p * oh * ow;
    for (int64_t oy = 0; oy < oh; ++oy) {
      const size_t ky = static_cast<size_t>(oy);
      const float* r0 = xp + th.i0[ky] * iw;
      const float* r1 = xp + th.i1[ky] * iw;
      float* yr = yp + oy * ow;
      if (!linear) {
        for (int64_t ox = 0; ox < ow; ++ox) yr[ox] = r0[tw.i0[static_cast<size_t>(ox)]];
        continue;
      }
      const float h0 = th.w0[ky], h1 = th.w1[ky];
      for (int64_t ox = 0; ox < ow; ++ox) {
        const size_t kx = static_cast<size_t>(ox);
        const float w0 = tw.w0[kx], w1 = tw.w1[kx];
        const int32_t a = tw.i0[kx], b = tw.i1[kx];
        yr[ox] = h0 * (w0 * r0[a] + w1 * r0[b]) + h1 * (w0 * r1[a] + w1 * r1[b]);
      }
    }
  }
}

}  // namespace irtrack

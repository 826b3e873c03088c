// Resize of the last two axes (ONNX Resize / PyTorch interpolate), scalar reference, float32.
// Nearest (round_prefer_floor, round_prefer_ceil, floor, ceil) and linear (bilinear), with the
// coordinate transforms half_pixel, pytorch_half_pixel, align_corners, asymmetric and
// tf_half_pixel_for_nearest. Source coordinates are computed in float32 as PyTorch's
// upsample kernels do, and bilinear is h0*(w0*a + w1*b) + h1*(w0*c + w1*d), its formula.
//
// The taps of each axis are computed once (resize_axis_taps, at model preparation), so the
// kernel itself allocates nothing.
#pragma once

#include <cstdint>
#include <vector>

namespace irtrack {

enum class ResizeCoord { kHalfPixel, kPytorchHalfPixel, kAlignCorners, kAsymmetric, kTfHalfPixelForNearest };
enum class ResizeNearest { kRoundPreferFloor, kRoundPreferCeil, kFloor, kCeil };

struct ResizeAxisTaps {
  std::vector<int32_t> i0, i1;   // source indices (nearest uses i0 only)
  std::vector<float> w0, w1;     // linear weights (w0 for i0, w1 for i1)
};

// `scale` = output / input length (ONNX's scale for this axis).
ResizeAxisTaps resize_axis_taps(bool linear, ResizeCoord coord, ResizeNearest nearest, int64_t in, int64_t out,
                                float scale);

// x: [planes, ih, iw] -> y: [planes, oh, ow]; planes [plane_begin, plane_end).
void resize2d_reference(bool linear, const ResizeAxisTaps& th, const ResizeAxisTaps& tw, const float* x,
                        int64_t ih, int64_t iw, float* y, int64_t plane_begin, int64_t plane_end);

}  // namespace irtrack

// Fused detector input: three uint8 planes of frame size (g and two dynamics planes) straight
// into the detector's float32 CHW tensor — channel order and normalisation as the model
// declares, letterboxed when the frame size differs from the input size — in one pass over
// the output rows, with only row buffers in between (no intermediate images).
//
// Letterbox: geometry of kernels/boxes/letterbox.h (ultralytics: centred, pad value 114).
// Resampling is bilinear with OpenCV's half-pixel mapping and its 11-bit fixed-point weights,
// per output pixel: v = (S00*(2048-wx)*(2048-wy) + S01*wx*(2048-wy) + S10*(2048-wx)*wy
// + S11*wx*wy + 2^21) >> 22, with wx = round(frac_x * 2048) (cv::resize's scalar formula; its
// SIMD path rounds differently, within one level).
#pragma once

#include <cstdint>
#include <vector>

#include "kernels/boxes/letterbox.h"
#include "kernels/common/plane.h"
#include "kernels/framediff/dynamics_rows.h"

namespace irtrack {

struct InputLayout {
  int width = 640, height = 512;        // tensor W, H
  int source_of_channel[3] = {0, 1, 2}; // tensor channel c <- source plane source_of_channel[c]
  float mean[3] = {0, 0, 0};            // per source plane: (v - mean) / std
  float std[3] = {255, 255, 255};
  uint8_t pad_value = 114;
};

class FusedInputBuilder {
 public:
  // Source planes 0..2 (frame size) into `tensor` (3 x layout.height x layout.width floats).
  Status build(const ConstPlane8 planes[3], const InputLayout& layout, float* tensor);
  // Frame-difference input: planes (cur, |cur - prev|, |cur - prev2|) computed on the fly.
  Status build_fd(ConstPlane8 cur, ConstPlane8 prev, ConstPlane8 prev2, const InputLayout& layout,
                  float* tensor);
  // Selects the row kernels (default: the active ISA's).
  void set_rows(const DynamicsRowTable* table) { rows_ = table; }

 private:
  enum class Source { kPlanes, kFrameDiff };
  Status run(Source kind, const ConstPlane8 planes[3], const InputLayout& layout, float* tensor);
  void prepare_geometry(int frame_w, int frame_h, const InputLayout& layout);
  void resample_row(Source kind, const ConstPlane8 planes[3], int plane, int scaled_y, uint8_t* out) const;

  const DynamicsRowTable* rows_ = nullptr;
  Letterbox lb_;
  int geom_key_[4] = {-1, -1, -1, -1};
  std::vector<int32_t> sx_, wx_;  // per scaled column: left source column, weight of the right one
  std::vector<int32_t> sy_, wy_;  // per scaled row
  std::vector<uint8_t> row_[3];
};

}  // namespace irtrack

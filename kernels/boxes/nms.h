// Class-agnostic greedy NMS in float32, as torchvision.ops.nms computes it (the routine
// ultralytics calls): visit boxes by descending score (ties: lower index first), keep a box
// unless its IoU with an already kept box is > iou_thr, stop after max_det kept boxes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "kernels/boxes/box.h"

namespace irtrack {

// IoU as torchvision's CPU kernel writes it (float32; inter / (area_a + area_b - inter)).
float iou_f32(const Detection& a, const Detection& b);

class Nms {
 public:
  // Writes the indices of kept boxes into `keep`, best first. No allocation once warmed up.
  void run(const Detection* dets, size_t n, float iou_thr, size_t max_det,
           std::vector<uint32_t>* keep);

 private:
  std::vector<uint32_t> order_;
  std::vector<uint8_t> suppressed_;
};

}  // namespace irtrack

// Decode + NMS of one detector output into frame-pixel detections.
//
// Input layout (ultralytics export, batch 1): [4 + nc, N] float32, rows cx, cy, w, h (input
// pixels, already DFL-decoded and scaled by stride) then nc class scores (post-sigmoid).
// Steps, matching ultralytics' non_max_suppression (agnostic, single label per anchor):
// best class score > conf_thr -> xywh to corners -> at most max_nms candidates by score ->
// NMS(iou_thr) -> at most max_det -> letterbox unmapping to the frame (clipped).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "kernels/boxes/box.h"
#include "kernels/boxes/letterbox.h"
#include "kernels/boxes/nms.h"
#include "kernels/boxes/score_scan.h"
#include "kernels/common/status.h"

namespace irtrack {

struct DecodeParams {
  float conf_thr = 0.2f;   // paper default
  float iou_thr = 0.2f;    // paper default
  size_t max_det = 5;      // paper default
  size_t max_nms = 30000;  // ultralytics' cap on boxes entering NMS
};

class DetectionDecoder {
 public:
  // `letterbox` may be null: boxes then stay in input pixels. Detections come out best first.
  Status decode(const float* output, size_t nc, size_t n_anchors, const DecodeParams& params,
                const Letterbox* letterbox, std::vector<Detection>* out);
  // Selects the score-scan variant (default: the active ISA's).
  void set_scan(const ScoreScanTable* table) { scan_ = table; }

 private:
  const ScoreScanTable* scan_ = nullptr;
  std::vector<uint32_t> index_;
  std::vector<float> best_;
  std::vector<int32_t> cls_;
  std::vector<Detection> candidates_;
  std::vector<uint32_t> order_;
  std::vector<uint32_t> keep_;
  Nms nms_;
};

}  // namespace irtrack

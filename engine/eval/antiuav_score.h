// The 3rd/4th Anti-UAV challenge score, as the organisers' evaluation computes it.
//
// Per frame: target present -> IoU(prediction, ground truth), 0 for an empty prediction;
// target absent -> 1 for an empty prediction, else 0. Sequence score = mean over its T scored
// frames - 0.2 * (M / T*)^0.3, with T* the frames where the target exists and M those of
// them whose prediction is empty or has IoU <= 1e-5. A frame marked present whose
// ground-truth rect is unusable (fewer than 4 values, or all zero) is skipped, as the
// organisers' code skips it (it counts in neither T nor T*). Boxes are [x, y, w, h].
#pragma once

#include <string>
#include <vector>

#include "engine/tracker/gap_fill.h"
#include "kernels/common/status.h"

namespace irtrack {

struct LabelFrame {
  bool exist = false;
  bool has_rect = false;  // false for [] / unusable rects
  XywhBox rect{0, 0, 0, 0};
};

struct SequenceScore {
  double score = 0;       // mean - penalty
  double mean = 0;        // mean per-frame measure
  double penalty = 0;
  int scored_frames = 0;  // T
  int present_frames = 0; // T*
  int missed_frames = 0;  // M
};

// The organisers' IoU on [x, y, w, h] boxes (0 when the overlap has no positive extent).
double antiuav_iou(const XywhBox& a, const XywhBox& b);

// Lengths must match: a result shorter or longer than its labels is an error.
Status score_sequence(const std::vector<OptionalXywh>& predictions,
                      const std::vector<LabelFrame>& labels, SequenceScore* out);

}  // namespace irtrack

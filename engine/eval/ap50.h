// AP@50 of raw detections against single-target ground truth: detections of all frames
// ranked by score, each matched greedily to its frame's unmatched target at IoU >= 0.5;
// AP is the area under the precision envelope over recall (all-point interpolation, as
// VOC 2010+ and COCO's per-threshold curve without the 101-point sampling).
#pragma once

#include <vector>

#include "engine/eval/antiuav_score.h"

namespace irtrack {

struct FrameDetections {
  std::vector<XywhBox> boxes;
  std::vector<double> scores;
};

// One entry per frame in both vectors; lengths must match.
Status average_precision_50(const std::vector<FrameDetections>& detections,
                            const std::vector<LabelFrame>& labels, double* ap);

}  // namespace irtrack

// COCO-style detection result lists, as detectors and the paper's authors publish them:
// [{"image_id": ".../<sequence>/<frame>.<ext>", "category_id": c, "bbox": [x, y, w, h],
//   "score": s}, ...], pixels, (x, y) the top-left corner.
// Rules: bbox must hold 4 finite numbers with w, h >= 0; score must be finite, in [0, 1];
// category_id is optional (default 0) and must be an integer. Boxes reaching outside the
// frame are accepted here (fusion clips them, as ensemble-boxes does).
#pragma once

#include <string>
#include <vector>

#include "kernels/common/status.h"

namespace irtrack {

struct CocoDetection {
  std::string sequence;
  std::string frame;
  double x, y, w, h;
  double score;
  int category;
};

Status parse_coco_detections(const std::string& text, const std::string& what,
                             std::vector<CocoDetection>* out);
Status read_coco_detections(const std::string& path, std::vector<CocoDetection>* out);

}  // namespace irtrack

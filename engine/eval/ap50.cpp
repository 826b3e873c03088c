// AP@50 (see ap50.h).
#include "engine/eval/ap50.h"

#include <algorithm>
#include <string>

namespace irtrack {

Status average_precision_50(const std::vector<FrameDetections>& detections,
                            const std::vector<LabelFrame>& labels, double* ap) {
  if (detections.size() != labels.size())
    return Status::Error("detections cover " + std::to_string(detections.size()) +
                         " frames but the labels have " + std::to_string(labels.size()));
  struct Ranked { double score; size_t frame; size_t box; };
  std::vector<Ranked> ranked;
  size_t positives = 0;
  for (size_t f = 0; f < labels.size(); ++f) {
    if (detections[f].boxes.size() != detections[f].scores.size())
      return Status::Error("frame " + std::to_string(f) + ": boxes and scores differ in count");
    if (labels[f].exist && labels[f].has_rect) ++positives;
    for (size_t b = 0; b < detections[f].boxes.size(); ++b)
      ranked.push_back({detections[f].scores[b], f, b});
  }
  if (positives == 0) return Status::Error("AP@50 needs at least one frame with a target");
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const Ranked& a, const Ranked& b) { return a.score > b.score; });
  std::vector<char> matched(labels.size(), 0);
  std::vector<double> precision, recall;
  size_t tp = 0, fp = 0;
  for (const Ranked& r : ranked) {
    const LabelFrame& gt = labels[r.frame];
    const bool hit = gt.exist && gt.has_rect && !matched[r.frame] &&
                     antiuav_iou(detections[r.frame].boxes[r.box], gt.rect) >= 0.5;
    if (hit) {
      matched[r.frame] = 1;
      ++tp;
    } else {
      ++fp;
    }
    precision.push_back(static_cast<double>(tp) / static_cast<double>(tp + fp));
    recall.push_back(static_cast<double>(tp) / static_cast<double>(positives));
  }
  // Precision envelope from the right, then sum precision over recall steps.
  for (size_t i = precision.size(); i-- > 1;)
    precision[i - 1] = std::max(precision[i - 1], precision[i]);
  double area = 0, prev_recall = 0;
  for (size_t i = 0; i < precision.size(); ++i) {
    area += (recall[i] - prev_recall) * precision[i];
    prev_recall = recall[i];
  }
  *ap = area;
  return Status::Ok();
}

}  // namespace irtrack

// Anti-UAV challenge score (see antiuav_score.h).
#include "engine/eval/antiuav_score.h"

#include <algorithm>
#include <cmath>

namespace irtrack {

double antiuav_iou(const XywhBox& a, const XywhBox& b) {
  const double ax1 = a.x + a.w, ay1 = a.y + a.h, bx1 = b.x + b.w, by1 = b.y + b.h;
  const double ox0 = std::max(a.x, b.x), oy0 = std::max(a.y, b.y);
  const double ox1 = std::min(ax1, bx1), oy1 = std::min(ay1, by1);
  if (ox1 - ox0 <= 0 || oy1 - oy0 <= 0) return 0.0;
  const double inter = (ox1 - ox0) * (oy1 - oy0);
  const double uni = (ax1 - a.x) * (ay1 - a.y) + (bx1 - b.x) * (by1 - b.y) - inter;
  return inter / uni;
}

Status score_sequence(const std::vector<OptionalXywh>& predictions,
                      const std::vector<LabelFrame>& labels, SequenceScore* out) {
  if (predictions.size() != labels.size())
    return Status::Error("result has " + std::to_string(predictions.size()) +
                         " frames but the labels have " + std::to_string(labels.size()));
  SequenceScore s;
  double sum = 0;
  for (size_t i = 0; i < labels.size(); ++i) {
    const LabelFrame& gt = labels[i];
    const OptionalXywh& p = predictions[i];
    if (!gt.exist) {
      sum += p.present ? 0.0 : 1.0;
      ++s.scored_frames;
      continue;
    }
    if (!gt.has_rect) continue;
    const double iou = p.present ? antiuav_iou(p.box, gt.rect) : 0.0;
    sum += iou;
    ++s.scored_frames;
    ++s.present_frames;
    if (!p.present || iou <= 1e-5) ++s.missed_frames;
  }
  if (s.scored_frames == 0) return Status::Error("sequence has no scorable frame");
  s.mean = sum / s.scored_frames;
  s.penalty = s.present_frames > 0
                  ? 0.2 * std::pow(static_cast<double>(s.missed_frames) / s.present_frames, 0.3)
                  : 0.0;
  s.score = s.mean - s.penalty;
  *out = s;
  return Status::Ok();
}

}  // namespace irtrack

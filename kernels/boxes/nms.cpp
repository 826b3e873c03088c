// Greedy class-agnostic NMS (see nms.h).
#include "kernels/boxes/nms.h"

#include <algorithm>

namespace irtrack {

float iou_f32(const Detection& a, const Detection& b) {
  const float area_a = (a.x2 - a.x1) * (a.y2 - a.y1);
  const float area_b = (b.x2 - b.x1) * (b.y2 - b.y1);
  const float w = std::max(0.0f, std::min(a.x2, b.x2) - std::max(a.x1, b.x1));
  const float h = std::max(0.0f, std::min(a.y2, b.y2) - std::max(a.y1, b.y1));
  const float inter = w * h;
  return inter / (area_a + area_b - inter);
}

void Nms::run(const Detection* dets, size_t n, float iou_thr, size_t max_det,
              std::vector<uint32_t>* keep) {
  keep->clear();
  order_.resize(n);
  suppressed_.assign(n, 0);
  for (size_t i = 0; i < n; ++i) order_[i] = static_cast<uint32_t>(i);
  // (score, index) keys are unique, so std::sort (in place, no allocation) is deterministic.
  std::sort(order_.begin(), order_.end(), [dets](uint32_t a, uint32_t b) {
    if (dets[a].score != dets[b].score) return dets[a].score > dets[b].score;
    return a < b;
  });
  for (size_t oi = 0; oi < n && keep->size() < max_det; ++oi) {
    const uint32_t i = order_[oi];
    if (suppressed_[i]) continue;
    keep->push_back(i);
    for (size_t oj = oi + 1; oj < n; ++oj) {
      const uint32_t j = order_[oj];
      if (!suppressed_[j] && iou_f32(dets[i], dets[j]) > iou_thr) suppressed_[j] = 1;
    }
  }
}

}  // namespace irtrack

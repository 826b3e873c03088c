// Detector output decode + NMS (see decode.h).
#include "kernels/boxes/decode.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace irtrack {

Status DetectionDecoder::decode(const float* output, size_t nc, size_t n_anchors,
                                const DecodeParams& params, const Letterbox* letterbox,
                                std::vector<Detection>* out) {
  out->clear();
  if (output == nullptr && n_anchors > 0) return Status::Error("decode: null output tensor");
  if (nc == 0) return Status::Error("decode: the output has no class rows");
  if (!std::isfinite(params.conf_thr) || !std::isfinite(params.iou_thr))
    return Status::Error("decode: thresholds must be finite");
  const ScoreScanTable& scan = scan_ ? *scan_ : score_scan();
  const float* scores = output + 4 * n_anchors;

  // Every anchor may be a hit; size the buffers once for the largest output seen.
  index_.resize(n_anchors);
  best_.resize(n_anchors);
  cls_.resize(n_anchors);
  const size_t hits = scan.scan(scores, nc, n_anchors, n_anchors, params.conf_thr, index_.data(),
                                best_.data(), cls_.data(), n_anchors);
  candidates_.clear();
  for (size_t h = 0; h < hits; ++h) {
    const size_t a = index_[h];
    const float cx = output[a], cy = output[n_anchors + a];
    const float w = output[2 * n_anchors + a], hgt = output[3 * n_anchors + a];
    if (!std::isfinite(cx) || !std::isfinite(cy) || !std::isfinite(w) || !std::isfinite(hgt))
      return Status::Error("decode: anchor " + std::to_string(a) + " has a non-finite box");
    const float dw = w / 2, dh = hgt / 2;
    candidates_.push_back({cx - dw, cy - dh, cx + dw, cy + dh, best_[h], cls_[h]});
  }
  // ultralytics keeps the max_nms best candidates before NMS (a stable order by score).
  if (candidates_.size() > params.max_nms) {
    order_.resize(candidates_.size());
    for (size_t i = 0; i < order_.size(); ++i) order_[i] = static_cast<uint32_t>(i);
    std::sort(order_.begin(), order_.end(), [this](uint32_t a, uint32_t b) {
      if (candidates_[a].score != candidates_[b].score)
        return candidates_[a].score > candidates_[b].score;
      return a < b;
    });
    order_.resize(params.max_nms);
    std::sort(order_.begin(), order_.end());
    size_t k = 0;
    for (uint32_t i : order_) candidates_[k++] = candidates_[i];
    candidates_.resize(k);
  }
  nms_.run(candidates_.data(), candidates_.size(), params.iou_thr, params.max_det, &keep_);
  for (uint32_t i : keep_) {
    out->push_back(letterbox ? letterbox_unmap(*letterbox, candidates_[i]) : candidates_[i]);
  }
  return Status::Ok();
}

}  // namespace irtrack

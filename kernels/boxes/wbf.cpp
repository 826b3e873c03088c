// Weighted Box Fusion (see wbf.h for the contract and the library it reproduces).
#include "kernels/boxes/wbf.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace irtrack {
namespace {

double clip01(double v) { return v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v); }

}  // namespace

void WbfFuser::recompute(Cluster* c, WbfConfType conf_type) const {
  // ensemble-boxes' get_weighted_box: a float32 box accumulates float64 products, so every
  // step rounds to float32; the confidence sum stays float64.
  float acc[4] = {0.f, 0.f, 0.f, 0.f};
  double conf = 0.0, conf_max = -INFINITY;
  int32_t n = 0;
  for (int32_t m = c->first_member; m >= 0; m = member_next_[m]) {
    const Entry& e = entries_[m];
    const double s = e.weighted_score;
    acc[0] = static_cast<float>(static_cast<double>(acc[0]) + s * e.x1);
    acc[1] = static_cast<float>(static_cast<double>(acc[1]) + s * e.y1);
    acc[2] = static_cast<float>(static_cast<double>(acc[2]) + s * e.x2);
    acc[3] = static_cast<float>(static_cast<double>(acc[3]) + s * e.y2);
    conf += s;
    conf_max = std::max(conf_max, s);
    ++n;
  }
  c->score = conf_type == WbfConfType::kAvg ? static_cast<float>(conf / n)
                                            : static_cast<float>(conf_max);
  c->x1 = static_cast<float>(static_cast<double>(acc[0]) / conf);
  c->y1 = static_cast<float>(static_cast<double>(acc[1]) / conf);
  c->x2 = static_cast<float>(static_cast<double>(acc[2]) / conf);
  c->y2 = static_cast<float>(static_cast<double>(acc[3]) / conf);
}

void WbfFuser::fuse_label(size_t begin, size_t end, const WbfParams& params, double weight_sum,
                          double weight_max, size_t n_models) {
  clusters_.clear();
  for (size_t j = begin; j < end; ++j) {
    const Entry& e = entries_[j];
    // First cluster with the highest IoU (numpy argmax), accepted only if > iou_thr.
    int32_t best = -1;
    double best_iou = -INFINITY;
    for (size_t i = 0; i < clusters_.size(); ++i) {
      const Cluster& c = clusters_[i];
      const double iou = iou_xyxy(c.x1, c.y1, c.x2, c.y2, e.x1, e.y1, e.x2, e.y2);
      if (iou > best_iou) {
        best_iou = iou;
        best = static_cast<int32_t>(i);
      }
    }
    member_next_[j] = -1;
    if (best >= 0 && best_iou > params.iou_thr) {
      Cluster& c = clusters_[best];
      member_next_[c.last_member] = static_cast<int32_t>(j);
      c.last_member = static_cast<int32_t>(j);
      ++c.members;
      recompute(&c, params.conf_type);
    } else {
      // A new cluster starts as a float64 copy of its box (not yet rounded to float32).
      clusters_.push_back({e.x1, e.y1, e.x2, e.y2, e.weighted_score, static_cast<int32_t>(j),
                           static_cast<int32_t>(j), 1});
    }
  }
  for (const Cluster& c : clusters_) {
    double score = c.score;
    if (params.conf_type == WbfConfType::kMax) {
      score = score / weight_max;
    } else if (!params.allows_overflow) {
      score = score * static_cast<double>(std::min(n_models, static_cast<size_t>(c.members))) /
              weight_sum;
    } else {
      score = score * static_cast<double>(c.members) / weight_sum;
    }
    label_out_.push_back({c.x1, c.y1, c.x2, c.y2, score, entries_[begin].label, c.members});
  }
}

Status WbfFuser::fuse(const WbfModelInput* models, size_t n_models, const WbfParams& params,
                      std::vector<FusedBox>* out) {
  out->clear();
  entries_.clear();
  label_out_.clear();
  if (n_models == 0) return Status::Ok();
  if (!(params.iou_thr >= 0.0 && params.iou_thr <= 1.0))
    return Status::Error("WBF iou_thr must be in [0, 1]");
  if (!std::isfinite(params.skip_thr)) return Status::Error("WBF skip_thr must be finite");

  double weight_sum = 0.0, weight_max = -INFINITY;
  for (size_t t = 0; t < n_models; ++t) {
    const double w = models[t].weight;
    if (!std::isfinite(w) || w <= 0.0)
      return Status::Error("WBF weight of model " + std::to_string(t) +
                           " must be finite and > 0");
    weight_sum += w;
    weight_max = std::max(weight_max, w);
  }

  int32_t order = 0;
  for (size_t t = 0; t < n_models; ++t) {
    const WbfModelInput& m = models[t];
    if (m.count > 0 && m.boxes == nullptr)
      return Status::Error("WBF model " + std::to_string(t) + ": null box array");
    for (size_t j = 0; j < m.count; ++j, ++order) {
      const ScoredBox& b = m.boxes[j];
      if (!box_is_finite(b))
        return Status::Error("WBF model " + std::to_string(t) + " box " + std::to_string(j) +
                             ": non-finite coordinate or score");
      if (b.score < params.skip_thr) continue;
      double x1 = b.x1, y1 = b.y1, x2 = b.x2, y2 = b.y2;
      if (x2 < x1) std::swap(x1, x2);  // swap first, then clip: the library's order
      if (y2 < y1) std::swap(y1, y2);
      x1 = clip01(x1);
      x2 = clip01(x2);
      y1 = clip01(y1);
      y2 = clip01(y2);
      if ((x2 - x1) * (y2 - y1) == 0.0) continue;
      entries_.push_back({b.score * m.weight, m.weight, x1, y1, x2, y2, b.label, order});
    }
  }
  if (entries_.empty()) return Status::Ok();

  // Group by label in order of first appearance (a Python dict's order), keeping input order
  // inside a group, then sort each group into visiting order.
  // std::stable_sort may allocate a temporary buffer; frames hold a handful of boxes, so
  // group with an insertion pass instead (stable, in place, no allocation).
  for (size_t i = 1; i < entries_.size(); ++i) {
    size_t group_end = 0;  // one past the last entry whose label appears before entry i's
    while (group_end < i && entries_[group_end].label != entries_[i].label) ++group_end;
    while (group_end < i && entries_[group_end].label == entries_[i].label) ++group_end;
    if (group_end == i) continue;
    const Entry moved = entries_[i];
    for (size_t k = i; k > group_end; --k) entries_[k] = entries_[k - 1];
    entries_[group_end] = moved;
  }
  member_next_.assign(entries_.size(), -1);

  size_t begin = 0;
  while (begin < entries_.size()) {
    size_t end = begin + 1;
    while (end < entries_.size() && entries_[end].label == entries_[begin].label) ++end;
    // Keys (score, order) are unique, so std::sort's order is fully determined.
    std::sort(entries_.begin() + begin, entries_.begin() + end,
              [](const Entry& a, const Entry& b) {
                if (a.weighted_score != b.weighted_score)
                  return a.weighted_score > b.weighted_score;
                return a.order > b.order;
              });
    fuse_label(begin, end, params, weight_sum, weight_max, n_models);
    begin = end;
  }

  // Final order over all labels: descending score, ties in reverse order of creation.
  out->assign(label_out_.rbegin(), label_out_.rend());
  // Insertion sort: stable, allocation-free, and quick for the few boxes of a frame.
  std::vector<FusedBox>& o = *out;
  for (size_t i = 1; i < o.size(); ++i) {
    const FusedBox moved = o[i];
    size_t k = i;
    while (k > 0 && o[k - 1].score < moved.score) {
      o[k] = o[k - 1];
      --k;
    }
    o[k] = moved;
  }
  return Status::Ok();
}

}  // namespace irtrack

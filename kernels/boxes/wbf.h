// Weighted Box Fusion across models: the algorithm of ensemble-boxes 1.0.9
// `weighted_boxes_fusion`, reproduced number for number (float64 matching, float32 running
// fused box), without its Python and with no allocation once the fuser has warmed up.
//
// Contract (inputs are boxes normalised to [0, 1], corner form):
//  * boxes with score < skip_thr are dropped (the raw score, before the model weight);
//  * inverted corners are swapped, then every coordinate is clipped to [0, 1];
//  * boxes whose clipped area is exactly 0 are dropped;
//  * per label, boxes are visited by descending weighted score (score * model weight); tied
//    scores are visited in reverse input order (model-major, then box order), which is what
//    numpy's argsort()[::-1] gives for the small arrays of one frame (<= 16 boxes);
//  * each box joins the fused box it overlaps most if that IoU is > iou_thr (strictly), else
//    starts a new one; a fused box with several members is their score-weighted mean,
//    accumulated in float32 exactly as the library does;
//  * scores are rescaled: avg -> score * min(n_models, n_members) / sum(weights)
//    (or * n_members with allows_overflow); max -> score / max(weights);
//  * the result is sorted by descending score (ties: reverse order of creation).
// Non-finite inputs are an error, not a silent result.
#pragma once

#include <cstddef>
#include <vector>

#include "kernels/boxes/box.h"
#include "kernels/common/status.h"

namespace irtrack {

enum class WbfConfType { kAvg, kMax };

struct WbfParams {
  double iou_thr = 0.5;   // paper default (library default 0.55)
  double skip_thr = 0.3;  // paper default (library default 0.0)
  WbfConfType conf_type = WbfConfType::kAvg;
  bool allows_overflow = false;
};

// One model's boxes for one frame.
struct WbfModelInput {
  const ScoredBox* boxes = nullptr;
  size_t count = 0;
  double weight = 1.0;
};

struct FusedBox {
  double x1, y1, x2, y2;
  double score;
  int32_t label;
  int32_t members;  // boxes fused into this one
};

class WbfFuser {
 public:
  // Fuses `n_models` inputs into `out` (cleared first). Allocation happens only while the
  // internal buffers grow to the largest frame seen.
  Status fuse(const WbfModelInput* models, size_t n_models, const WbfParams& params,
              std::vector<FusedBox>* out);

 private:
  struct Entry {  // one prefiltered box: ensemble-boxes' [label, score*w, w, model, x1..y2]
    double weighted_score, weight;
    double x1, y1, x2, y2;
    int32_t label;
    int32_t order;  // position in input order, for the documented tie rule
  };
  struct Cluster {
    double x1, y1, x2, y2;  // running fused box (float32-rounded once it has 2+ members)
    double score;
    int32_t first_member;   // members are a linked list through member_next_
    int32_t last_member;
    int32_t members;
  };
  void fuse_label(size_t begin, size_t end, const WbfParams& params, double weight_sum,
                  double weight_max, size_t n_models);
  void recompute(Cluster* c, WbfConfType conf_type) const;

  std::vector<Entry> entries_;
  std::vector<Cluster> clusters_;
  std::vector<int32_t> member_next_;
  std::vector<FusedBox> label_out_;
};

}  // namespace irtrack

// TC-Filtering (see tc_filter.h).
#include "engine/tracker/tc_filter.h"

#include <cmath>

namespace irtrack {

TcFilter::TcFilter(const TcParams& params, int frame_w, int frame_h)
    : params_(params), frame_w_(frame_w), frame_h_(frame_h) {}

bool TcFilter::predict(int64_t frame, double* cx, double* cy) const {
  if (known_ == 0) return false;
  if (known_ == 1 || params_.mode == TcMode::kAuthors) {
    *cx = last_.x;
    *cy = last_.y;
    return true;
  }
  const double steps = static_cast<double>(frame - last_.frame);
  const double span = static_cast<double>(last_.frame - before_last_.frame);
  *cx = last_.x + (last_.x - before_last_.x) * (steps / span);
  *cy = last_.y + (last_.y - before_last_.y) * (steps / span);
  return true;
}

bool TcFilter::accepts(double cx, double cy, int64_t frame) const {
  if (params_.mode == TcMode::kNone) return true;
  double px, py;
  if (!predict(frame, &px, &py)) return true;
  double dx = cx - px, dy = cy - py;
  if (params_.units == TcUnits::kPixels) {
    dx *= frame_w_;
    dy *= frame_h_;
  }
  return std::sqrt(dx * dx + dy * dy) <= params_.max_distance;
}

void TcFilter::on_accepted(double cx, double cy, int64_t frame) {
  before_last_ = last_;
  last_ = {cx, cy, frame};
  if (known_ < 2) ++known_;
}

}  // namespace irtrack

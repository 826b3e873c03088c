// Track state (see track_state.h).
#include "engine/tracker/track_state.h"

namespace irtrack {

TrackState::TrackState(const TrackerParams& params, int frame_w, int frame_h)
    : params_(params), tc_(params.tc, frame_w, frame_h) {}

void TrackState::reset() {
  tc_.reset();
  frame_ = 0;
  held_ = 0;
}

void TrackState::accept(const ScoredBox& box, int64_t frame) {
  tc_.on_accepted(box_center_x(box), box_center_y(box), frame);
  last_w_ = box.x2 - box.x1;
  last_h_ = box.y2 - box.y1;
  held_ = 0;
}

void TrackState::start_with_box(const ScoredBox& first_box) {
  reset();
  accept(first_box, 0);
  frame_ = 1;
}

TrackStep TrackState::update(const FusedBox* boxes, size_t count) {
  TrackStep step;
  const int64_t frame = frame_++;
  // No box left after the best_min cut: the trajectory is lost (the released code runs
  // TC after that cut, so an all-weak frame resets the history too).
  if (count == 0 || !(boxes[0].score > params_.best_min)) {
    tc_.reset();
    held_ = 0;
    return step;
  }
  const FusedBox& best = boxes[0];
  const ScoredBox cand{best.x1, best.y1, best.x2, best.y2, best.score, best.label};
  if (tc_.accepts(box_center_x(cand), box_center_y(cand), frame)) {
    accept(cand, frame);
    step.kind = TrackStep::kDetected;
    step.box = cand;
    return step;
  }
  double px, py;
  if (held_ < params_.hold_frames && tc_.predict(frame, &px, &py)) {
    ++held_;
    step.kind = TrackStep::kHeld;
    step.box = {px - last_w_ / 2, py - last_h_ / 2, px + last_w_ / 2, py + last_h_ / 2, 0.0,
                best.label};
  }
  return step;
}

}  // namespace irtrack

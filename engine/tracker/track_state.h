// Track state: from one frame's fused boxes to "the target is here" or "no target".
//
// Per frame: the highest-scoring fused box is the candidate if its score is > best_min
// (else no target, and TC forgets its history); TC-Filtering then accepts or rejects it. With hold_frames > 0, a frame
// whose candidate TC rejects reports the predicted position (last accepted size) for up to
// hold_frames consecutive frames, then no target. Held boxes never enter the TC history.
// Boxes are normalised to [0, 1] (the WBF output); frames must be fed in order.
#pragma once

#include <cstddef>
#include <cstdint>

#include "engine/tracker/tc_filter.h"
#include "kernels/boxes/box.h"
#include "kernels/boxes/wbf.h"

namespace irtrack {

struct TrackerParams {
  double best_min = 0.1;  // the paper's "kept if its score is above 0.1"
  TcParams tc;
  int hold_frames = 0;    // off by default
};

struct TrackStep {
  enum Kind : uint8_t { kNone, kDetected, kHeld };
  Kind kind = kNone;
  ScoredBox box{0, 0, 0, 0, 0, 0};  // normalised; score 0 for held boxes
};

class TrackState {
 public:
  TrackState(const TrackerParams& params, int frame_w, int frame_h);

  // Forget everything; the next update is frame 0 (Track-2 start: no initial box).
  void reset();
  // Track-1 start: frame 0's box is given; it is the first accepted box and the next
  // update() is frame 1.
  void start_with_box(const ScoredBox& first_box);
  // Feeds one frame's fused boxes, sorted by descending score (as WbfFuser returns them).
  TrackStep update(const FusedBox* boxes, size_t count);
  int64_t next_frame() const { return frame_; }

 private:
  void accept(const ScoredBox& box, int64_t frame);

  TrackerParams params_;
  TcFilter tc_;
  int64_t frame_ = 0;
  int held_ = 0;
  double last_w_ = 0, last_h_ = 0;
};

}  // namespace irtrack

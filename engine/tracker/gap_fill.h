// Offline gap filler: fills frames with no box between two accepted boxes by linear
// interpolation of (x, y, w, h) — equivalently of centre and size — as the authors' released
// code does. Frames after the last box take the last box (their rule); frames before the
// first box stay empty. Off by default in the tools because it needs future frames.
#pragma once

#include <vector>

#include "kernels/boxes/box.h"

namespace irtrack {

struct OptionalXywh {
  bool present = false;
  XywhBox box{0, 0, 0, 0};
};

void fill_track_gaps(std::vector<OptionalXywh>* track);

}  // namespace irtrack

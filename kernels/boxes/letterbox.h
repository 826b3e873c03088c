// Letterbox geometry: how a frame is scaled and padded into the detector input, and how
// detector boxes map back to frame pixels. Same rules as ultralytics' LetterBox (centred,
// scale-up allowed, pad 114) and scale_boxes, including Python's round-half-to-even.
#pragma once

#include "kernels/boxes/box.h"
#include "kernels/common/status.h"

namespace irtrack {

struct Letterbox {
  int frame_w = 0, frame_h = 0;  // source frame
  int input_w = 0, input_h = 0;  // detector input
  int scaled_w = 0, scaled_h = 0;  // frame size after scaling, before padding
  int pad_left = 0, pad_top = 0;   // where the scaled frame starts in the input
  double gain = 1.0;               // input pixels per frame pixel
  // scale_boxes recomputes its pad from the gain; kept separately because it can differ by a
  // pixel from pad_left/pad_top in the rounding corner cases.
  int unmap_pad_x = 0, unmap_pad_y = 0;
};

Status make_letterbox(int frame_w, int frame_h, int input_w, int input_h, Letterbox* out);

// Maps a detector box (input pixels) to frame pixels and clips it to the frame, in float32
// as ultralytics does on its float tensors.
Detection letterbox_unmap(const Letterbox& lb, const Detection& d);

}  // namespace irtrack

// Letterbox geometry (see letterbox.h).
#include "kernels/boxes/letterbox.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace irtrack {
namespace {
// Python 3's round(): half to even. std::nearbyint does that in the default rounding mode.
int py_round(double v) { return static_cast<int>(std::nearbyint(v)); }
}  // namespace

Status make_letterbox(int frame_w, int frame_h, int input_w, int input_h, Letterbox* out) {
  if (frame_w <= 0 || frame_h <= 0 || input_w <= 0 || input_h <= 0)
    return Status::Error("letterbox: sizes must be positive (frame " + std::to_string(frame_w) +
                         "x" + std::to_string(frame_h) + ", input " + std::to_string(input_w) +
                         "x" + std::to_string(input_h) + ")");
  Letterbox lb;
  lb.frame_w = frame_w;
  lb.frame_h = frame_h;
  lb.input_w = input_w;
  lb.input_h = input_h;
  const double r = std::min(static_cast<double>(input_h) / frame_h,
                            static_cast<double>(input_w) / frame_w);
  lb.gain = r;
  lb.scaled_w = py_round(frame_w * r);
  lb.scaled_h = py_round(frame_h * r);
  const double dw = (input_w - lb.scaled_w) / 2.0;
  const double dh = (input_h - lb.scaled_h) / 2.0;
  lb.pad_left = py_round(dw - 0.1);
  lb.pad_top = py_round(dh - 0.1);
  lb.unmap_pad_x = py_round((input_w - frame_w * r) / 2.0 - 0.1);
  lb.unmap_pad_y = py_round((input_h - frame_h * r) / 2.0 - 0.1);
  *out = lb;
  return Status::Ok();
}

Detection letterbox_unmap(const Letterbox& lb, const Detection& d) {
  const float gain = static_cast<float>(lb.gain);
  const float px = static_cast<float>(lb.unmap_pad_x), py = static_cast<float>(lb.unmap_pad_y);
  const float fw = static_cast<float>(lb.frame_w), fh = static_cast<float>(lb.frame_h);
  auto clampf = [](float v, float hi) { return std::min(std::max(v, 0.0f), hi); };
  Detection o = d;
  o.x1 = clampf((d.x1 - px) / gain, fw);
  o.y1 = clampf((d.y1 - py) / gain, fh);
  o.x2 = clampf((d.x2 - px) / gain, fw);
  o.y2 = clampf((d.y2 - py) / gain, fh);
  return o;
}

}  // namespace irtrack

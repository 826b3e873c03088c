// Box types shared by detector decode, NMS, WBF and the tracker.
//
// Two precisions on purpose: detector decode and NMS run in float32, as the detector and
// ultralytics/torchvision do; fusion and tracking run in float64 on boxes normalised to [0, 1],
// as ensemble-boxes (numpy float64) does, so results can be compared number for number.
#pragma once

#include <cmath>
#include <cstdint>

namespace irtrack {

// A detector box in pixels, corner form, with its class score. float32 throughout.
struct Detection {
  float x1, y1, x2, y2;
  float score;
  int32_t label;
};

// A box in float64 corner form; units are the caller's (normalised [0, 1] for WBF, pixels
// for output). `score` is the box confidence.
struct ScoredBox {
  double x1, y1, x2, y2;
  double score;
  int32_t label;
};

// Challenge-format box: top-left corner plus size, pixels.
struct XywhBox {
  double x, y, w, h;
};

inline double box_center_x(const ScoredBox& b) { return 0.5 * (b.x1 + b.x2); }
inline double box_center_y(const ScoredBox& b) { return 0.5 * (b.y1 + b.y2); }

inline bool box_is_finite(const ScoredBox& b) {
  return std::isfinite(b.x1) && std::isfinite(b.y1) && std::isfinite(b.x2) &&
         std::isfinite(b.y2) && std::isfinite(b.score);
}

// Plain IoU of two corner boxes, written as ensemble-boxes' vectorised matcher writes it
// (intersection clamped at 0, union = area_a + area_b - intersection), in float64.
inline double iou_xyxy(double ax1, double ay1, double ax2, double ay2, double bx1, double by1,
                       double bx2, double by2) {
  const double ix = std::fmax(std::fmin(ax2, bx2) - std::fmax(ax1, bx1), 0.0);
  const double iy = std::fmax(std::fmin(ay2, by2) - std::fmax(ay1, by1), 0.0);
  const double inter = ix * iy;
  const double area_a = (ax2 - ax1) * (ay2 - ay1);
  const double area_b = (bx2 - bx1) * (by2 - by1);
  return inter / (area_a + area_b - inter);
}

}  // namespace irtrack

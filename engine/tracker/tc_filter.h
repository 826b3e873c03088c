// Trajectory-Constrained Filtering (TC-Filtering): rejects a box whose centre leaves the
// target's motion path. Two published forms:
//  * kPaper   — the paper's: predicted centre C_t = 2*C_{t-1} - C_{t-2} from the last two
//               accepted centres (one known centre: that centre; none: accept anything);
//               accept if |centre - C_t| <= max_distance. When the last two accepted centres
//               are not on consecutive frames, the velocity (C_{t-1} - C_{t-2}) is taken per
//               frame and extrapolated over the actual gap, which equals the paper's formula
//               for consecutive frames.
//  * kAuthors — the authors' released code: accept if the distance to the previous accepted
//               centre is <= max_distance (0.09 normalised in their code).
// Both forms forget their history after a frame with no box at all (the released code's
// rule); a frame whose boxes were all rejected keeps it.
// Distances are Euclidean, either in normalised units (x / frame width, y / frame height,
// as the released code measures) or in pixels.
#pragma once

#include <cstdint>

namespace irtrack {

enum class TcMode { kNone, kPaper, kAuthors };
enum class TcUnits { kNormalized, kPixels };

struct TcParams {
  TcMode mode = TcMode::kNone;
  double max_distance = 0.09;  // d_max (paper) or max_movement (authors), in `units`
  TcUnits units = TcUnits::kNormalized;
};

class TcFilter {
 public:
  TcFilter() = default;
  TcFilter(const TcParams& params, int frame_w, int frame_h);

  void reset() { known_ = 0; }
  // Centres are normalised to [0, 1] by the frame size; `frame` is the frame index.
  bool accepts(double cx, double cy, int64_t frame) const;
  void on_accepted(double cx, double cy, int64_t frame);
  // Predicted centre for `frame`; false when there is no history.
  bool predict(int64_t frame, double* cx, double* cy) const;
  int known_centres() const { return known_; }

 private:
  TcParams params_;
  double frame_w_ = 1.0, frame_h_ = 1.0;
  struct Centre { double x, y; int64_t frame; };
  Centre last_{0, 0, 0}, before_last_{0, 0, 0};
  int known_ = 0;  // 0, 1 or 2 centres in history
};

}  // namespace irtrack

// Source taps of cv::resize's INTER_LINEAR on one axis (half-pixel centres, clamped at the
// edges): for each destination index, the left source index and the weight of the right
// one (0 where clamped). Shared by the flow pyramid and the letterboxed detector input.
#pragma once

#include <cstdint>
#include <vector>

namespace irtrack {

struct LinearTaps {
  std::vector<int32_t> index;
  std::vector<float> frac;  // weight of index + 1, float32 as OpenCV computes it
};

LinearTaps linear_taps(int src_size, int dst_size);

}  // namespace irtrack

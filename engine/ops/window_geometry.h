// Output size and padding of a sliding-window op (Conv, MaxPool) along one axis, from ONNX's
// attributes: explicit pads or auto_pad (SAME_UPPER / SAME_LOWER / VALID), ceil_mode.
#pragma once

#include <cstdint>
#include <string>

namespace irtrack {

struct WindowAxis {
  int64_t in = 0, k = 1, stride = 1, dil = 1, pad_begin = 0, pad_end = 0;
  int64_t out = 0;  // result
};

// Returns false when auto_pad is unknown. out <= 0 means the input is too small.
inline bool window_axis(const std::string& auto_pad, bool ceil_mode, WindowAxis* a) {
  const int64_t span = a->dil * (a->k - 1) + 1;
  if (auto_pad == "SAME_UPPER" || auto_pad == "SAME_LOWER") {
    a->out = (a->in + a->stride - 1) / a->stride;
    const int64_t total = std::max<int64_t>((a->out - 1) * a->stride + span - a->in, 0);
    a->pad_begin = auto_pad == "SAME_UPPER" ? total / 2 : (total + 1) / 2;
    a->pad_end = total - a->pad_begin;
    return true;
  }
  if (auto_pad == "VALID") a->pad_begin = a->pad_end = 0;
  else if (auto_pad != "NOTSET" && !auto_pad.empty()) return false;
  const int64_t num = a->in + a->pad_begin + a->pad_end - span;
  if (num < 0) {
    a->out = 0;
    return true;
  }
  a->out = (ceil_mode ? (num + a->stride - 1) / a->stride : num / a->stride) + 1;
  // With ceil_mode the last window must start inside the input or the leading padding.
  if (ceil_mode && (a->out - 1) * a->stride >= a->in + a->pad_begin) --a->out;
  return true;
}

}  // namespace irtrack

// Output size and padding of a sliding-window op (Conv, MaxPool) along one axis, from ONNX's
// attributes: explicit pads or auto_pad (SAME_UPPER / SAME_LOWER / VALID), ceil_mode.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>

#include "engine/graph/graph.h"
#include "engine/ops/op_support.h"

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

// The 2-D window of a Conv or MaxPool node: strides, dilations and pads (ONNX attributes,
// checked) and auto_pad / ceil_mode applied to input size (ih, iw) and kernel (kh, kw).
// Returns "" or what is wrong.
inline std::string window_2d(const Node& n, int64_t ih, int64_t iw, int64_t kh, int64_t kw, bool ceil_mode,
                             WindowAxis* ah, WindowAxis* aw) {
  const auto st = attr_ints(n, "strides", {1, 1});
  const auto dl = attr_ints(n, "dilations", {1, 1});
  const auto pd = attr_ints(n, "pads", {0, 0, 0, 0});
  if (st.size() != 2 || dl.size() != 2 || pd.size() != 4) return "strides, dilations or pads have the wrong length";
  for (int64_t v : st)
    if (v < 1) return "stride < 1";
  for (int64_t v : dl)
    if (v < 1) return "dilation < 1";
  for (int64_t v : pd)
    if (v < 0) return "negative padding";
  const std::string auto_pad = attr_string(n, "auto_pad", "NOTSET");
  *ah = WindowAxis{ih, kh, st[0], dl[0], pd[0], pd[2]};
  *aw = WindowAxis{iw, kw, st[1], dl[1], pd[1], pd[3]};
  if (!window_axis(auto_pad, ceil_mode, ah) || !window_axis(auto_pad, ceil_mode, aw))
    return "auto_pad '" + auto_pad + "' is not supported";
  return "";
}

}  // namespace irtrack

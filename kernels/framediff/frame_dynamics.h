// Frame-level gray conversion and frame difference, and the start-of-sequence rule.
//
// Gray: BGR 8-bit -> floor((b + g + r) / 3) (the paper's code: channel mean, truncated);
// 8-bit gray passes through; 16-bit raw IR -> 8 bits through a window [lo, hi]:
// trunc(clamp((v - lo) * (255 / (hi - lo)), 0, 255)) in float32 (default window: the full
// 16-bit range, i.e. roughly v / 257).
//
// Frame difference: d1 = |g_t - g_{t-1}|, d2 = |g_t - g_{t-2}|. At the start of a sequence
// the missing history is the oldest frame available: frame 0 uses g_0 for both (d1 = d2 = 0),
// frame 1 uses g_0 for t-2 (d2 = d1). So every frame, from the first, gets an input.
#pragma once

#include <cstdint>
#include <vector>

#include "kernels/common/plane.h"
#include "kernels/framediff/dynamics_rows.h"

namespace irtrack {

enum class PixelFormat { kGray8, kBgr8, kGray16 };

// A source frame; `stride_bytes` between rows.
struct FrameView {
  const void* data = nullptr;
  int width = 0, height = 0;
  ptrdiff_t stride_bytes = 0;
  PixelFormat format = PixelFormat::kGray8;
};

struct Gray16Window {
  uint16_t lo = 0, hi = 65535;
};

// `table` null: the active ISA's kernels.
Status convert_to_gray(const FrameView& src, Plane8 dst, const Gray16Window& window = {},
                       const DynamicsRowTable* table = nullptr);

Status frame_difference(ConstPlane8 cur, ConstPlane8 prev, ConstPlane8 prev2, Plane8 d1, Plane8 d2,
                        const DynamicsRowTable* table = nullptr);

// The last two gray frames of a sequence (owned copies), with the start rule above.
class FrameHistory {
 public:
  void reset() { count_ = 0; }
  // Call after the current frame's input is built: it becomes t-1.
  Status push(ConstPlane8 gray);
  // History views for the frame about to be processed (`cur` itself before any push).
  ConstPlane8 prev(ConstPlane8 cur) const;
  ConstPlane8 prev2(ConstPlane8 cur) const;
  int frames_seen() const { return count_; }

 private:
  std::vector<uint8_t> buf_[2];  // buf_[newest_] is t-1
  int newest_ = 0;
  int width_ = 0, height_ = 0;
  int count_ = 0;
  ConstPlane8 view(int k) const;
};

}  // namespace irtrack

// Frame-level gray conversion, frame difference and history (see frame_dynamics.h).
#include "kernels/framediff/frame_dynamics.h"

#include <cstring>

namespace irtrack {

Status convert_to_gray(const FrameView& src, Plane8 dst, const Gray16Window& window,
                       const DynamicsRowTable* table) {
  const DynamicsRowTable& t = table ? *table : dynamics_rows();
  const int bpp = src.format == PixelFormat::kBgr8 ? 3 : (src.format == PixelFormat::kGray16 ? 2 : 1);
  if (src.data == nullptr) return Status::Error("gray: null source frame");
  if (src.width <= 0 || src.height <= 0) return Status::Error("gray: empty source frame");
  if (src.stride_bytes < static_cast<ptrdiff_t>(src.width) * bpp)
    return Status::Error("gray: source stride " + std::to_string(src.stride_bytes) +
                         " bytes is smaller than a row");
  if (src.format == PixelFormat::kGray16 && (src.stride_bytes % 2) != 0)
    return Status::Error("gray: 16-bit source stride must be a multiple of 2 bytes");
  IRTRACK_RETURN_IF_ERROR(check_plane(dst, "gray output"));
  if (dst.width != src.width || dst.height != src.height)
    return Status::Error("gray: output size differs from the frame");
  if (src.format == PixelFormat::kGray16 && window.hi <= window.lo)
    return Status::Error("gray: 16-bit window needs hi > lo");
  const float scale = 255.0f / static_cast<float>(window.hi - window.lo);
  const auto* base = static_cast<const uint8_t*>(src.data);
  for (int y = 0; y < src.height; ++y) {
    const uint8_t* row = base + static_cast<ptrdiff_t>(y) * src.stride_bytes;
    switch (src.format) {
      case PixelFormat::kGray8: std::memcpy(dst.row(y), row, static_cast<size_t>(src.width)); break;
      case PixelFormat::kBgr8: t.gray_from_bgr8(row, dst.row(y), static_cast<size_t>(src.width)); break;
      case PixelFormat::kGray16: {
        const auto* row16 = reinterpret_cast<const uint16_t*>(row);
        t.gray_from_u16(row16, dst.row(y), static_cast<size_t>(src.width), window.lo, scale);
        break;
      }
    }
  }
  return Status::Ok();
}

Status frame_difference(ConstPlane8 cur, ConstPlane8 prev, ConstPlane8 prev2, Plane8 d1, Plane8 d2,
                        const DynamicsRowTable* table) {
  IRTRACK_RETURN_IF_ERROR(check_plane(cur, "frame difference: current frame"));
  IRTRACK_RETURN_IF_ERROR(check_plane(prev, "frame difference: previous frame"));
  IRTRACK_RETURN_IF_ERROR(check_plane(prev2, "frame difference: frame t-2"));
  IRTRACK_RETURN_IF_ERROR(check_plane(d1, "frame difference: d1 output"));
  IRTRACK_RETURN_IF_ERROR(check_plane(d2, "frame difference: d2 output"));
  IRTRACK_RETURN_IF_ERROR(check_same_size(cur, prev, "frame difference: t and t-1"));
  IRTRACK_RETURN_IF_ERROR(check_same_size(cur, prev2, "frame difference: t and t-2"));
  IRTRACK_RETURN_IF_ERROR(check_same_size(cur, d1, "frame difference: d1 output"));
  IRTRACK_RETURN_IF_ERROR(check_same_size(cur, d2, "frame difference: d2 output"));
  const DynamicsRowTable& t = table ? *table : dynamics_rows();
  for (int y = 0; y < cur.height; ++y)
    t.abs_diff2(cur.row(y), prev.row(y), prev2.row(y), d1.row(y), d2.row(y),
                static_cast<size_t>(cur.width));
  return Status::Ok();
}

ConstPlane8 FrameHistory::view(int k) const {
  return {buf_[k].data(), width_, height_, width_};
}

Status FrameHistory::push(ConstPlane8 gray) {
  IRTRACK_RETURN_IF_ERROR(check_plane(gray, "frame history"));
  if (count_ > 0 && (gray.width != width_ || gray.height != height_))
    return Status::Error("frame history: frame size changed within a sequence (" +
                         std::to_string(width_) + "x" + std::to_string(height_) + " -> " +
                         std::to_string(gray.width) + "x" + std::to_string(gray.height) + ")");
  width_ = gray.width;
  height_ = gray.height;
  // Before the second push the slot that will be t-2 must still hold frame 0: on the
  // first push both slots get the frame.
  const int slot = count_ == 0 ? newest_ : 1 - newest_;
  const size_t bytes = static_cast<size_t>(width_) * height_;
  for (int k = 0; k < 2; ++k)
    if (buf_[k].size() != bytes) buf_[k].resize(bytes);
  for (int y = 0; y < height_; ++y)
    std::memcpy(buf_[slot].data() + static_cast<size_t>(y) * width_, gray.row(y),
                static_cast<size_t>(width_));
  if (count_ == 0) {
    buf_[1 - slot] = buf_[slot];
  }
  newest_ = slot;
  ++count_;
  return Status::Ok();
}

ConstPlane8 FrameHistory::prev(ConstPlane8 cur) const { return count_ == 0 ? cur : view(newest_); }

ConstPlane8 FrameHistory::prev2(ConstPlane8 cur) const {
  if (count_ == 0) return cur;
  return view(1 - newest_);
}

}  // namespace irtrack

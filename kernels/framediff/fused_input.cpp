// Fused detector input (see fused_input.h).
#include "kernels/framediff/fused_input.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "kernels/common/linear_taps.h"
#include "kernels/framediff/frame_dynamics.h"

namespace irtrack {
namespace {

constexpr int kCoefBits = 11;
constexpr int kCoefOne = 1 << kCoefBits;

// cv::resize INTER_LINEAR taps with the weights in OpenCV's 11-bit fixed point.
void linear_taps_fixed(int src_size, int dst_size, std::vector<int32_t>* s, std::vector<int32_t>* w) {
  const LinearTaps t = linear_taps(src_size, dst_size);
  *s = t.index;
  w->resize(t.frac.size());
  for (size_t d = 0; d < t.frac.size(); ++d) (*w)[d] = static_cast<int32_t>(std::lrint(t.frac[d] * kCoefOne));
}

}  // namespace

void FusedInputBuilder::prepare_geometry(int frame_w, int frame_h, const InputLayout& layout) {
  const int key[4] = {frame_w, frame_h, layout.width, layout.height};
  if (std::equal(key, key + 4, geom_key_)) return;
  std::copy(key, key + 4, geom_key_);
  make_letterbox(frame_w, frame_h, layout.width, layout.height, &lb_);
  linear_taps_fixed(frame_w, lb_.scaled_w, &sx_, &wx_);
  linear_taps_fixed(frame_h, lb_.scaled_h, &sy_, &wy_);
  for (auto& r : row_) r.resize(static_cast<size_t>(layout.width));
}

void FusedInputBuilder::resample_row(Source kind, const ConstPlane8 planes[3], int plane,
                                     int scaled_y, uint8_t* out) const {
  const int y0 = sy_[scaled_y];
  const int y1 = std::min(y0 + 1, planes[0].height - 1);
  const int32_t wy = wy_[scaled_y];
  // Source value at (x, y) of plane `plane`; frame-difference planes are formed per tap.
  auto at = [&](int x, int y) -> int32_t {
    if (kind == Source::kPlanes) return planes[plane].row(y)[x];
    const int32_t c = planes[0].row(y)[x];
    if (plane == 0) return c;
    const int32_t p = planes[plane].row(y)[x];
    return c > p ? c - p : p - c;
  };
  for (int x = 0; x < lb_.scaled_w; ++x) {
    const int x0 = sx_[x];
    const int x1 = std::min(x0 + 1, planes[0].width - 1);
    const int32_t wx = wx_[x];
    const int64_t v = static_cast<int64_t>(at(x0, y0)) * (kCoefOne - wx) * (kCoefOne - wy) +
                      static_cast<int64_t>(at(x1, y0)) * wx * (kCoefOne - wy) +
                      static_cast<int64_t>(at(x0, y1)) * (kCoefOne - wx) * wy +
                      static_cast<int64_t>(at(x1, y1)) * wx * wy;
    out[lb_.pad_left + x] = static_cast<uint8_t>((v + (1 << (2 * kCoefBits - 1))) >> (2 * kCoefBits));
  }
}

Status FusedInputBuilder::run(Source kind, const ConstPlane8 planes[3], const InputLayout& layout,
                              float* tensor) {
  static const char* kNames[3] = {"fused input: plane 0", "fused input: plane 1", "fused input: plane 2"};
  for (int k = 0; k < 3; ++k) {
    IRTRACK_RETURN_IF_ERROR(check_plane(planes[k], kNames[k]));
    IRTRACK_RETURN_IF_ERROR(check_same_size(planes[0], planes[k], kNames[k]));
  }
  if (tensor == nullptr) return Status::Error("fused input: null output tensor");
  if (layout.width <= 0 || layout.height <= 0) return Status::Error("fused input: empty input size");
  bool seen[3] = {false, false, false};
  for (int c = 0; c < 3; ++c) {
    const int s = layout.source_of_channel[c];
    if (s < 0 || s > 2 || seen[s])
      return Status::Error("fused input: source_of_channel must be a permutation of 0, 1, 2");
    seen[s] = true;
    if (!(layout.std[c] != 0.0f) || !std::isfinite(layout.std[c]) || !std::isfinite(layout.mean[c]))
      return Status::Error("fused input: mean/std must be finite and std non-zero");
  }
  const DynamicsRowTable& rows = rows_ ? *rows_ : dynamics_rows();
  const size_t w = static_cast<size_t>(layout.width);
  const size_t plane_size = w * static_cast<size_t>(layout.height);
  float* dst_of_source[3];
  for (int c = 0; c < 3; ++c) dst_of_source[layout.source_of_channel[c]] = tensor + c * plane_size;

  if (planes[0].width == layout.width && planes[0].height == layout.height) {
    // Same size: no resampling; one pass over each row.
    for (int y = 0; y < layout.height; ++y) {
      const size_t off = static_cast<size_t>(y) * w;
      if (kind == Source::kFrameDiff) {
        float* const out[3] = {dst_of_source[0] + off, dst_of_source[1] + off, dst_of_source[2] + off};
        rows.fd_normalize3(planes[0].row(y), planes[1].row(y), planes[2].row(y), out, w,
                           layout.mean, layout.std);
      } else {
        for (int s = 0; s < 3; ++s)
          rows.normalize_u8(planes[s].row(y), dst_of_source[s] + off, w, layout.mean[s], layout.std[s]);
      }
    }
    return Status::Ok();
  }

  prepare_geometry(planes[0].width, planes[0].height, layout);
  for (int y = 0; y < layout.height; ++y) {
    const int sy = y - lb_.pad_top;
    const bool inside = sy >= 0 && sy < lb_.scaled_h;
    for (int s = 0; s < 3; ++s) {
      uint8_t* r = row_[s].data();
      std::memset(r, layout.pad_value, w);
      if (inside) resample_row(kind, planes, s, sy, r);
      rows.normalize_u8(r, dst_of_source[s] + static_cast<size_t>(y) * w, w, layout.mean[s],
                        layout.std[s]);
    }
  }
  return Status::Ok();
}

Status FusedInputBuilder::build(const ConstPlane8 planes[3], const InputLayout& layout, float* tensor) {
  return run(Source::kPlanes, planes, layout, tensor);
}

Status FusedInputBuilder::build_fd(ConstPlane8 cur, ConstPlane8 prev, ConstPlane8 prev2,
                                   const InputLayout& layout, float* tensor) {
  const ConstPlane8 planes[3] = {cur, prev, prev2};
  return run(Source::kFrameDiff, planes, layout, tensor);
}

}  // namespace irtrack

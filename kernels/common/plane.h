// PlaneView: a borrowed 2-D array (row stride in elements), the image type of the kernels.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "kernels/common/status.h"

namespace irtrack {

template <class T>
struct PlaneView {
  T* data = nullptr;
  int width = 0;
  int height = 0;
  ptrdiff_t stride = 0;  // elements between row starts (>= width)

  T* row(int y) const { return data + static_cast<ptrdiff_t>(y) * stride; }
};

using ConstPlane8 = PlaneView<const uint8_t>;
using Plane8 = PlaneView<uint8_t>;

inline ConstPlane8 as_const(const Plane8& p) { return {p.data, p.width, p.height, p.stride}; }

// Names the plane in the message: "<what>: ...".
template <class T>
Status check_plane(const PlaneView<T>& p, const char* what, int elements_per_pixel = 1) {
  if (p.data == nullptr) return Status::Error(std::string(what) + ": null image");
  if (p.width <= 0 || p.height <= 0)
    return Status::Error(std::string(what) + ": empty image (" + std::to_string(p.width) + "x" +
                         std::to_string(p.height) + ")");
  if (p.stride < static_cast<ptrdiff_t>(p.width) * elements_per_pixel)
    return Status::Error(std::string(what) + ": row stride " + std::to_string(p.stride) +
                         " is smaller than the row (" +
                         std::to_string(p.width * elements_per_pixel) + ")");
  return Status::Ok();
}

template <class A, class B>
Status check_same_size(const PlaneView<A>& a, const PlaneView<B>& b, const char* what) {
  if (a.width != b.width || a.height != b.height)
    return Status::Error(std::string(what) + ": sizes differ (" + std::to_string(a.width) + "x" +
                         std::to_string(a.height) + " vs " + std::to_string(b.width) + "x" +
                         std::to_string(b.height) + ")");
  return Status::Ok();
}

}  // namespace irtrack

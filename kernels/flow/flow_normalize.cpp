// Flow component -> uint8 map (see flow_normalize.h).
#include "kernels/flow/flow_normalize.h"

#include <cfloat>
#include <cmath>
#include <string>

namespace irtrack {

Status normalize_flow_to_u8(PlaneView<const float> component, Plane8 out, const FarnebackRowTable* rows) {
  IRTRACK_RETURN_IF_ERROR(check_plane(component, "flow normalisation: input"));
  IRTRACK_RETURN_IF_ERROR(check_plane(out, "flow normalisation: output"));
  IRTRACK_RETURN_IF_ERROR(check_same_size(component, out, "flow normalisation"));
  const FarnebackRowTable& t = rows ? *rows : farneback_rows();
  float lo = INFINITY, hi = -INFINITY;
  for (int y = 0; y < component.height; ++y) {
    const float* r = component.row(y);
    // NaN would slip through min/max (fmin ignores it) and has no uint8 value.
    for (int x = 0; x < component.width; ++x)
      if (!std::isfinite(r[x]))
        return Status::Error("flow normalisation: non-finite value at (" + std::to_string(x) + ", " +
                             std::to_string(y) + ")");
    t.minmax(r, component.width, &lo, &hi);
  }
  const double range = static_cast<double>(hi) - lo;
  const double a = range > DBL_EPSILON ? 255.0 / range : 0.0;
  const double b = -static_cast<double>(lo) * a;
  for (int y = 0; y < component.height; ++y)
    t.scale_to_u8(component.row(y), out.row(y), component.width, static_cast<float>(a), static_cast<float>(b));
  return Status::Ok();
}

}  // namespace irtrack

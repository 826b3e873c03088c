// Min-max normalisation of a flow component to a uint8 map, as the paper's code does it:
// cv2.normalize(c, None, 0, 255, cv2.NORM_MINMAX) followed by .astype(np.uint8), i.e.
// a = 255 / (max - min) (0 when max - min <= DBL_EPSILON), b = -min * a, then
// trunc(c * a + b) in float32. A constant component maps to 0 everywhere.
#pragma once

#include "kernels/common/plane.h"
#include "kernels/flow/farneback_rows.h"

namespace irtrack {

Status normalize_flow_to_u8(PlaneView<const float> component, Plane8 out,
                            const FarnebackRowTable* rows = nullptr);

}  // namespace irtrack

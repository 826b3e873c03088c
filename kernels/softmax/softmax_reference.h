// Softmax over one axis, scalar reference, float32. The tensor is viewed as
// [outer, axis, inner]; each of the outer*inner vectors is y = e^(x - max) / sum, the sum taken
// in axis order (the order any vectorised version keeps, across vectors, to stay bit-identical),
// e^x from exp_poly.h.
#pragma once

#include <cstdint>

namespace irtrack {

// Vectors [begin, end) of the outer*inner vectors (vector v = (v / inner, v % inner)).
void softmax_reference(const float* x, float* y, int64_t outer, int64_t axis, int64_t inner, int64_t begin,
                       int64_t end);

}  // namespace irtrack

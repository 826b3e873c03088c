// Softmax reference (see softmax_reference.h).
#include "kernels/softmax/softmax_reference.h"

#include <cmath>

#include "kernels/eltwise/exp_poly.h"

namespace irtrack {

void softmax_reference(const float* x, float* y, int64_t outer, int64_t axis, int64_t inner, int64_t begin,
                       int64_t end) {
  (void)outer;
  for (int64_t v = begin; v < end; ++v) {
    const int64_t o = v / inner, i = v % inner;
    const float* xv = x + o * axis * inner + i;
    float* yv = y + o * axis * inner + i;
    float m = xv[0];
    for (int64_t k = 1; k < axis; ++k) m = std::fmax(m, xv[k * inner]);
    float sum = 0.0f;
    for (int64_t k = 0; k < axis; ++k) {
      const float e = exp_poly(xv[k * inner] - m);
      yv[k * inner] = e;
      sum += e;
    }
    for (int64_t k = 0; k < axis; ++k) yv[k * inner] /= sum;
  }
}

}  // namespace irtrack

// Activations (see activation_reference.h).
#include "kernels/eltwise/activation_reference.h"

namespace irtrack {

void activation_reference(Activation a, const float* src, float* dst, size_t n) {
  for (size_t i = 0; i < n; ++i) dst[i] = activate_ref(a, src[i]);
}

}  // namespace irtrack

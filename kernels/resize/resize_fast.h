// Fast 2-D resize with xsimd, compiled per ISA, bit-identical to resize2d_reference. The
// reference interpolates horizontally inside every output pixel; here each input row's
// horizontal interpolation w0*r[i0] + w1*r[i1] is made once per plane and kept in one of two
// row slots while consecutive output rows read it (an upsampling by f reads each input row
// for about 2f output rows), and each output row is then h0*H(r0) + h1*H(r1) in vectors: the
// reference's operations in its order, so the same bits. Nearest output rows repeat the row
// above when they read the same input row.
#pragma once

#include <cstdint>

#include "kernels/common/isa.h"
#include "kernels/resize/resize_reference.h"

namespace irtrack {

struct ResizeFastTable {
  const char* isa;
  // The arguments of resize2d_reference plus `scratch`: resize_fast_scratch_floats(ow) floats.
  void (*resize2d)(bool linear, const ResizeAxisTaps& th, const ResizeAxisTaps& tw, const float* x, int64_t ih,
                   int64_t iw, float* y, int64_t plane_begin, int64_t plane_end, float* scratch);
};

// Null for the scalar ISA (the reference is the scalar kernel).
const ResizeFastTable* resize_fast_table(Isa isa);

inline int64_t resize_fast_scratch_floats(int64_t ow) { return 2 * ow; }

}  // namespace irtrack

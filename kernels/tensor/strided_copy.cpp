// Strided gather-copy (see strided_copy.h).
#include "kernels/tensor/strided_copy.h"

#include <cstring>

namespace irtrack {

void strided_copy_rows(size_t es, const NdShape& dims, const uint8_t* src, const int64_t* ss, uint8_t* dst,
                       int64_t row_begin, int64_t row_end) {
  if (dims.rank == 0) {
    if (row_begin == 0 && row_end > 0) std::memcpy(dst, src, es);
    return;
  }
  const int r = dims.rank;
  const int64_t inner = dims.d[r - 1], inner_stride = ss[r - 1];
  for (int64_t row = row_begin; row < row_end; ++row) {
    // Decompose the row number into the outer multi-index.
    int64_t rem = row, off = 0;
    for (int j = r - 2; j >= 0; --j) {
      const int64_t k = rem % dims.d[j];
      rem /= dims.d[j];
      off += k * ss[j];
    }
    const uint8_t* s = src + off * static_cast<int64_t>(es);
    uint8_t* o = dst + row * inner * static_cast<int64_t>(es);
    if (inner_stride == 1) {
      std::memcpy(o, s, static_cast<size_t>(inner) * es);
    } else {
      for (int64_t i = 0; i < inner; ++i)
        std::memcpy(o + i * static_cast<int64_t>(es), s + i * inner_stride * static_cast<int64_t>(es), es);
    }
  }
}

void strided_copy(size_t es, const NdShape& dims, const uint8_t* src, const int64_t* ss, uint8_t* dst) {
  if (dims.count() == 0) return;
  int64_t rows = 1;
  for (int j = 0; j + 1 < dims.rank; ++j) rows *= dims.d[j];
  strided_copy_rows(es, dims, src, ss, dst, 0, dims.rank == 0 ? 1 : rows);
}

}  // namespace irtrack

// Strided gather-copy (see strided_copy.h).
#include "kernels/tensor/strided_copy.h"

#include <algorithm>
#include <cstring>

namespace irtrack {

namespace {

// Source offset (in elements) of the first element of dst row `row`.
int64_t row_offset(const NdShape& dims, const int64_t* ss, int64_t row) {
  int64_t rem = row, off = 0;
  for (int j = dims.rank - 2; j >= 0; --j) {
    const int64_t k = rem % dims.d[j];
    rem /= dims.d[j];
    off += k * ss[j];
  }
  return off;
}

// 4-byte elements whose dst rows read the source with a stride (a transpose of the last two
// axes and the like): tiles of up to kTile rows x kTile columns, rows that differ only in
// the second-to-last index, column by column — the tile's reads of one column are the rows'
// neighbouring source elements, so each source cache line is used while it is in cache.
constexpr int64_t kTile = 16;
void strided_rows_4byte(const NdShape& dims, const uint8_t* src, const int64_t* ss, uint8_t* dst, int64_t row_begin,
                        int64_t row_end) {
  const int r = dims.rank;
  const int64_t inner = dims.d[r - 1], inner_stride = ss[r - 1];
  const int64_t axis_len = r >= 2 ? dims.d[r - 2] : 1, axis_stride = r >= 2 ? ss[r - 2] : 0;
  for (int64_t row = row_begin; row < row_end;) {
    const int64_t rows = std::min({kTile, axis_len - row % axis_len, row_end - row});
    const uint8_t* s = src + row_offset(dims, ss, row) * 4;
    uint8_t* o = dst + row * inner * 4;
    for (int64_t c0 = 0; c0 < inner; c0 += kTile) {
      const int64_t c1 = std::min(inner, c0 + kTile);
      for (int64_t c = c0; c < c1; ++c)
        for (int64_t i = 0; i < rows; ++i) std::memcpy(o + (i * inner + c) * 4, s + (i * axis_stride + c * inner_stride) * 4, 4);
    }
    row += rows;
  }
}

}  // namespace

void strided_copy_rows(size_t es, const NdShape& dims, const uint8_t* src, const int64_t* ss, uint8_t* dst,
                       int64_t row_begin, int64_t row_end) {
  if (dims.rank == 0) {
    if (row_begin == 0 && row_end > 0) std::memcpy(dst, src, es);
    return;
  }
  const int r = dims.rank;
  const int64_t inner = dims.d[r - 1], inner_stride = ss[r - 1];
  if (es == 4 && inner_stride != 1) {
    strided_rows_4byte(dims, src, ss, dst, row_begin, row_end);
    return;
  }
  for (int64_t row = row_begin; row < row_end; ++row) {
    const uint8_t* s = src + row_offset(dims, ss, row) * static_cast<int64_t>(es);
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

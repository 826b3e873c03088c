// NumPy .npy files (format 1.0/2.0/3.0 headers): the tensor exchange format of the tools.
// Little-endian, C order. The reader accepts the dtypes below and rejects everything else
// (big-endian, Fortran order, object arrays, truncated data) with a message naming the file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "kernels/common/status.h"

namespace irtrack {

enum class NpyDtype { kUint8, kInt8, kUint16, kInt16, kInt32, kInt64, kFloat32, kFloat64 };

size_t npy_dtype_size(NpyDtype dtype);
const char* npy_dtype_name(NpyDtype dtype);  // "uint8", "float32", ...

struct NpyArray {
  NpyDtype dtype = NpyDtype::kFloat32;
  std::vector<int64_t> shape;
  std::vector<uint8_t> data;  // element bytes, little-endian, C order
  size_t count() const;
};

// Writes `data` with the given shape to PATH (through PATH.tmp, so a failure never leaves a
// truncated file in place).
Status write_npy(const std::string& path, NpyDtype dtype, const std::vector<int64_t>& shape, const void* data);

Status parse_npy(const std::string& bytes, const std::string& what, NpyArray* out);
Status read_npy(const std::string& path, NpyArray* out);

}  // namespace irtrack

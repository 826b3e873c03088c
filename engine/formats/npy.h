// NumPy .npy files (format 1.0): the tensor exchange format of the tools. Little-endian,
// C order; dtypes uint8, float32 (the ones the tools write).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "kernels/common/status.h"

namespace irtrack {

enum class NpyDtype { kUint8, kFloat32 };

// Writes `data` with the given shape to PATH (through PATH.tmp, so a failure never leaves a
// truncated file in place).
Status write_npy(const std::string& path, NpyDtype dtype, const std::vector<int64_t>& shape, const void* data);

}  // namespace irtrack

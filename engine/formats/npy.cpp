// .npy writer (see npy.h).
#include "engine/formats/npy.h"

#include <cstring>

#include "engine/formats/json_file.h"

namespace irtrack {

Status write_npy(const std::string& path, NpyDtype dtype, const std::vector<int64_t>& shape, const void* data) {
  std::string dict = "{'descr': '";
  dict += dtype == NpyDtype::kUint8 ? "|u1" : "<f4";
  dict += "', 'fortran_order': False, 'shape': (";
  size_t count = 1;
  for (size_t i = 0; i < shape.size(); ++i) {
    if (shape[i] < 0) return Status::Error(path + ": negative dimension");
    dict += std::to_string(shape[i]);
    if (shape.size() == 1 || i + 1 < shape.size()) dict += ",";
    if (i + 1 < shape.size()) dict += " ";
    count *= static_cast<size_t>(shape[i]);
  }
  dict += "), }";
  // Magic (6) + version (2) + header length (2) + dict, padded with spaces to a multiple of
  // 64 and ended by a newline.
  const size_t unpadded = 10 + dict.size() + 1;
  dict.append((64 - unpadded % 64) % 64, ' ');
  dict += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(dict.size() & 0xff);
  out += static_cast<char>((dict.size() >> 8) & 0xff);
  out += dict;
  const size_t bytes = count * (dtype == NpyDtype::kUint8 ? 1 : 4);
  out.append(static_cast<const char*>(data), bytes);
  return write_text_file_atomic(path, out);
}

}  // namespace irtrack

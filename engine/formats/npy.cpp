// .npy reader and writer (see npy.h).
#include "engine/formats/npy.h"

#include <cstddef>
#include <cstring>
#include <limits>

#include "engine/io/file_io.h"

namespace irtrack {
namespace {

struct DtypeInfo {
  NpyDtype dtype;
  const char* descr;  // numpy's little-endian descr
  const char* name;
  size_t size;
};
const DtypeInfo kDtypes[] = {
    {NpyDtype::kUint8, "|u1", "uint8", 1},     {NpyDtype::kInt8, "|i1", "int8", 1},
    {NpyDtype::kUint16, "<u2", "uint16", 2},   {NpyDtype::kInt16, "<i2", "int16", 2},
    {NpyDtype::kInt32, "<i4", "int32", 4},     {NpyDtype::kInt64, "<i8", "int64", 8},
    {NpyDtype::kFloat32, "<f4", "float32", 4}, {NpyDtype::kFloat64, "<f8", "float64", 8},
};
const DtypeInfo& info(NpyDtype d) {
  for (const auto& i : kDtypes)
    if (i.dtype == d) return i;
  return kDtypes[0];
}

// The value text of `key` in the header dict: "'descr': '<f4', ..." -> "'<f4'".
bool dict_value(const std::string& h, const std::string& key, std::string* out) {
  const size_t k = h.find("'" + key + "'");
  if (k == std::string::npos) return false;
  size_t p = h.find(':', k);
  if (p == std::string::npos) return false;
  ++p;
  while (p < h.size() && h[p] == ' ') ++p;
  size_t e = p;
  if (p < h.size() && h[p] == '(') {
    e = h.find(')', p);
    if (e == std::string::npos) return false;
    ++e;
  } else if (p < h.size() && (h[p] == '\'' || h[p] == '"')) {
    e = h.find(h[p], p + 1);
    if (e == std::string::npos) return false;
    ++e;
  } else {
    while (e < h.size() && h[e] != ',' && h[e] != '}') ++e;
  }
  *out = h.substr(p, e - p);
  return true;
}

}  // namespace

size_t npy_dtype_size(NpyDtype dtype) { return info(dtype).size; }
const char* npy_dtype_name(NpyDtype dtype) { return info(dtype).name; }

size_t NpyArray::count() const {
  size_t n = 1;
  for (int64_t d : shape) n *= static_cast<size_t>(d);
  return n;
}

Status write_npy(const std::string& path, NpyDtype dtype, const std::vector<int64_t>& shape, const void* data) {
  std::string dict = std::string("{'descr': '") + info(dtype).descr + "', 'fortran_order': False, 'shape': (";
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
  out.append(static_cast<const char*>(data), count * info(dtype).size);
  return write_text_file_atomic(path, out);
}

Status parse_npy(const std::string& b, const std::string& what, NpyArray* out) {
  if (b.size() < 10 || std::memcmp(b.data(), "\x93NUMPY", 6) != 0)
    return Status::Error(what + ": not a .npy file (bad magic)");
  const int major = static_cast<uint8_t>(b[6]);
  size_t header_len, header_at;
  if (major == 1) {
    header_len = static_cast<uint8_t>(b[8]) | (static_cast<size_t>(static_cast<uint8_t>(b[9])) << 8);
    header_at = 10;
  } else if (major == 2 || major == 3) {
    if (b.size() < 12) return Status::Error(what + ": truncated .npy header");
    header_len = 0;
    for (int i = 0; i < 4; ++i) header_len |= static_cast<size_t>(static_cast<uint8_t>(b[8 + i])) << (8 * i);
    header_at = 12;
  } else {
    return Status::Error(what + ": unsupported .npy version " + std::to_string(major));
  }
  if (header_len > b.size() - header_at) return Status::Error(what + ": truncated .npy header");
  const std::string h = b.substr(header_at, header_len);
  std::string descr, fortran, shape;
  if (!dict_value(h, "descr", &descr) || !dict_value(h, "fortran_order", &fortran) || !dict_value(h, "shape", &shape))
    return Status::Error(what + ": malformed .npy header (needs descr, fortran_order, shape)");
  if (fortran != "False") return Status::Error(what + ": Fortran-order arrays are not supported");
  if (descr.size() < 2) return Status::Error(what + ": malformed dtype");
  descr = descr.substr(1, descr.size() - 2);
  bool found = false;
  for (const auto& i : kDtypes)
    if (descr == i.descr || (i.size == 1 && descr == std::string("<") + (i.descr + 1))) {
      out->dtype = i.dtype;
      found = true;
    }
  if (!found) return Status::Error(what + ": unsupported dtype '" + descr + "' (need little-endian ints or floats)");
  if (shape.size() < 2 || shape.front() != '(' || shape.back() != ')') return Status::Error(what + ": malformed shape");
  out->shape.clear();
  size_t count = 1;
  std::string dims = shape.substr(1, shape.size() - 2);
  size_t p = 0;
  while (p < dims.size()) {
    while (p < dims.size() && (dims[p] == ' ' || dims[p] == ',')) ++p;
    if (p >= dims.size()) break;
    size_t e = p;
    while (e < dims.size() && dims[e] >= '0' && dims[e] <= '9') ++e;
    if (e == p || e - p > 12) return Status::Error(what + ": malformed shape '" + shape + "'");
    const int64_t d = std::stoll(dims.substr(p, e - p));
    if (d > 0 && count > std::numeric_limits<size_t>::max() / 16 / static_cast<size_t>(d))
      return Status::Error(what + ": shape too large");
    out->shape.push_back(d);
    count *= static_cast<size_t>(d);
    p = e;
  }
  const size_t bytes = count * info(out->dtype).size;
  const size_t data_at = header_at + header_len;
  if (b.size() - data_at != bytes)
    return Status::Error(what + ": data holds " + std::to_string(b.size() - data_at) + " bytes, the shape needs " +
                         std::to_string(bytes));
  out->data.assign(b.begin() + static_cast<ptrdiff_t>(data_at), b.end());
  return Status::Ok();
}

Status read_npy(const std::string& path, NpyArray* out) {
  std::string bytes;
  IRTRACK_RETURN_IF_ERROR(read_text_file(path, &bytes));
  return parse_npy(bytes, path, out);
}

}  // namespace irtrack

// The irtrack model file (.irm): a versioned header, a checksum, a serialised graph and the
// constant payloads, each 64-byte aligned so kernels can use them in place.
//
// Layout (little-endian):
//   [0, 64)   header: magic "IRTRKMDL", u32 version (1), u32 header bytes (64), u64 file bytes,
//             u64 checksum (FNV-1a 64 of every byte after the header), u64 graph offset,
//             u64 graph bytes, u64 data offset, u64 data bytes
//   graph     tensors (name, dtype, kind, shape, data offset + bytes), nodes (op, name,
//             inputs, outputs, attributes), graph inputs and outputs, metadata key/values
//   data      constants, each at a 64-byte aligned offset
// Loading maps the file (or reads it once) and points constant tensors into it: no
// per-tensor allocation. Every field is bounds-checked: a truncated, bit-flipped or
// wrong-version file is an error naming the problem, never a crash.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "engine/graph/graph.h"
#include "kernels/common/status.h"

namespace irtrack {

constexpr uint32_t kModelFormatVersion = 1;
constexpr size_t kModelAlignment = 64;

// Serialises `graph` (constants from their `data`/`bytes`) into a model file image.
Status serialize_model(const Graph& graph, std::string* out);
// Writes the image to PATH (through PATH.tmp, so a failed write never replaces a good file).
Status write_model_file(const Graph& graph, const std::string& path);

uint64_t fnv1a64(const uint8_t* data, size_t n);

class ModelFile {
 public:
  ModelFile() = default;
  ~ModelFile();
  ModelFile(const ModelFile&) = delete;
  ModelFile& operator=(const ModelFile&) = delete;

  Status open(const std::string& path);
  // Parses an image already in memory; `bytes` must outlive this object.
  Status open_bytes(const uint8_t* bytes, size_t size, const std::string& what);

  const Graph& graph() const { return graph_; }
  size_t file_bytes() const { return size_; }

 private:
  void release();
  Graph graph_;
  void* map_ = nullptr;
  size_t size_ = 0;
};

}  // namespace irtrack

// Model file writer and loader (see model_file.h).
#include "engine/model/model_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "engine/io/file_io.h"

namespace irtrack {
namespace {

constexpr char kMagic[8] = {'I', 'R', 'T', 'R', 'K', 'M', 'D', 'L'};
constexpr size_t kHeaderBytes = 64;
constexpr uint32_t kMaxRank = 8;
constexpr uint32_t kMaxCount = 1u << 24;  // tensors, nodes, list lengths: far above any model

struct Header {
  char magic[8];
  uint32_t version, header_bytes;
  uint64_t file_bytes, checksum, graph_offset, graph_bytes, data_offset, data_bytes;
};
static_assert(sizeof(Header) <= kHeaderBytes, "header fits its 64 bytes");

size_t align_up(size_t v) { return (v + kModelAlignment - 1) / kModelAlignment * kModelAlignment; }

class Writer {
 public:
  std::string bytes;
  template <class T>
  void pod(T v) {
    bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void str(const std::string& s) {
    pod<uint32_t>(static_cast<uint32_t>(s.size()));
    bytes += s;
  }
};

// Bounds-checked reads: the first failure sticks and names the field.
class Reader {
 public:
  Reader(const uint8_t* p, size_t n) : p_(p), n_(n) {}
  template <class T>
  bool pod(T* v, const char* what) {
    if (!ok_) return false;
    if (n_ - at_ < sizeof(T)) return fail(what);
    std::memcpy(v, p_ + at_, sizeof(T));
    at_ += sizeof(T);
    return true;
  }
  // A count of items each at least `min_bytes` long: more than the bytes left can hold is
  // corrupt (and must not become a huge allocation before the reads fail).
  bool count(uint32_t* v, const char* what, size_t min_bytes = 1) {
    if (!pod(v, what)) return false;
    if (*v > kMaxCount || *v > (n_ - at_) / min_bytes) return fail(what);
    return true;
  }
  bool str(std::string* s, const char* what) {
    uint32_t len = 0;
    if (!count(&len, what)) return false;
    if (n_ - at_ < len) return fail(what);
    s->assign(reinterpret_cast<const char*>(p_ + at_), len);
    at_ += len;
    return true;
  }
  bool fail(const char* what) {
    if (ok_) error_ = std::string("malformed graph section at byte ") + std::to_string(at_) + " (" + what + ")";
    ok_ = false;
    return false;
  }
  bool ok() const { return ok_; }
  bool done() const { return at_ == n_; }
  const std::string& error() const { return error_; }

 private:
  const uint8_t* p_;
  size_t n_, at_ = 0;
  bool ok_ = true;
  std::string error_;
};

void write_attribute(Writer* w, const Attribute& a) {
  w->pod<uint8_t>(a.kind);
  switch (a.kind) {
    case Attribute::kInt: w->pod<int64_t>(a.i); break;
    case Attribute::kFloat: w->pod<double>(a.f); break;
    case Attribute::kInts:
      w->pod<uint32_t>(static_cast<uint32_t>(a.ints.size()));
      for (int64_t v : a.ints) w->pod<int64_t>(v);
      break;
    case Attribute::kFloats:
      w->pod<uint32_t>(static_cast<uint32_t>(a.floats.size()));
      for (double v : a.floats) w->pod<double>(v);
      break;
    case Attribute::kString: w->str(a.s); break;
  }
}

bool read_attribute(Reader* r, Attribute* a) {
  uint8_t kind = 0;
  if (!r->pod(&kind, "attribute kind")) return false;
  if (kind < Attribute::kInt || kind > Attribute::kString) return r->fail("attribute kind");
  a->kind = static_cast<Attribute::Kind>(kind);
  uint32_t n = 0;
  switch (a->kind) {
    case Attribute::kInt: return r->pod(&a->i, "int attribute");
    case Attribute::kFloat: return r->pod(&a->f, "float attribute");
    case Attribute::kInts:
      if (!r->count(&n, "ints attribute", 8)) return false;
      a->ints.resize(n);
      for (auto& v : a->ints)
        if (!r->pod(&v, "ints attribute")) return false;
      return true;
    case Attribute::kFloats:
      if (!r->count(&n, "floats attribute", 8)) return false;
      a->floats.resize(n);
      for (auto& v : a->floats)
        if (!r->pod(&v, "floats attribute")) return false;
      return true;
    case Attribute::kString: return r->str(&a->s, "string attribute");
  }
  return false;
}

bool read_ids(Reader* r, std::vector<int32_t>* ids, size_t tensor_count, bool allow_missing, const char* what) {
  uint32_t n = 0;
  if (!r->count(&n, what, 4)) return false;
  ids->resize(n);
  for (auto& id : *ids) {
    if (!r->pod(&id, what)) return false;
    if (id < -1 || id >= static_cast<int64_t>(tensor_count) || (id == -1 && !allow_missing)) return r->fail(what);
  }
  return true;
}

}  // namespace

uint64_t fnv1a64(const uint8_t* data, size_t n) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; ++i) {
    h ^= data[i];
    h *= 1099511628211ull;
  }
  return h;
}

Status serialize_model(const Graph& g, std::string* out) {
  Writer w;
  // Constants go to the data section in tensor order, each aligned.
  std::vector<uint64_t> offsets(g.tensors.size(), 0);
  size_t data_bytes = 0;
  for (size_t i = 0; i < g.tensors.size(); ++i) {
    const TensorInfo& t = g.tensors[i];
    if (t.kind != TensorKind::kConstant) continue;
    if (t.shape.size() > kMaxRank) return Status::Error("tensor '" + t.name + "': rank above 8");
    if (static_cast<size_t>(t.count()) * dtype_size(t.dtype) != t.bytes || (t.bytes > 0 && t.data == nullptr))
      return Status::Error("constant '" + t.name + "': byte size does not match its shape");
    data_bytes = align_up(data_bytes);
    offsets[i] = data_bytes;
    data_bytes += t.bytes;
  }
  w.pod<uint32_t>(static_cast<uint32_t>(g.tensors.size()));
  for (size_t i = 0; i < g.tensors.size(); ++i) {
    const TensorInfo& t = g.tensors[i];
    w.str(t.name);
    w.pod<uint8_t>(static_cast<uint8_t>(t.dtype));
    w.pod<uint8_t>(static_cast<uint8_t>(t.kind));
    w.pod<uint32_t>(static_cast<uint32_t>(t.shape.size()));
    for (int64_t d : t.shape) w.pod<int64_t>(d);
    w.pod<uint64_t>(offsets[i]);
    w.pod<uint64_t>(t.kind == TensorKind::kConstant ? t.bytes : 0);
  }
  w.pod<uint32_t>(static_cast<uint32_t>(g.nodes.size()));
  for (const Node& n : g.nodes) {
    w.str(n.op);
    w.str(n.name);
    w.pod<uint32_t>(static_cast<uint32_t>(n.inputs.size()));
    for (int32_t id : n.inputs) w.pod<int32_t>(id);
    w.pod<uint32_t>(static_cast<uint32_t>(n.outputs.size()));
    for (int32_t id : n.outputs) w.pod<int32_t>(id);
    w.pod<uint32_t>(static_cast<uint32_t>(n.attributes.size()));
    for (const auto& kv : n.attributes) {
      w.str(kv.first);
      write_attribute(&w, kv.second);
    }
  }
  for (const auto* ids : {&g.inputs, &g.outputs}) {
    w.pod<uint32_t>(static_cast<uint32_t>(ids->size()));
    for (int32_t id : *ids) w.pod<int32_t>(id);
  }
  w.pod<uint32_t>(static_cast<uint32_t>(g.metadata.size()));
  for (const auto& kv : g.metadata) {
    w.str(kv.first);
    w.str(kv.second);
  }

  Header h{};
  std::memcpy(h.magic, kMagic, 8);
  h.version = kModelFormatVersion;
  h.header_bytes = kHeaderBytes;
  h.graph_offset = kHeaderBytes;
  h.graph_bytes = w.bytes.size();
  h.data_offset = align_up(kHeaderBytes + w.bytes.size());
  h.data_bytes = data_bytes;
  h.file_bytes = h.data_offset + data_bytes;
  out->assign(h.file_bytes, '\0');
  std::memcpy(&(*out)[kHeaderBytes], w.bytes.data(), w.bytes.size());
  for (size_t i = 0; i < g.tensors.size(); ++i) {
    const TensorInfo& t = g.tensors[i];
    if (t.kind == TensorKind::kConstant && t.bytes > 0)
      std::memcpy(&(*out)[h.data_offset + offsets[i]], t.data, t.bytes);
  }
  h.checksum = fnv1a64(reinterpret_cast<const uint8_t*>(out->data()) + kHeaderBytes, out->size() - kHeaderBytes);
  std::memcpy(&(*out)[0], &h, sizeof h);
  return Status::Ok();
}

Status write_model_file(const Graph& graph, const std::string& path) {
  std::string image;
  IRTRACK_RETURN_IF_ERROR(serialize_model(graph, &image));
  return write_text_file_atomic(path, image).prefix("writing model");
}

ModelFile::~ModelFile() { release(); }

void ModelFile::release() {
  if (map_ != nullptr) munmap(map_, size_);
  map_ = nullptr;
  size_ = 0;
  graph_ = Graph();
}

Status ModelFile::open(const std::string& path) {
  release();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::Error(path + ": cannot open (" + std::strerror(errno) + ")");
  struct stat st;
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return Status::Error(path + ": not a regular file");
  }
  const size_t size = static_cast<size_t>(st.st_size);
  if (size < kHeaderBytes) {
    ::close(fd);
    return Status::Error(path + ": truncated model file (" + std::to_string(size) + " bytes, header needs 64)");
  }
  void* map = mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (map == MAP_FAILED) return Status::Error(path + ": cannot map (" + std::strerror(errno) + ")");
  Status s = open_bytes(static_cast<const uint8_t*>(map), size, path);
  if (!s.ok()) {
    munmap(map, size);
    return s;
  }
  map_ = map;
  size_ = size;
  return Status::Ok();
}

Status ModelFile::open_bytes(const uint8_t* b, size_t size, const std::string& what) {
  graph_ = Graph();
  if (size < kHeaderBytes) return Status::Error(what + ": truncated model file (" + std::to_string(size) + " bytes)");
  Header h;
  std::memcpy(&h, b, sizeof h);
  if (std::memcmp(h.magic, kMagic, 8) != 0) return Status::Error(what + ": not an irtrack model file (bad magic)");
  if (h.version != kModelFormatVersion)
    return Status::Error(what + ": model format version " + std::to_string(h.version) + ", this build reads version " +
                         std::to_string(kModelFormatVersion) + " (re-convert the model)");
  if (h.header_bytes != kHeaderBytes) return Status::Error(what + ": bad header size");
  if (h.file_bytes != size)
    return Status::Error(what + ": file is " + std::to_string(size) + " bytes, its header says " +
                         std::to_string(h.file_bytes) + " (truncated or padded)");
  if (fnv1a64(b + kHeaderBytes, size - kHeaderBytes) != h.checksum)
    return Status::Error(what + ": checksum mismatch (the file is corrupt)");
  if (h.graph_offset != kHeaderBytes || h.graph_bytes > size - kHeaderBytes || h.data_offset % kModelAlignment != 0 ||
      h.data_offset < h.graph_offset + h.graph_bytes || h.data_offset > size || h.data_bytes != size - h.data_offset)
    return Status::Error(what + ": inconsistent section table");
  const uint8_t* data = b + h.data_offset;
  Reader r(b + h.graph_offset, h.graph_bytes);
  Graph& g = graph_;
  uint32_t n = 0;
  if (r.count(&n, "tensor count", 26)) {
    g.tensors.resize(n);
    for (uint32_t i = 0; i < n && r.ok(); ++i) {
      TensorInfo& t = g.tensors[i];
      uint8_t dt = 0, kind = 0;
      uint32_t rank = 0;
      uint64_t off = 0, bytes = 0;
      if (!r.str(&t.name, "tensor name") || !r.pod(&dt, "dtype") || !r.pod(&kind, "tensor kind") ||
          !r.pod(&rank, "rank"))
        break;
      if (!dtype_valid(dt) || kind > static_cast<uint8_t>(TensorKind::kConstant) || rank > kMaxRank) {
        r.fail("tensor header");
        break;
      }
      t.dtype = static_cast<DType>(dt);
      t.kind = static_cast<TensorKind>(kind);
      t.shape.resize(rank);
      bool dims_ok = true;
      for (auto& d : t.shape)
        if (!r.pod(&d, "dims") || d < 0 || d > (int64_t(1) << 40)) dims_ok = false;
      if (!dims_ok) {
        r.fail("dims");
        break;
      }
      if (!r.pod(&off, "data offset") || !r.pod(&bytes, "data bytes")) break;
      if (t.kind == TensorKind::kConstant) {
        // count * size must equal bytes without overflow, and lie inside the data section.
        long double want = static_cast<long double>(dtype_size(t.dtype));
        for (int64_t d : t.shape) want *= static_cast<long double>(d);
        if (off % kModelAlignment != 0 || off > h.data_bytes || bytes > h.data_bytes - off ||
            want != static_cast<long double>(bytes)) {
          r.fail("constant data range");
          break;
        }
        t.data = data + off;
        t.bytes = bytes;
      }
    }
  }
  if (r.ok() && r.count(&n, "node count", 20)) {
    g.nodes.resize(n);
    for (uint32_t i = 0; i < n && r.ok(); ++i) {
      Node& node = g.nodes[i];
      if (!r.str(&node.op, "op") || !r.str(&node.name, "node name") ||
          !read_ids(&r, &node.inputs, g.tensors.size(), true, "node inputs") ||
          !read_ids(&r, &node.outputs, g.tensors.size(), false, "node outputs"))
        break;
      uint32_t na = 0;
      if (!r.count(&na, "attribute count", 5)) break;
      for (uint32_t k = 0; k < na && r.ok(); ++k) {
        std::string key;
        Attribute a;
        if (r.str(&key, "attribute name") && read_attribute(&r, &a)) node.attributes[key] = std::move(a);
      }
    }
  }
  if (r.ok()) read_ids(&r, &g.inputs, g.tensors.size(), false, "graph inputs");
  if (r.ok()) read_ids(&r, &g.outputs, g.tensors.size(), false, "graph outputs");
  if (r.ok() && r.count(&n, "metadata count", 8))
    for (uint32_t k = 0; k < n && r.ok(); ++k) {
      std::string key, value;
      if (r.str(&key, "metadata key") && r.str(&value, "metadata value")) g.metadata[key] = value;
    }
  if (r.ok() && !r.done()) r.fail("trailing bytes");
  if (!r.ok()) {
    graph_ = Graph();
    return Status::Error(what + ": " + r.error());
  }
  return Status::Ok();
}

}  // namespace irtrack

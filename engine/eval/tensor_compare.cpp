// Tensor comparison (see tensor_compare.h).
#include "engine/eval/tensor_compare.h"

#include <cmath>
#include <cstring>
#include <string>

namespace irtrack {
namespace {

// Maps a float's bits to an integer line where adjacent floats differ by 1 (and -0 == +0).
template <class F, class U>
int64_t ordered(F v) {
  U u;
  std::memcpy(&u, &v, sizeof u);
  const U sign = U(1) << (sizeof(U) * 8 - 1);
  return (u & sign) ? -static_cast<int64_t>(u & ~sign) : static_cast<int64_t>(u);
}

template <class T>
double as_double(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return static_cast<double>(v);
}

double load(NpyDtype d, const uint8_t* p) {
  switch (d) {
    case NpyDtype::kUint8: return as_double<uint8_t>(p);
    case NpyDtype::kInt8: return as_double<int8_t>(p);
    case NpyDtype::kUint16: return as_double<uint16_t>(p);
    case NpyDtype::kInt16: return as_double<int16_t>(p);
    case NpyDtype::kInt32: return as_double<int32_t>(p);
    case NpyDtype::kInt64: return as_double<int64_t>(p);
    case NpyDtype::kFloat32: return as_double<float>(p);
    case NpyDtype::kFloat64: return as_double<double>(p);
  }
  return 0;
}

uint64_t ulp_distance(NpyDtype d, const uint8_t* pa, const uint8_t* pb, double a, double b) {
  if (d == NpyDtype::kFloat32 || d == NpyDtype::kFloat64) {
    if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b) ? 0 : UINT64_MAX;
    int64_t ia, ib;
    if (d == NpyDtype::kFloat32) {
      float fa, fb;
      std::memcpy(&fa, pa, 4);
      std::memcpy(&fb, pb, 4);
      ia = ordered<float, uint32_t>(fa);
      ib = ordered<float, uint32_t>(fb);
    } else {
      double da, db;
      std::memcpy(&da, pa, 8);
      std::memcpy(&db, pb, 8);
      ia = ordered<double, uint64_t>(da);
      ib = ordered<double, uint64_t>(db);
    }
    return ia > ib ? static_cast<uint64_t>(ia - ib) : static_cast<uint64_t>(ib - ia);
  }
  return static_cast<uint64_t>(std::fabs(a - b));
}

}  // namespace

Status compare_tensors(const NpyArray& a, const NpyArray& b, TensorDiff* out) {
  if (a.dtype != b.dtype)
    return Status::Error(std::string("dtypes differ: ") + npy_dtype_name(a.dtype) + " vs " + npy_dtype_name(b.dtype));
  if (a.shape != b.shape) return Status::Error("shapes differ");
  TensorDiff d;
  d.count = a.count();
  const size_t es = npy_dtype_size(a.dtype);
  for (size_t i = 0; i < d.count; ++i) {
    const uint8_t* pa = a.data.data() + i * es;
    const uint8_t* pb = b.data.data() + i * es;
    if (std::memcmp(pa, pb, es) == 0) {
      ++d.identical;
      continue;
    }
    const double x = load(a.dtype, pa), y = load(b.dtype, pb);
    const bool nan_pair = std::isnan(x) && std::isnan(y);
    const double diff = nan_pair ? 0.0 : ((std::isnan(x) || std::isnan(y)) ? INFINITY : std::fabs(x - y));
    if (diff > d.max_abs || (std::isnan(diff) && !std::isnan(d.max_abs))) {
      d.max_abs = diff;
      d.worst_index = i;
    }
    const double scale = std::fmax(std::fabs(x), std::fabs(y));
    if (scale > 0 && !nan_pair) d.max_rel = std::fmax(d.max_rel, diff / scale);
    const uint64_t u = ulp_distance(a.dtype, pa, pb, x, y);
    if (u > d.max_ulp) d.max_ulp = u;
  }
  *out = d;
  return Status::Ok();
}

}  // namespace irtrack

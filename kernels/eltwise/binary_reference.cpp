// Broadcasting binary ops (see binary_reference.h).
#include "kernels/eltwise/binary_reference.h"

#include <type_traits>

namespace irtrack {
namespace {

template <class T>
T apply(BinaryOp op, T x, T y) {
  switch (op) {
    case BinaryOp::kAdd: return static_cast<T>(x + y);  // uint8 wraps, as NumPy
    case BinaryOp::kSub: return static_cast<T>(x - y);
    case BinaryOp::kMul: return static_cast<T>(x * y);
    case BinaryOp::kDiv:
      if constexpr (std::is_integral_v<T>) return y == 0 ? T(0) : static_cast<T>(x / y);
      else return x / y;
  }
  return T(0);
}

// The common stride patterns get their own loops (contiguous, or one operand broadcast) so
// the compiler can vectorise them; each element is still the one IEEE operation.
template <class T, BinaryOp kOp>
void row_loop(int64_t n, const T* a, int64_t sa, const T* b, int64_t sb, T* o) {
  if (sa == 1 && sb == 1) {
    for (int64_t i = 0; i < n; ++i) o[i] = apply(kOp, a[i], b[i]);
  } else if (sa == 1 && sb == 0) {
    const T y = b[0];
    for (int64_t i = 0; i < n; ++i) o[i] = apply(kOp, a[i], y);
  } else if (sa == 0 && sb == 1) {
    const T x = a[0];
    for (int64_t i = 0; i < n; ++i) o[i] = apply(kOp, x, b[i]);
  } else {
    for (int64_t i = 0; i < n; ++i) o[i] = apply(kOp, a[i * sa], b[i * sb]);
  }
}

}  // namespace

template <class T>
void binary_reference(BinaryOp op, const NdShape& out, const T* a, const int64_t* as, const T* b,
                      const int64_t* bs, T* dst, int64_t row_begin, int64_t row_end) {
  for_each_binary_row(out, as, bs, row_begin, row_end,
                      [&](int64_t row, int64_t n, int64_t oa, int64_t ia, int64_t ob, int64_t ib) {
                        T* o = dst + row * n;
                        switch (op) {
                          case BinaryOp::kAdd: row_loop<T, BinaryOp::kAdd>(n, a + oa, ia, b + ob, ib, o); break;
                          case BinaryOp::kSub: row_loop<T, BinaryOp::kSub>(n, a + oa, ia, b + ob, ib, o); break;
                          case BinaryOp::kMul: row_loop<T, BinaryOp::kMul>(n, a + oa, ia, b + ob, ib, o); break;
                          case BinaryOp::kDiv: row_loop<T, BinaryOp::kDiv>(n, a + oa, ia, b + ob, ib, o); break;
                        }
                      });
}

#define IRTRACK_BINARY_INSTANTIATE(T)                                                                        \
  template void binary_reference<T>(BinaryOp, const NdShape&, const T*, const int64_t*, const T*, \
                                    const int64_t*, T*, int64_t, int64_t);
IRTRACK_BINARY_INSTANTIATE(float)
IRTRACK_BINARY_INSTANTIATE(double)
IRTRACK_BINARY_INSTANTIATE(int64_t)
IRTRACK_BINARY_INSTANTIATE(int32_t)
IRTRACK_BINARY_INSTANTIATE(uint8_t)
#undef IRTRACK_BINARY_INSTANTIATE

}  // namespace irtrack

// Winograd: weight transform, scratch size, dispatch and the scalar reference instantiation.
#include "kernels/conv/winograd.h"

#include <cmath>

#include "kernels/common/dispatch.h"
#include "kernels/conv/winograd_impl.h"
#include "kernels/eltwise/activation_reference.h"

namespace irtrack {
namespace {

struct ScalarOps {
  using V = float;
  static constexpr int kWidth = 1;
  static constexpr int kMr = 4;
  static V set(float v) { return v; }
  static V load(const float* p) { return *p; }
  static void store(float* p, V v) { *p = v; }
  static V fma(V a, V b, V c) { return std::fma(a, b, c); }
  static V add(V a, V b) { return a + b; }
  static V sub(V a, V b) { return a - b; }
  static V act(Activation a, V v) { return activate_ref(a, v); }
  static constexpr bool kSplit16 = false;
  template <int M>
  static void split16(const float*, float*, int64_t) {}
};

// G of F(m x m, 3 x 3), float64 (m + 2 rows).
void g_matrix(int m, double g[8][3]) {
  static const double g2[4][3] = {{1, 0, 0}, {0.5, 0.5, 0.5}, {0.5, -0.5, 0.5}, {0, 0, 1}};
  static const double g4[6][3] = {{1.0 / 4, 0, 0},          {-1.0 / 6, -1.0 / 6, -1.0 / 6}, {-1.0 / 6, 1.0 / 6, -1.0 / 6},
                                  {1.0 / 24, 1.0 / 12, 1.0 / 6}, {1.0 / 24, -1.0 / 12, 1.0 / 6}, {0, 0, 1}};
  static const double g6[8][3] = {{1, 0, 0},
                                  {-2.0 / 9, -2.0 / 9, -2.0 / 9},
                                  {-2.0 / 9, 2.0 / 9, -2.0 / 9},
                                  {1.0 / 90, 1.0 / 45, 2.0 / 45},
                                  {1.0 / 90, -1.0 / 45, 2.0 / 45},
                                  {32.0 / 45, 16.0 / 45, 8.0 / 45},
                                  {32.0 / 45, -16.0 / 45, 8.0 / 45},
                                  {0, 0, 1}};
  for (int i = 0; i < m + 2; ++i)
    for (int j = 0; j < 3; ++j) g[i][j] = m == 2 ? g2[i][j] : m == 4 ? g4[i][j] : g6[i][j];
}

}  // namespace

const WinogradTable& winograd_reference_table() {
  static const WinogradTable t{"reference", ScalarOps::kMr, 1, &winograd_detail::winograd_rows<ScalarOps, 2>,
                               &winograd_detail::winograd_rows<ScalarOps, 4>, &winograd_detail::winograd_rows<ScalarOps, 6>};
  return t;
}

IRTRACK_DEFINE_OPTIONAL_ISA_DISPATCH(WinogradTable, winograd_fast_table, winograd_isa_table)

bool winograd_applicable(const Conv2dShape& s) {
  return s.kh == 3 && s.kw == 3 && s.stride_h == 1 && s.stride_w == 1 && s.dil_h == 1 && s.dil_w == 1 &&
         s.groups == 1 && s.pad_top <= 2 && s.pad_left <= 2;
}

std::vector<float> winograd_pack_weights(const Conv2dShape& s, const float* w, int m, int mr) {
  const int a = m + 2;
  double g[8][3];
  g_matrix(m, g);
  const int64_t nb = (s.oc + mr - 1) / mr;
  std::vector<float> u(static_cast<size_t>(a * a * nb * s.ic * mr), 0.0f);
  for (int64_t oc = 0; oc < s.oc; ++oc)
    for (int64_t ic = 0; ic < s.ic; ++ic) {
      const float* k = w + (oc * s.ic + ic) * 9;
      double gk[8][3];  // G k
      for (int i = 0; i < a; ++i)
        for (int j = 0; j < 3; ++j) {
          gk[i][j] = 0;
          for (int t = 0; t < 3; ++t) gk[i][j] += g[i][t] * k[t * 3 + j];
        }
      for (int i = 0; i < a; ++i)
        for (int j = 0; j < a; ++j) {
          double v = 0;
          for (int t = 0; t < 3; ++t) v += gk[i][t] * g[j][t];  // (G k) G^T
          const int64_t xi = i * a + j, b = oc / mr;
          u[static_cast<size_t>(((xi * nb + b) * s.ic + ic) * mr + oc % mr)] = static_cast<float>(v);
        }
    }
  return u;
}

double winograd_lane_use(const Conv2dShape& s, int m) {
  // winograd_rows runs lanes over consecutive tile rows, each taking its tiles plus one
  // spare lane; the vector rounding of a whole range of rows is left out.
  const int64_t tiles = (s.ow + m - 1) / m;
  return static_cast<double>(tiles) / static_cast<double>(tiles + 1);
}

int64_t winograd_scratch_floats(const Conv2dShape& s, int m, int lanes, int mr) {
  return winograd_detail::ScratchLayout(s, m, winograd_detail::max_block_vectors(lanes) * lanes, mr).total();
}

}  // namespace irtrack

// Farneback constants (see farneback_setup.h).
#include "kernels/flow/farneback_setup.h"

#include <cfloat>
#include <cmath>

namespace irtrack {
namespace {

// Inverse of a small symmetric positive-definite matrix by Gauss-Jordan with partial
// pivoting, in double (OpenCV uses a Cholesky inverse; the terms agree to ~1e-15).
void invert(std::vector<double>* a, int n) {
  std::vector<double> inv(static_cast<size_t>(n * n), 0.0);
  for (int i = 0; i < n; ++i) inv[static_cast<size_t>(i * n + i)] = 1.0;
  std::vector<double>& m = *a;
  for (int c = 0; c < n; ++c) {
    int p = c;
    for (int r = c + 1; r < n; ++r)
      if (std::fabs(m[static_cast<size_t>(r * n + c)]) > std::fabs(m[static_cast<size_t>(p * n + c)])) p = r;
    for (int k = 0; k < n; ++k) {
      std::swap(m[static_cast<size_t>(c * n + k)], m[static_cast<size_t>(p * n + k)]);
      std::swap(inv[static_cast<size_t>(c * n + k)], inv[static_cast<size_t>(p * n + k)]);
    }
    const double d = m[static_cast<size_t>(c * n + c)];
    for (int k = 0; k < n; ++k) {
      m[static_cast<size_t>(c * n + k)] /= d;
      inv[static_cast<size_t>(c * n + k)] /= d;
    }
    for (int r = 0; r < n; ++r) {
      if (r == c) continue;
      const double f = m[static_cast<size_t>(r * n + c)];
      for (int k = 0; k < n; ++k) {
        m[static_cast<size_t>(r * n + k)] -= f * m[static_cast<size_t>(c * n + k)];
        inv[static_cast<size_t>(r * n + k)] -= f * inv[static_cast<size_t>(c * n + k)];
      }
    }
  }
  m.swap(inv);
}

}  // namespace

void farneback_poly_setup(int n, double sigma, std::vector<float>* g_out, std::vector<float>* xg_out,
                          std::vector<float>* xxg_out, double ig[4]) {
  if (sigma < FLT_EPSILON) sigma = n * 0.3;
  std::vector<float> gbuf(static_cast<size_t>(2 * n + 1)), xgbuf(gbuf.size()), xxgbuf(gbuf.size());
  float* g = gbuf.data() + n;
  float* xg = xgbuf.data() + n;
  float* xxg = xxgbuf.data() + n;
  double s = 0.0;
  for (int x = -n; x <= n; ++x) {
    g[x] = static_cast<float>(std::exp(-x * x / (2 * sigma * sigma)));
    s += g[x];
  }
  s = 1.0 / s;
  for (int x = -n; x <= n; ++x) {
    g[x] = static_cast<float>(g[x] * s);
    xg[x] = static_cast<float>(static_cast<float>(x) * g[x]);
    xxg[x] = static_cast<float>(static_cast<float>(x * x) * g[x]);
  }
  // Gram matrix of the basis {1, x, y, x^2, y^2, xy} under the separable Gaussian; the
  // products are float32 as OpenCV writes them (float * float * int * int).
  std::vector<double> G(36, 0.0);
  auto at = [&G](int r, int c) -> double& { return G[static_cast<size_t>(r * 6 + c)]; };
  for (int y = -n; y <= n; ++y)
    for (int x = -n; x <= n; ++x) {
      const float gg = g[y] * g[x];
      const float fx = static_cast<float>(x), fy = static_cast<float>(y);
      at(0, 0) += gg;
      at(1, 1) += gg * fx * fx;
      at(3, 3) += gg * fx * fx * fx * fx;
      at(5, 5) += gg * fx * fx * fy * fy;
    }
  at(2, 2) = at(0, 3) = at(0, 4) = at(3, 0) = at(4, 0) = at(1, 1);
  at(4, 4) = at(3, 3);
  at(3, 4) = at(4, 3) = at(5, 5);
  invert(&G, 6);
  ig[0] = at(1, 1);
  ig[1] = at(0, 3);
  ig[2] = at(3, 3);
  ig[3] = at(5, 5);
  g_out->assign(g, g + n + 1);
  xg_out->assign(xg, xg + n + 1);
  xxg_out->assign(xxg, xxg + n + 1);
}

std::vector<float> gaussian_kernel_half(int ksize, double sigma) {
  static const float kFixed[4][7] = {{1.f},
                                     {0.25f, 0.5f, 0.25f},
                                     {0.0625f, 0.25f, 0.375f, 0.25f, 0.0625f},
                                     {0.03125f, 0.109375f, 0.21875f, 0.28125f, 0.21875f, 0.109375f, 0.03125f}};
  const bool fixed = ksize % 2 == 1 && ksize <= 7 && sigma <= 0;
  const double sx = sigma > 0 ? sigma : ((ksize - 1) * 0.5 - 1) * 0.3 + 0.8;
  const double scale2 = -0.5 / (sx * sx);
  std::vector<float> k(static_cast<size_t>(ksize));
  double sum = 0;
  for (int i = 0; i < ksize; ++i) {
    const double x = i - (ksize - 1) * 0.5;
    const double t = fixed ? static_cast<double>(kFixed[ksize >> 1][i]) : std::exp(scale2 * x * x);
    k[static_cast<size_t>(i)] = static_cast<float>(t);
    sum += k[static_cast<size_t>(i)];
  }
  sum = 1.0 / sum;
  for (float& v : k) v = static_cast<float>(v * sum);
  return std::vector<float>(k.begin() + ksize / 2, k.end());
}

std::vector<float> farneback_window_kernel(int m) {
  const double sigma = m * 0.3;
  std::vector<float> k(static_cast<size_t>(m + 1));
  double s = 1;
  k[0] = 1.0f;
  for (int i = 1; i <= m; ++i) {
    const float t = static_cast<float>(std::exp(-i * i / (2 * sigma * sigma)));
    k[static_cast<size_t>(i)] = t;
    s += t * 2;
  }
  s = 1.0 / s;
  for (float& v : k) v = static_cast<float>(v * s);
  return k;
}

}  // namespace irtrack

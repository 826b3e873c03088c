// Farneback row kernels: every ISA's variant equals the scalar reference bit for bit, on the
// shape policy of DESIGN.md (row lengths around each vector width, odd sizes, unaligned rows)
// and, for the matrix update, on flows that exercise both the contiguous and the gather path
// and samples falling outside the image.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "kernels/common/linear_taps.h"
#include "kernels/flow/farneback_rows.h"

namespace irtrack {
namespace {

const int kLengths[] = {1, 3, 7, 8, 9, 15, 16, 17, 31, 32, 33, 50, 64, 66, 129, 640};
constexpr int kMargin = 12;  // readable floats on both sides of every row

struct Rows {
  std::vector<float> buf;
  int n, count;
  Rows(std::mt19937* rng, int n_, int count_, float scale = 100.0f)
      : buf(static_cast<size_t>((n_ + 2 * kMargin + 1) * count_)), n(n_), count(count_) {
    std::uniform_real_distribution<float> u(-scale, scale);
    for (float& v : buf) v = u(*rng);
  }
  // Row i, shifted by one float so rows are never vector-aligned.
  float* row(int i) { return buf.data() + static_cast<size_t>(i) * (n + 2 * kMargin + 1) + kMargin + 1; }
};

bool same_bits(const float* a, const float* b, int n) { return std::memcmp(a, b, sizeof(float) * n) == 0; }

TEST(FarnebackRows, SeparableAndPolyKernelsMatchTheReferenceOnEveryIsa) {
  std::mt19937 rng(11);
  const std::vector<float> k = {0.4f, 0.2f, 0.08f, 0.02f};  // radius 3
  // Up to radius 7 (poly_n 7): the vector kernels unroll 5 and 7 and loop over any other.
  const std::vector<float> g = {0.3f, 0.2f, 0.1f, 0.04f, 0.01f, 0.003f, 0.0011f, 0.0004f},
                           xg = {0, 0.2f, 0.2f, 0.12f, 0.04f, 0.015f, 0.0066f, 0.0028f},
                           xxg = {0, 0.2f, 0.4f, 0.36f, 0.16f, 0.075f, 0.0396f, 0.0196f};
  const double ig[4] = {0.7f, -0.3f, 0.45f, 0.9f};
  const FarnebackRowTable& ref = farneback_rows_reference();
  for (int n : kLengths) {
    Rows in(&rng, n, 15), want(&rng, n, 8), got(&rng, n, 8);
    std::vector<const float*> rows;
    for (int i = 0; i < 15; ++i) rows.push_back(in.row(i));
    for (Isa isa : available_isas()) {
      const FarnebackRowTable& t = farneback_rows_for(isa);
      ref.sym_vertical(rows.data(), k.data(), 3, want.row(0), n);
      t.sym_vertical(rows.data(), k.data(), 3, got.row(0), n);
      ASSERT_TRUE(same_bits(want.row(0), got.row(0), n)) << isa_name(isa) << " sym_vertical n=" << n;
      ref.sym_horizontal(in.row(5), k.data(), 3, want.row(1), n);
      t.sym_horizontal(in.row(5), k.data(), 3, got.row(1), n);
      ASSERT_TRUE(same_bits(want.row(1), got.row(1), n)) << isa_name(isa) << " sym_horizontal n=" << n;
      for (int pn : {5, 7, 2}) {
        ref.poly_vertical(rows.data(), g.data(), xg.data(), xxg.data(), pn, want.row(0), want.row(1), want.row(2), n);
        t.poly_vertical(rows.data(), g.data(), xg.data(), xxg.data(), pn, got.row(0), got.row(1), got.row(2), n);
        for (int r = 0; r < 3; ++r) ASSERT_TRUE(same_bits(want.row(r), got.row(r), n)) << isa_name(isa) << " poly_vertical";
        float* wo[5] = {want.row(3), want.row(4), want.row(5), want.row(6), want.row(7)};
        float* go[5] = {got.row(3), got.row(4), got.row(5), got.row(6), got.row(7)};
        ref.poly_horizontal(in.row(0), in.row(1), in.row(2), g.data(), xg.data(), xxg.data(), pn, ig, wo, n);
        t.poly_horizontal(in.row(0), in.row(1), in.row(2), g.data(), xg.data(), xxg.data(), pn, ig, go, n);
        for (int r = 0; r < 5; ++r) ASSERT_TRUE(same_bits(wo[r], go[r], n)) << isa_name(isa) << " poly_horizontal n=" << n;
      }
    }
  }
}

TEST(FarnebackRows, WindowKernelsAndNormalisationMatchTheReferenceOnEveryIsa) {
  std::mt19937 rng(12);
  const std::vector<float> wk = {0.3f, 0.2f, 0.1f, 0.05f, 0.02f};
  const FarnebackRowTable& ref = farneback_rows_reference();
  for (int n : kLengths) {
    Rows in(&rng, n, 45, 1000.0f);
    std::vector<const float*> rows;
    for (int i = 0; i < 45; ++i) rows.push_back(in.row(i));
    for (Isa isa : available_isas()) {
      const FarnebackRowTable& t = farneback_rows_for(isa);
      Rows want(&rng, n, 7), got(&rng, n, 7);
      float* wv[5] = {want.row(0), want.row(1), want.row(2), want.row(3), want.row(4)};
      float* gv[5] = {got.row(0), got.row(1), got.row(2), got.row(3), got.row(4)};
      ref.box_vertical(rows.data(), 4, wv, n);
      t.box_vertical(rows.data(), 4, gv, n);
      for (int p = 0; p < 5; ++p) ASSERT_TRUE(same_bits(wv[p], gv[p], n)) << isa_name(isa) << " box_vertical";
      const float* add[5] = {in.row(0), in.row(1), in.row(2), in.row(3), in.row(4)};
      const float* sub[5] = {in.row(5), in.row(6), in.row(7), in.row(8), in.row(9)};
      ref.box_slide(wv, add, sub, n);
      t.box_slide(gv, add, sub, n);
      for (int p = 0; p < 5; ++p) ASSERT_TRUE(same_bits(wv[p], gv[p], n)) << isa_name(isa) << " box_slide";
      const float* e[5] = {in.row(10), in.row(11), in.row(12), in.row(13), in.row(14)};
      for (const float* kk : {static_cast<const float*>(nullptr), wk.data()}) {
        ref.window_solve(e, kk, 4, 1.0f / 81, want.row(5), want.row(6), n);
        t.window_solve(e, kk, 4, 1.0f / 81, got.row(5), got.row(6), n);
        ASSERT_TRUE(same_bits(want.row(5), got.row(5), n)) << isa_name(isa) << " window_solve u n=" << n;
        ASSERT_TRUE(same_bits(want.row(6), got.row(6), n)) << isa_name(isa) << " window_solve v";
      }
      // OpenCV-compatible float64 box sums.
      std::vector<double> vref(5 * (n + 12)), vgot(5 * (n + 12));
      double* vr[5];
      double* vg[5];
      for (int p = 0; p < 5; ++p) {
        vr[p] = vref.data() + p * (n + 12) + 6;
        vg[p] = vgot.data() + p * (n + 12) + 6;
      }
      ref.vsum_init_f64(vr, rows.data(), 4, n);
      t.vsum_init_f64(vg, rows.data(), 4, n);
      ASSERT_EQ(0, std::memcmp(vref.data(), vgot.data(), vref.size() * sizeof(double))) << isa_name(isa) << " vsum n=" << n;
      // The reference's slide (box_rows_f64's first step), in place and into another row.
      std::vector<double> slid(vgot.size(), -1.0);
      double* vs[5];
      for (int p = 0; p < 5; ++p) vs[p] = slid.data() + p * (n + 12) + 6;
      farneback_scalar::vsum_slide_f64(vs, vg, sub, add, 0, n);  // into another row
      for (int p = 0; p < 5; ++p)
        for (int x = 0; x < n; ++x) ASSERT_EQ(vs[p][x], vg[p][x] + static_cast<double>(sub[p][x] - add[p][x]));
      farneback_scalar::vsum_slide_f64(vg, vg, sub, add, 0, n);  // in place
      for (int p = 0; p < 5; ++p) ASSERT_EQ(0, std::memcmp(vs[p], vg[p], sizeof(double) * n)) << "vsum slide in place";
      float lo1 = INFINITY, hi1 = -INFINITY, lo2 = INFINITY, hi2 = -INFINITY;
      ref.minmax(in.row(20), n, &lo1, &hi1);
      t.minmax(in.row(20), n, &lo2, &hi2);
      ASSERT_EQ(lo1, lo2);
      ASSERT_EQ(hi1, hi2);
      std::vector<uint8_t> u1(static_cast<size_t>(n) + 4, 7), u2(static_cast<size_t>(n) + 4, 7);
      ref.scale_to_u8(in.row(21), u1.data(), n, 0.1275f, 127.5f);
      t.scale_to_u8(in.row(21), u2.data(), n, 0.1275f, 127.5f);
      ASSERT_EQ(u1, u2) << isa_name(isa) << " scale_to_u8";
    }
  }
}

// The inputs of one box_rows_f64 call: the vertical sums before the batch (5 planes of n
// doubles) and the matrix rows each batch row adds and subtracts (5 x rows each).
struct BoxRowsInput {
  std::vector<double> start;
  std::vector<std::vector<float>> add, sub;
  BoxRowsInput(std::mt19937* rng, int rows, int n, bool degenerate) : start(static_cast<size_t>(5 * n)) {
    std::uniform_real_distribution<double> u(-2000.0, 2000.0);
    std::uniform_real_distribution<float> d(-50.0f, 50.0f);
    for (double& x : start) x = u(*rng);
    for (int i = 0; i < 5 * rows; ++i) {
      std::vector<float> a(static_cast<size_t>(n)), b(static_cast<size_t>(n));
      for (int x = 0; x < n; ++x) {
        a[x] = d(*rng);
        b[x] = d(*rng);
      }
      add.push_back(std::move(a));
      sub.push_back(std::move(b));
    }
    // With `degenerate`, planes 0, 1 and 2 (G11, G12, G22) equal: rank-deficient windows (as on
    // straight edges), where the solve divides by the 1e-3 regulariser alone.
    if (degenerate) {
      std::copy(start.begin(), start.begin() + n, start.begin() + n);
      std::copy(start.begin(), start.begin() + n, start.begin() + 2 * n);
      for (int j = 0; j < rows; ++j)
        for (int p = 1; p < 3; ++p) {
          add[static_cast<size_t>(p * rows + j)] = add[static_cast<size_t>(j)];
          sub[static_cast<size_t>(p * rows + j)] = sub[static_cast<size_t>(j)];
        }
    }
  }
};

TEST(FarnebackRows, BoxRowsMatchTheReferenceOnEveryIsa) {
  std::mt19937 rng(13);
  for (int n : kLengths)
    for (int m : {4, 2, 0, 20})
      for (int rows : {1, 2, 3, 4, 5, 8})
        for (bool degenerate : {false, true}) {
          const BoxRowsInput in(&rng, rows, n, degenerate);
          std::vector<const float*> add, sub;
          for (int i = 0; i < 5 * rows; ++i) {
            add.push_back(in.add[static_cast<size_t>(i)].data());
            sub.push_back(in.sub[static_cast<size_t>(i)].data());
          }
          std::vector<double> scratch(box_rows_scratch(m), -3.0);
          const double scale = 1.0 / ((2 * m + 1) * (2 * m + 1));
          // Runs one variant from the start sums: the flow rows, then the final sums.
          // Runs one variant from the start sums over the row split into spans at `cuts`
          // (multiples of 16, as the flow splits columns over threads), each span with its own
          // copy of the vertical sums and, with `hand_on`, the running sums handed on: the flow
          // rows, and each span's final sums (the whole row's on the columns it slides).
          const auto run_split = [&](const FarnebackRowTable& t, const std::vector<int>& cuts, bool hand_on,
                                     std::vector<std::vector<float>>* flow, std::vector<std::vector<double>>* sums) {
            flow->assign(static_cast<size_t>(2 * rows), std::vector<float>(static_cast<size_t>(n), -7.0f));
            std::vector<float*> u, v;
            for (int j = 0; j < rows; ++j) {
              u.push_back((*flow)[static_cast<size_t>(j)].data());
              v.push_back((*flow)[static_cast<size_t>(rows + j)].data());
            }
            std::vector<double> hand_over(5 * kBoxSolveRows, -5.0);
            sums->clear();
            for (size_t k = 0; k + 1 < cuts.size(); ++k) {
              sums->push_back(in.start);
              double* vs[5];
              for (int p = 0; p < 5; ++p) vs[p] = sums->back().data() + static_cast<ptrdiff_t>(p) * n;
              t.box_rows_f64(vs, add.data(), sub.data(), rows, m, scale, u.data(), v.data(), n,
                             BoxSpan{cuts[k], cuts[k + 1], hand_on ? hand_over.data() : nullptr}, scratch.data());
            }
          };
          // The whole row in one call, no hand-over (as one thread runs it).
          const auto run = [&](const FarnebackRowTable& t, std::vector<std::vector<float>>* flow, std::vector<double>* sums) {
            std::vector<std::vector<double>> parts;
            run_split(t, {0, n}, false, flow, &parts);
            *sums = parts[0];
          };
          std::vector<std::vector<float>> want, got;
          std::vector<double> want_sums, got_sums;
          run(farneback_rows_reference(), &want, &want_sums);
          // The reference is OpenCV's running sums: the first row's box sums with replicated
          // borders, to rounding, and the sums slid by every row's difference.
          if (m == 4 && n >= 3) {
            double g[5];
            for (int p = 0; p < 5; ++p) {
              g[p] = 0;
              for (int j = -m; j <= m; ++j) {
                const int c = std::clamp(1 + j, 0, n - 1);
                g[p] += in.start[static_cast<size_t>(p * n + c)] +
                        static_cast<double>(add[static_cast<size_t>(p * rows)][c] - sub[static_cast<size_t>(p * rows)][c]);
              }
              g[p] *= scale;
            }
            const double idet = 1.0 / (g[0] * g[2] - g[1] * g[1] + 1e-3);
            EXPECT_NEAR(want[0][1], (g[0] * g[4] - g[1] * g[3]) * idet, 1e-4 * (1 + std::fabs(want[0][1])));
            double last = in.start[static_cast<size_t>(3 * n + 2)];
            for (int j = 0; j < rows; ++j)
              last += static_cast<double>(add[static_cast<size_t>(3 * rows + j)][2] - sub[static_cast<size_t>(3 * rows + j)][2]);
            EXPECT_EQ(want_sums[static_cast<size_t>(3 * n + 2)], last);
          }
          for (Isa isa : available_isas()) {
            run(farneback_rows_for(isa), &got, &got_sums);
            ASSERT_EQ(0, std::memcmp(want_sums.data(), got_sums.data(), want_sums.size() * sizeof(double)))
                << isa_name(isa) << " box_rows sums n=" << n << " m=" << m << " rows=" << rows << " degenerate "
                << degenerate;
            for (int j = 0; j < 2 * rows; ++j)
              ASSERT_TRUE(same_bits(want[j].data(), got[j].data(), n))
                  << isa_name(isa) << " box_rows n=" << n << " m=" << m << " rows=" << rows << " degenerate "
                  << degenerate << " out row " << j;
          }
          if (n < 32) continue;
          std::vector<std::vector<int>> splits = {{0, 16, n}, {0, n / 32 * 16, n}};
          if (n >= 64) splits.push_back({0, 16, 32, n / 16 * 16 == n ? n - 16 : n / 16 * 16, n});
          std::vector<const FarnebackRowTable*> tables = {&farneback_rows_reference()};
          for (Isa isa : available_isas()) tables.push_back(&farneback_rows_for(isa));
          for (const auto& cuts : splits)
            for (const FarnebackRowTable* t : tables) {
              std::vector<std::vector<double>> part_sums;
              run_split(*t, cuts, true, &got, &part_sums);
              for (int j = 0; j < 2 * rows; ++j)
                ASSERT_TRUE(same_bits(want[j].data(), got[j].data(), n))
                    << "split at " << cuts[1] << " n=" << n << " m=" << m << " rows=" << rows << " out row " << j;
              for (size_t k = 0; k + 1 < cuts.size(); ++k) {
                int lo, hi;
                box_slid_columns(n, m, cuts[k], cuts[k + 1], &lo, &hi);
                for (int p = 0; p < 5; ++p)
                  ASSERT_EQ(0, std::memcmp(want_sums.data() + p * n + lo, part_sums[k].data() + p * n + lo,
                                           static_cast<size_t>(hi - lo) * sizeof(double)))
                      << "split sums, part " << k << " n=" << n << " m=" << m << " rows=" << rows << " plane " << p
                      << " table " << (std::find(tables.begin(), tables.end(), t) - tables.begin()) << " lo " << lo << " hi " << hi;
              }
            }
        }
}

TEST(FarnebackRows, ResamplingMatchesTheReferenceOnEveryIsa) {
  std::mt19937 rng(14);
  for (int n : kLengths)
    for (int src_n : {n, 2 * n + 1, std::max(1, n / 2)}) {
      const LinearTaps taps = linear_taps(src_n, n);
      Rows in(&rng, src_n, 2), want(&rng, n, 2), got(&rng, n, 2);
      in.row(0)[0] = -0.0f;  // a kept sample must keep its sign
      for (Isa isa : available_isas()) {
        const FarnebackRowTable& t = farneback_rows_for(isa);
        farneback_rows_reference().resample_row(in.row(0), taps.index.data(), taps.frac.data(), want.row(0), n);
        t.resample_row(in.row(0), taps.index.data(), taps.frac.data(), got.row(0), n);
        ASSERT_TRUE(same_bits(want.row(0), got.row(0), n)) << isa_name(isa) << " resample_row " << src_n << "->" << n;
        for (int x = 0; x < n; ++x) {  // the formula itself
          const int i = taps.index[static_cast<size_t>(x)];
          const float f = taps.frac[static_cast<size_t>(x)];
          const float w = f == 0.0f ? in.row(0)[i] : in.row(0)[i] * (1.0f - f) + in.row(0)[i + 1] * f;
          ASSERT_EQ(0, std::memcmp(&w, want.row(0) + x, sizeof(float)));
        }
        farneback_rows_reference().blend_rows(in.row(0), in.row(1), 0.375f, 2.0f, want.row(1), std::min(n, src_n));
        t.blend_rows(in.row(0), in.row(1), 0.375f, 2.0f, got.row(1), std::min(n, src_n));
        ASSERT_TRUE(same_bits(want.row(1), got.row(1), std::min(n, src_n))) << isa_name(isa) << " blend_rows";
        EXPECT_EQ(want.row(1)[0], (in.row(0)[0] * 0.625f + in.row(1)[0] * 0.375f) * 2.0f);
      }
    }
}

// R planes and flows for the matrix update on a w x h level; `offset` shifts every flow
// (0.5 with flow_scale 1 keeps every lane's integer displacement at 0 away from the outliers,
// the kernels' contiguous-load path with non-trivial bilinear weights). `misalign` floats
// move R1's rows off the 64-byte boundary (0: on it, the AVX-512 aligned taps where w is a
// multiple of 16).
void check_update(int w, int h, float flow_scale, uint32_t seed, float offset = 0.0f, int misalign = 0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-50.0f, 50.0f), f(-flow_scale, flow_scale);
  const size_t size = static_cast<size_t>(w) * h;
  std::vector<float> r0(5 * size), r1(5 * size + 2 * 64 + 16), fu(size), fv(size);
  // R1's plane 0 at the first 64-byte boundary 64 floats in, plus `misalign`.
  const size_t pad = 64 + (16 - (reinterpret_cast<uintptr_t>(r1.data() + 64) / sizeof(float)) % 16) % 16 +
                     static_cast<size_t>(misalign);
  for (float& v : r0) v = u(rng);
  for (float& v : r1) v = u(rng);
  for (size_t i = 0; i < size; ++i) {
    // Mostly smooth sub-pixel flow with occasional outliers (gather path, outside samples).
    fu[i] = offset + ((i % 37 == 0) ? 3 * f(rng) : 0.3f * f(rng));
    fv[i] = offset + ((i % 41 == 0) ? 3 * f(rng) : 0.3f * f(rng));
  }
  std::vector<float> want(5 * size), got(5 * size);
  // Row y of the whole plane, its matrices into `out`.
  const auto make_row = [&](int y, std::vector<float>* out) {
    FlowMatricesRow row;
    for (int p = 0; p < 5; ++p) {
      row.r0[p] = r0.data() + p * size + static_cast<size_t>(y) * w;
      row.r1[p] = r1.data() + pad + p * size;
      row.m[p] = out->data() + p * size + static_cast<size_t>(y) * w;
    }
    row.r1_stride = w;
    row.u = fu.data() + static_cast<size_t>(y) * w;
    row.v = fv.data() + static_cast<size_t>(y) * w;
    row.width = w;
    row.height = h;
    row.y = y;
    row.x_begin = 0;
    row.x_end = w;
    return row;
  };
  for (Isa isa : available_isas()) {
    std::fill(got.begin(), got.end(), -9.0f);
    for (int y = 0; y < h; ++y) {
      FlowMatricesRow row = make_row(y, &want);
      farneback_rows_reference().update_matrices(row);
      // The SIMD variant in column ranges (a thread's share of the row; cuts at multiples of
      // 16 and odd ones): the same bits.
      for (int p = 0; p < 5; ++p) row.m[p] = got.data() + p * size + static_cast<size_t>(y) * w;
      const int cut = std::min(w, (y % 3) * 16 + (y % 2) * 5);
      row.x_end = cut;
      farneback_rows_for(isa).update_matrices(row);
      row.x_begin = cut;
      row.x_end = w;
      farneback_rows_for(isa).update_matrices(row);
    }
    ASSERT_EQ(0, std::memcmp(want.data(), got.data(), want.size() * sizeof(float)))
        << isa_name(isa) << " update_matrices " << w << "x" << h << " flow scale " << flow_scale << " misalign " << misalign;
  }
  if (w < 48) return;
  // Two column parts, each with a local copy of R1's columns around its own (as the flow's
  // column blocks), on every ISA and the reference: taps inside the copy read it, the rest
  // (gathers, blocks reaching past it) the plane. Copies are filled with R1's values, so any
  // tap read from the wrong place or at the wrong offset changes the bits.
  const int cut = w / 2 / 16 * 16;
  // Copies 16 columns wider than the parts (as the flow makes them), then exactly as wide
  // (the vectors at a part's ends must then take their taps from the plane).
  const int splits[2][2][4] = {{{0, cut, 0, std::min(w, cut + 16)}, {cut, w, cut - 16, w}},  // x_begin, x_end, copy
                               {{0, cut, 0, cut}, {cut, w, cut, w}}};
  std::vector<const FarnebackRowTable*> tables = {&farneback_rows_reference()};
  for (Isa isa : available_isas()) tables.push_back(&farneback_rows_for(isa));
  for (const auto& parts : splits) {
    for (const FarnebackRowTable* t : tables) {
      std::fill(got.begin(), got.end(), -9.0f);
      for (const auto& part : parts) {
        const int b0 = part[2], b1 = part[3], stride = (b1 - b0 + 15) / 16 * 16;
        std::vector<float> copy(5 * static_cast<size_t>(stride) * h + 2 * 64 + 16, -1e9f);
        const size_t cpad = 64 + (16 - (reinterpret_cast<uintptr_t>(copy.data() + 64) / sizeof(float)) % 16) % 16 +
                            static_cast<size_t>(misalign);
        for (int p = 0; p < 5; ++p)
          for (int y = 0; y < h; ++y)
            for (int x = b0; x < b1; ++x)
              copy[cpad + (static_cast<size_t>(p) * h + y) * stride + (x - b0)] = r1[pad + p * size + static_cast<size_t>(y) * w + x];
        for (int y = 0; y < h; ++y) {
          FlowMatricesRow row = make_row(y, &got);
          for (int p = 0; p < 5; ++p) row.r1_local[p] = copy.data() + cpad + static_cast<size_t>(p) * h * stride - b0;
          row.r1_local_stride = stride;
          row.local_x0 = b0;
          row.local_x1 = b1;
          row.x_begin = part[0];
          row.x_end = part[1];
          t->update_matrices(row);
        }
      }
      ASSERT_EQ(0, std::memcmp(want.data(), got.data(), want.size() * sizeof(float)))
          << "local copies, table " << (std::find(tables.begin(), tables.end(), t) - tables.begin()) << " " << w << "x"
          << h << " flow scale " << flow_scale << " misalign " << misalign;
    }
  }
}

TEST(FarnebackRows, MatrixUpdateMatchesTheReferenceOnEveryIsa) {
  for (float s : {0.0f, 1.0f, 4.0f, 40.0f})
    for (int misalign : {0, 1}) {
      check_update(64, 20, s, 1, 0.0f, misalign);
      check_update(33, 17, s, 2, 0.0f, misalign);
      check_update(16, 16, s, 3, 0.0f, misalign);
      check_update(11, 12, s, 4, 0.0f, misalign);
      check_update(64, 20, s, 5, 0.5f, misalign);
      check_update(33, 17, s, 6, -1.5f, misalign);
      check_update(96, 24, s, 7, 0.0f, misalign);
      check_update(83, 19, s, 8, -1.5f, misalign);
      // Flows of +-20 px: contiguous taps that leave the local copies (must read the plane).
      check_update(96, 24, s, 9, -20.5f, misalign);
      check_update(96, 24, s, 10, 20.5f, misalign);
    }
}

}  // namespace
}  // namespace irtrack

// Farneback dense optical flow: pyramid, expansion, iterations (see farneback.h).
#include "kernels/flow/farneback.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>

#include "kernels/flow/farneback_setup.h"

namespace irtrack {
namespace {

constexpr int kMinLevelSize = 32;  // OpenCV's min_size for the coarsest level

int reflect101(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) i = i < 0 ? -i : 2 * n - 2 - i;
  return i;
}
int clampi(int i, int n) { return i < 0 ? 0 : (i >= n ? n - 1 : i); }

// Rows per piece a thread may take over from a slower one (ThreadPool::parallel_for_balanced)
// in the steps whose rows do not depend on each other's range (pyramid, expansion, flow
// resampling, copies): a few, since a piece restarts the two-row source cache of a resampling.
constexpr int kBalancedGrain = 4;

// The OpenCV-compatible box sweeps solve kBoxSolveRows rows per batch: the batches of h rows,
// and the last matrix row batch j's window reads (-1 before the first batch).
int box_batches(int h) { return (h + kBoxSolveRows - 1) / kBoxSolveRows; }
int box_last_row(int j, int h, int m) { return j < 0 ? -1 : std::min(h - 1, j * kBoxSolveRows + kBoxSolveRows - 1 + m); }

// Scratch rows only grow: shrinking and regrowing a vector would zero-fill it on every level.
template <class Vector>
void grow(Vector* v, int n) {
  if (v->size() < static_cast<size_t>(n)) v->resize(static_cast<size_t>(n));
}

// The two most recent source rows of a vertical linear resampling, by source row index.
// Output rows ask for source rows in increasing order, so each source row is made once.
class SourceRowCache {
 public:
  SourceRowCache(float* a, float* b) : data_{a, b} {}
  // Source row `sy`, made by make(sy, dst) unless cached.
  template <class Make>
  const float* get(int sy, const Make& make) {
    for (int c = 0; c < 2; ++c)
      if (row_[c] == sy) return data_[c];
    const int slot = row_[0] < row_[1] ? 0 : 1;  // evict the older (lower) row
    row_[slot] = sy;
    make(sy, data_[slot]);
    return data_[slot];
  }

 private:
  int row_[2] = {-1, -1};
  float* data_[2];
};

// Fills e[-r..-1] and e[n..n+r-1] around a row of n values (replicate or reflect-101).
void extend_row(float* e, int n, int r, bool reflect) {
  for (int i = 1; i <= r; ++i) {
    e[-i] = e[reflect ? reflect101(-i, n) : 0];
    e[n - 1 + i] = e[reflect ? reflect101(n - 1 + i, n) : n - 1];
  }
}

// wait_for_at_least(counter, value), the time it waited added to *waited (a thread's busy
// time leaves its waits out); no clock read when the value is there already.
void timed_wait(const std::atomic<int>& counter, int value, std::chrono::steady_clock::duration* waited) {
  if (counter.load(std::memory_order_acquire) >= value) return;
  const auto t = std::chrono::steady_clock::now();
  wait_for_at_least(counter, value);
  *waited += std::chrono::steady_clock::now() - t;
}

}  // namespace

int FarnebackFlow::level_count(int width, int height, const FarnebackParams& p) {
  double scale = 1;
  int k = 0;
  for (; k < p.levels; ++k) {
    scale *= p.pyr_scale;
    if (width * scale < kMinLevelSize || height * scale < kMinLevelSize) break;
  }
  return k;
}

template <class F>
void FarnebackFlow::parallel_rows(int rows, const F& fn, int grain) {
  const int threads = pool_ ? pool_->threads() : 1;
  if (static_cast<int>(scratch_.size()) < threads) scratch_.resize(static_cast<size_t>(threads));
  if (pool_ == nullptr || threads == 1) {
    fn(0, rows, scratch_[0]);
    return;
  }
  const auto chunk = [&](size_t b, size_t e, int t) {
    fn(static_cast<int>(b), static_cast<int>(e), scratch_[static_cast<size_t>(t)]);
  };
  if (grain > 0) {
    // Which thread runs which rows depends on timing here, so every thread's scratch is
    // sized first (fn grows it before its row loop, so an empty range does just that): a
    // thread that ran none of a step in a stream's first frame must not allocate in a later
    // one (the allocation tests failed so under load).
    for (int t = 0; t < threads; ++t) fn(0, 0, scratch_[static_cast<size_t>(t)]);
    pool_->parallel_for_balanced(static_cast<size_t>(rows), static_cast<size_t>(grain), chunk);
  } else {
    pool_->parallel_for(static_cast<size_t>(rows), chunk);
  }
}

int FarnebackFlow::column_parts(int w) const {
  // Parts at least 64 columns wide: each adds a halo of 16 to 32 columns to its sweeps.
  constexpr int kMinPart = 64;
  const int threads = pool_ ? pool_->threads() : 1;
  return std::max(1, std::min(threads, w / kMinPart));
}

int FarnebackFlow::max_split_shift(int w) { return w / 4 / 16 * 16; }

int FarnebackFlow::column_part_begin(int k, int parts, int w, int shift) const {
  // Multiples of 16: the vector kernels' aligned loads and whole cache lines per part. Two
  // parts split where the balance of the level's last iterations moved them (the shift, at
  // most max_split_shift(w) either way), each keeping at least 64 columns.
  if (k <= 0) return 0;
  if (k >= parts) return w;
  const int even = k * w / parts / 16 * 16;
  if (parts != 2) return even;
  const int limit = max_split_shift(w);
  return std::min(std::max(even + std::max(-limit, std::min(limit, shift)), 64), (w - 64) / 16 * 16);
}

FarnebackFlow::PartColumns FarnebackFlow::part_columns(int k, int parts, int w, int m, int shift) const {
  PartColumns c;
  c.x0 = column_part_begin(k, parts, w, shift);
  c.x1 = column_part_begin(k + 1, parts, w, shift);
  box_slid_columns(w, m, c.x0, c.x1, &c.lo, &c.hi);
  // The contiguous taps of the vectors in [lo, hi) use columns lo - 1 .. hi.
  c.b0 = std::max(0, c.lo - 16);
  c.b1 = std::min(w, c.hi + 16);
  return c;
}

FarnebackFlow::PartColumns FarnebackFlow::widest_part_columns(int k, int parts, int w, int m) const {
  // A part's widths only grow as its boundaries move apart: the widest are at the two ends of
  // the shift's range (and, with no shift, at the even split).
  PartColumns widest{0, 0, 0, 0, 0, 0};
  for (int shift : {-max_split_shift(w), 0, max_split_shift(w)}) {
    const PartColumns c = part_columns(k, parts, w, m, shift);
    if (c.hi - c.lo > widest.hi - widest.lo) {
      widest.lo = c.lo;
      widest.hi = c.hi;
    }
    if (c.b1 - c.b0 > widest.b1 - widest.b0) {
      widest.b0 = c.b0;
      widest.b1 = c.b1;
    }
  }
  return widest;
}

bool FarnebackFlow::use_blocks(int w, int m) const {
  const int parts = column_parts(w);
  if (parts < 2) return false;
  for (int k = 0; k < parts; ++k) {
    const PartColumns c = part_columns(k, parts, w, m);
    if (k > 0 && c.lo < column_part_begin(k - 1, parts, w)) return false;
    if (k + 1 < parts && c.hi > column_part_begin(k + 2, parts, w)) return false;
  }
  return true;
}

void FarnebackFlow::grow_blur_scratch(Scratch* s, int W, const Level& lv) {
  const int r = static_cast<int>(lv.blur.size()) - 1;
  grow(&s->a, W + 2 * r);
  grow(&s->b, W + 1);
  grow(&s->ptrs, 2 * r + 1);
}

void FarnebackFlow::blurred_row(const Plane& full, const Level& lv, int sy, float* dst, Scratch& s) const {
  const std::vector<float>& k = lv.blur;
  const int r = static_cast<int>(k.size()) - 1, W = full.w, H = full.h;
  float* vert = s.a.data() + r;
  for (int i = -r; i <= r; ++i) s.ptrs[static_cast<size_t>(i + r)] = full.row(reflect101(sy + i, H));
  t_->sym_vertical(s.ptrs.data(), k.data(), r, vert, W);
  extend_row(vert, W, r, /*reflect=*/true);
  if (lv.w == W && lv.h == H) {
    t_->sym_horizontal(vert, k.data(), r, dst, W);
    return;
  }
  // Blurred horizontally in full (vector rows), then resampled.
  float* blurred = s.b.data();
  t_->sym_horizontal(vert, k.data(), r, blurred, W);
  blurred[W] = blurred[W - 1];  // the resampler reads one past its last tap (then discards it)
  t_->resample_row(blurred, lv.image_x.index.data(), lv.image_x.frac.data(), dst, lv.w);
}

void FarnebackFlow::build_level_image(const Plane& full, const Level& lv, Plane* out) {
  const int w = lv.w, h = lv.h;
  out->resize(w, h);
  const bool same = (w == full.w && h == full.h);
  const LinearTaps& yt = lv.image_y;
  parallel_rows(h, [&](int y0, int y1, Scratch& s) {
    grow(&s.c, w);
    grow(&s.d, w);
    grow_blur_scratch(&s, full.w, lv);
    SourceRowCache cache(s.c.data(), s.d.data());
    auto row_of = [&](int sy) {
      return cache.get(sy, [&](int row, float* dst) { blurred_row(full, lv, row, dst, s); });
    };
    for (int y = y0; y < y1; ++y) {
      float* o = out->row(y);
      if (same) {
        blurred_row(full, lv, y, o, s);
        continue;
      }
      const int sy = yt.index[static_cast<size_t>(y)];
      const float f = yt.frac[static_cast<size_t>(y)];
      const float* r0 = row_of(sy);
      if (f == 0.0f) {
        std::memcpy(o, r0, static_cast<size_t>(w) * sizeof(float));
        continue;
      }
      const float* r1 = row_of(sy + 1);
      r0 = row_of(sy);  // may have been evicted by the fetch of sy + 1
      t_->blend_rows(r0, r1, f, 1.0f, o, w);  // scaling by 1 keeps every value's bits
    }
  }, kBalancedGrain);
}

void FarnebackFlow::grow_poly_scratch(Scratch* s, int w) const {
  for (auto* v : {&s->a, &s->b, &s->c}) grow(v, w + 2 * poly_n_);
  grow(&s->ptrs, 2 * poly_n_ + 1);
}

void FarnebackFlow::poly_row(const Plane& img, Plane* r, int y, Scratch& s) const {
  const int w = img.w, h = img.h, n = poly_n_;
  float* t0 = s.a.data() + n;
  float* t1 = s.b.data() + n;
  float* t2 = s.c.data() + n;
  for (int k = 0; k <= n; ++k) {
    s.ptrs[static_cast<size_t>(n - k)] = img.row(clampi(y - k, h));
    s.ptrs[static_cast<size_t>(n + k)] = img.row(clampi(y + k, h));
  }
  t_->poly_vertical(s.ptrs.data(), poly_g_.data(), poly_xg_.data(), poly_xxg_.data(), n, t0, t1, t2, w);
  extend_row(t0, w, n, false);
  extend_row(t1, w, n, false);
  extend_row(t2, w, n, false);
  float* const out[5] = {r[0].row(y), r[1].row(y), r[2].row(y), r[3].row(y), r[4].row(y)};
  t_->poly_horizontal(t0, t1, t2, poly_g_.data(), poly_xg_.data(), poly_xxg_.data(), n, poly_ig_, out, w);
}

void FarnebackFlow::poly_expand(const Plane& img, Plane* r) {
  for (int p = 0; p < 5; ++p) r[p].resize(img.w, img.h);
  parallel_rows(img.h, [&](int y0, int y1, Scratch& s) {
    grow_poly_scratch(&s, img.w);
    for (int y = y0; y < y1; ++y) poly_row(img, r, y, s);
  }, kBalancedGrain);
}

void FarnebackFlow::expand_full_level_rows(int slot, int first, Scratch& s, std::atomic<int>* ready) {
  const Level& lv = levels_[0];
  const int h = lv.h, n = poly_n_;
  Plane* r = &level_r_[slot][0];
  grow_blur_scratch(&s, full_.w, lv);
  grow_poly_scratch(&s, lv.w);
  int made = first > 0 ? std::min(h, first + n) : 0;  // rows of the level image made
  for (int y = first; y < h; ++y) {
    for (; made <= std::min(h - 1, y + n); ++made) blurred_row(full_, lv, made, level_img_.row(made), s);
    poly_row(level_img_, r, y, s);
    ready->store(y + 1, std::memory_order_release);
  }
}

void FarnebackFlow::update_matrix_row(int y, float* const out[5], int x_begin, int x_end, int part) const {
  FlowMatricesRow row;
  for (int p = 0; p < 5; ++p) {
    row.r0[p] = r0_[p].row(y);
    row.r1[p] = r1_[p].row(0);
    row.m[p] = out[p];
  }
  row.r1_stride = u_.w;
  row.u = u_.row(y);
  row.v = v_.row(y);
  const bool next = y + 1 < u_.h;
  if (next) {
    row.u_next = u_.row(y + 1);
    row.v_next = v_.row(y + 1);
  }
  if (part >= 0) {  // the part's own blocks; R1's plane stays for the gathers
    const ColumnBlock& b0 = (*r0b_)[static_cast<size_t>(part)];
    const ColumnBlock& b1 = (*r1b_)[static_cast<size_t>(part)];
    const ColumnBlock& f = flow_b_[static_cast<size_t>(part)];
    for (int p = 0; p < 5; ++p) {
      row.r0[p] = b0.row(p, y);
      row.r1_local[p] = b1.row(p, 0);
    }
    row.r1_local_stride = b1.stride;
    row.local_x0 = b1.x0;
    row.local_x1 = b1.x1;
    row.u = f.row(0, y);
    row.v = f.row(1, y);
    if (next) {
      row.u_next = f.row(0, y + 1);
      row.v_next = f.row(1, y + 1);
    }
  }
  row.width = u_.w;
  row.height = u_.h;
  row.y = y;
  row.x_begin = x_begin;
  row.x_end = x_end;
  t_->update_matrices(row);
}

void FarnebackFlow::iterate(int m, float scale, const float* kernel) {
  const int w = u_.w, h = u_.h, taps = 2 * m + 1;
  const int ring_rows = 2 * m + 2;  // the window's rows plus the one a slide subtracts
  constexpr int kBoxAnchor = 16;
  nu_.resize(w, h);
  nv_.resize(w, h);
  // One sweep: the motion matrices of the current flow (u_, v_) are computed row by row
  // into a per-thread ring and never stored as planes; the window sums and the solve write
  // the new flow (nu_, nv_). Rows near a chunk's ends are computed by both neighbours —
  // a matrix row depends only on R and the flow, so both get the same bits.
  parallel_rows(h, [&](int y0, int y1, Scratch& s) {
    for (auto& e : s.ext) grow(&e, w + 2 * m);
    for (auto& r : s.ring) grow(&r, ring_rows * w);
    grow(&s.ptrs, 5 * taps);
    float* ext[5];
    for (int p = 0; p < 5; ++p) ext[p] = s.ext[p].data() + m;
    int next_row = -1;  // next matrix row (image row index) to compute into the ring
    auto ring_row = [&](int p, int q) { return s.ring_row(p, q, ring_rows, w); };
    // Makes matrix rows up to clampi(up_to) available (rows are requested in order).
    auto ensure = [&](int up_to) {
      const int last = clampi(up_to, h);
      for (; next_row <= last; ++next_row) {
        float* const out[5] = {ring_row(0, next_row), ring_row(1, next_row), ring_row(2, next_row),
                               ring_row(3, next_row), ring_row(4, next_row)};
        update_matrix_row(next_row, out, 0, w);
      }
    };
    auto m_row = [&](int p, int q) -> const float* { return ring_row(p, clampi(q, h)); };
    auto window_rows = [&](int y) {
      ensure(y + m);
      for (int p = 0; p < 5; ++p)
        for (int j = 0; j < taps; ++j) s.ptrs[static_cast<size_t>(p * taps + j)] = m_row(p, y - m + j);
    };
    auto direct_box = [&](int y) {
      window_rows(y);
      t_->box_vertical(s.ptrs.data(), m, ext, w);
    };
    auto slide_box = [&](int y) {  // window of row y from the window of row y - 1
      ensure(y + m);
      const float* add[5];
      const float* sub[5];
      for (int p = 0; p < 5; ++p) {
        add[p] = m_row(p, y + m);
        sub[p] = m_row(p, y - m - 1);
      }
      t_->box_slide(ext, add, sub, w);
    };
    // The box sum restarts from a direct sum every kBoxAnchor rows and slides in between, at
    // the same rows whatever the thread split: a chunk starting between anchors first slides
    // up from the anchor before it. So the float rounding never depends on the thread count.
    const int anchor = kernel == nullptr ? y0 - y0 % kBoxAnchor : y0;
    next_row = clampi(anchor - m - 1, h);
    if (kernel == nullptr) {
      direct_box(anchor);
      for (int y = anchor + 1; y <= y0; ++y) slide_box(y);
    }
    for (int y = y0; y < y1; ++y) {
      if (kernel == nullptr) {
        if (y > y0) {
          if (y % kBoxAnchor == 0) direct_box(y);
          else slide_box(y);
        }
      } else {
        window_rows(y);
        for (int p = 0; p < 5; ++p) t_->sym_vertical(s.ptrs.data() + p * taps, kernel, m, ext[p], w);
      }
      // Border copies go outside [0, w) and never feed the next slide.
      for (int p = 0; p < 5; ++p) extend_row(ext[p], w, m, false);
      const float* const e[5] = {ext[0], ext[1], ext[2], ext[3], ext[4]};
      t_->window_solve(e, kernel, m, scale, nu_.row(y), nv_.row(y), w);
    }
  });
  std::swap(u_, nu_);
  std::swap(v_, nv_);
}

void FarnebackFlow::grow_part_counters() {
  // The column parts use one per part (parts <= threads), the pipeline threads + 1: allocated
  // once for either, so a change of split never reallocates them.
  const int n = (pool_ ? pool_->threads() : 1) + 1;
  if (part_solved_size_ >= n) return;
  part_solved_.reset(new std::atomic<int>[static_cast<size_t>(n)]);
  part_solved_size_ = n;
}

void FarnebackFlow::grow_sweep_counters(int iterations) {
  const size_t threads = static_cast<size_t>(pool_ ? pool_->threads() : 1);
  if (sweep_busy_.size() != threads) sweep_busy_.resize(threads);
  if (sweep_solved_size_ >= iterations) return;
  sweep_solved_.reset(new std::atomic<int>[static_cast<size_t>(iterations)]);
  sweep_solved_size_ = iterations;
}

void FarnebackFlow::grow_box_scratch(Scratch* s, int w, int m) {
  // The larger sweep's ring (the pipeline's holds two batches, the column parts' one), so a
  // change of split never regrows it.
  const int ring_rows = 2 * m + 2 + 2 * kBoxSolveRows;
  for (auto& r : s->ring) grow(&r, ring_rows * w);
  for (int p = 0; p < 5; ++p) grow(&s->vsum[p], w);
  grow(&s->box_scratch, static_cast<int>(box_rows_scratch(m)));
  grow(&s->ptrs, 5 * std::max(m, 1));
}

template <class Ring, class FlowRow>
void FarnebackFlow::box_batch(int j, int m, double scale, const Ring& ring, double* const vsum[5], int lo, int hi,
                              const BoxSpan& span, const FlowRow& flow_row, Scratch& s) const {
  const int w = u_.w, h = u_.h;
  if (j == 0) {  // the vertical sums before row 0, from matrix rows 0 .. m - 1
    if (m == 0) {
      for (int p = 0; p < 5; ++p) std::fill(vsum[p] + lo, vsum[p] + hi, 0.0);
    } else {
      for (int p = 0; p < 5; ++p)
        for (int q = 0; q < m; ++q) s.ptrs[static_cast<size_t>(p * m + q)] = ring(p, std::min(q, h - 1)) + lo;
      double* const at_lo[5] = {vsum[0] + lo, vsum[1] + lo, vsum[2] + lo, vsum[3] + lo, vsum[4] + lo};
      t_->vsum_init_f64(at_lo, s.ptrs.data(), m, hi - lo);
    }
  }
  const int y0 = j * kBoxSolveRows, rows = std::min(kBoxSolveRows, h - y0);
  const float* add[5 * kBoxSolveRows];
  const float* sub[5 * kBoxSolveRows];
  float* bu[kBoxSolveRows];
  float* bv[kBoxSolveRows];
  for (int i = 0; i < rows; ++i) {
    const int y = y0 + i;
    for (int p = 0; p < 5; ++p) {
      add[p * rows + i] = ring(p, std::min(y + m, h - 1));
      sub[p * rows + i] = ring(p, std::max(y - m - 1, 0));
    }
    bu[i] = flow_row(0, y);
    bv[i] = flow_row(1, y);
  }
  t_->box_rows_f64(vsum, add, sub, rows, m, scale, bu, bv, w, span, s.box_scratch.data());
}

void FarnebackFlow::iterate_opencv_box(int m, int winsize) {
  const int w = u_.w, h = u_.h;
  const double scale = 1.0 / (winsize * winsize);
  // OpenCV's running float64 box sums (FarnebackUpdateFlow_Blur), one sweep down the image in
  // batches of kBoxSolveRows rows, each one box_rows_f64 call (SIMD variants run its rows in
  // vector lanes). Threads split the columns into parts, each a multiple of 16 columns wide
  // (column_parts): a part makes its own matrix rows, on its columns plus the window's halo
  // (box_slid_columns), into its own ring and slides its own vertical sums, so no matrix row
  // crosses cores; only the horizontal running sums, sequential along x, pass from part to
  // part: 5 x kBoxSolveRows doubles per batch (BoxSpan::run), so part k solves batch j after
  // part k - 1 has. (The other split, iterate_opencv_pipeline, moves every matrix row from
  // core to core; solve_levels times both.) Halo columns are made by both
  // neighbours with the same bits, and the vertical sums of a column are the same operations
  // whichever part slides them, so every split gives one part's bits.
  // With column blocks (use_blocks) each part reads R, and reads and writes the flow, in
  // blocks of its own (ColumnBlock); after each batch it copies the new flow its neighbours'
  // halos read into their next blocks. Without, the new flow goes to (nu_, nv_): a part's halo
  // reads the neighbour's columns of the old flow, which the neighbour may already have solved.
  // One part writes in place: a batch writes flow rows whose matrix rows are all made, and a
  // matrix row reads only its own flow row (2.6 MB less to keep in cache at 640x512).
  const int parts = column_parts(w);
  const bool blocks = use_blocks(w, m);
  const int batches = box_batches(h);
  const auto last_row = [&](int j) { return box_last_row(j, h, m); };
  if (static_cast<int>(scratch_.size()) < parts) scratch_.resize(static_cast<size_t>(parts));
  if (parts > 1) {
    grow_part_counters();
    for (int k = 0; k < parts; ++k) part_solved_[k].store(0, std::memory_order_relaxed);
    box_run_.resize(static_cast<size_t>(batches) * 5 * kBoxSolveRows);
  }
  if (blocks) {
    for (auto* set : {r0b_, r1b_})
      if (static_cast<int>(set->size()) < parts) set->resize(static_cast<size_t>(parts));
    if (static_cast<int>(flow_b_.size()) < parts) flow_b_.resize(static_cast<size_t>(parts));
    if (static_cast<int>(next_flow_b_.size()) < parts) next_flow_b_.resize(static_cast<size_t>(parts));
    for (int k = 0; k < parts; ++k) {  // before any part writes into a neighbour's
      const PartColumns c = part_columns(k, parts, w, m);
      const PartColumns widest = widest_part_columns(k, parts, w, m);
      next_flow_b_[static_cast<size_t>(k)].shape(c.lo, c.hi, h, 2, widest.hi - widest.lo);
      if (!flow_in_blocks_) flow_b_[static_cast<size_t>(k)].shape(c.lo, c.hi, h, 2, widest.hi - widest.lo);
    }
  } else if (parts > 1) {
    nu_.resize(w, h);
    nv_.resize(w, h);
  }
  // The ring holds the 2m + 1 rows around each row of one batch and the row before them.
  const int ring_rows = 2 * m + 2 + kBoxSolveRows;
  const auto run_part = [&](int k) {
    const auto start = std::chrono::steady_clock::now();
    std::chrono::steady_clock::duration waited{0};
    const PartColumns c = part_columns(k, parts, w, m);
    const int x0 = c.x0, x1 = c.x1, lo = c.lo, hi = c.hi;
    ColumnBlock* next_flow = blocks ? &next_flow_b_[static_cast<size_t>(k)] : nullptr;
    if (blocks) {
      // R blocks of a newly expanded frame (or of another layout: an earlier call with another
      // thread count) are copied from the planes; the level's first iteration copies the flow.
      for (int f = 0; f < 2; ++f) {
        ColumnBlock& blk = (*(f == 0 ? r0b_ : r1b_))[static_cast<size_t>(k)];
        if (blk.has(c.b0, c.b1, h)) continue;
        const PartColumns widest = widest_part_columns(k, parts, w, m);
        blk.shape(c.b0, c.b1, h, 5, widest.b1 - widest.b0);
        const Plane* planes = f == 0 ? r0_ : r1_;
        for (int p = 0; p < 5; ++p)
          for (int y = 0; y < h; ++y)
            std::memcpy(blk.row(p, y) + c.b0, planes[p].row(y) + c.b0, static_cast<size_t>(c.b1 - c.b0) * sizeof(float));
      }
      if (!flow_in_blocks_) {
        ColumnBlock& f = flow_b_[static_cast<size_t>(k)];
        for (int y = 0; y < h; ++y) {
          std::memcpy(f.row(0, y) + lo, u_.row(y) + lo, static_cast<size_t>(hi - lo) * sizeof(float));
          std::memcpy(f.row(1, y) + lo, v_.row(y) + lo, static_cast<size_t>(hi - lo) * sizeof(float));
        }
      }
    }
    Scratch& s = scratch_[static_cast<size_t>(k)];
    grow_box_scratch(&s, w, m);
    const auto ring = [&](int p, int q) { return s.ring_row(p, q, ring_rows, w); };
    const std::array<double*, 5> vsum_rows = s.vsum_rows();
    double* const* vsum = vsum_rows.data();
    const auto flow_row = [&](int pl, int y) -> float* {
      if (blocks) return next_flow->row(pl, y);
      if (parts > 1) return (pl == 0 ? nu_ : nv_).row(y);
      return (pl == 0 ? u_ : v_).row(y);
    };
    for (int j = 0; j < batches; ++j) {
      for (int q = last_row(j - 1) + 1; q <= last_row(j); ++q) {
        float* const out[5] = {ring(0, q), ring(1, q), ring(2, q), ring(3, q), ring(4, q)};
        update_matrix_row(q, out, lo, hi, blocks ? k : -1);
      }
      if (k > 0) timed_wait(part_solved_[k - 1], j + 1, &waited);
      const BoxSpan span{x0, x1, parts > 1 ? box_run_.data() + static_cast<ptrdiff_t>(j) * 5 * kBoxSolveRows : nullptr};
      box_batch(j, m, scale, ring, vsum, lo, hi, span, flow_row, s);
      if (parts > 1) part_solved_[k].store(j + 1, std::memory_order_release);
      if (blocks) {
        const int y0 = j * kBoxSolveRows, rows = std::min(kBoxSolveRows, h - y0);
        // The neighbours' halos: their next blocks' columns that are this part's own. Read
        // only in the next iteration (after this one's join).
        for (int nb : {k - 1, k + 1}) {
          if (nb < 0 || nb >= parts) continue;
          ColumnBlock& d = next_flow_b_[static_cast<size_t>(nb)];
          const int c0 = std::max(d.x0, x0), c1 = std::min(d.x1, x1);
          if (c0 >= c1) continue;
          for (int i = 0; i < rows; ++i)
            for (int pl = 0; pl < 2; ++pl)
              std::memcpy(d.row(pl, y0 + i) + c0, next_flow->row(pl, y0 + i) + c0,
                          static_cast<size_t>(c1 - c0) * sizeof(float));
        }
      }
    }
    if (k < 2) part_busy_[k] += std::chrono::steady_clock::now() - start - waited;
  };
  if (parts == 1) {
    run_part(0);
  } else {
    // One part per thread (parts <= threads); a thread with several runs them in order, and
    // part k only waits for part k - 1, so no order of threads deadlocks.
    pool_->parallel_for(static_cast<size_t>(parts), [&](size_t b, size_t e, int) {
      for (size_t k = b; k < e; ++k) run_part(static_cast<int>(k));
    });
  }
  if (blocks) {
    std::swap(flow_b_, next_flow_b_);
    flow_in_blocks_ = true;
  } else if (parts > 1) {
    std::swap(u_, nu_);
    std::swap(v_, nv_);
  }
}

void FarnebackFlow::iterate_opencv_pipeline(int m, int winsize) {
  const int w = u_.w, h = u_.h, threads = pool_->threads();
  const double scale = 1.0 / (winsize * winsize);
  // One sweep as iterate_opencv_box's with one part, in batches of kBoxSolveRows rows: thread
  // 0 sums and solves batch j (box_rows_f64 over whole rows, the flow in place) while the
  // others make the matrix rows batch j + 1 reads first, (last_row(j), last_row(j + 1)],
  // split into contiguous rows; thread 0 makes none (a batch's box_rows_f64 costs about as
  // much as its 8 matrix rows). The ring holds the rows of two consecutive batches. Every
  // matrix row and batch is made as with one thread, in the same order per row and batch:
  // the same bits. Its matrix rows cross cores, which the column parts avoid; on this VM that
  // costs little in some minutes and much in others: bench_frame_dynamics'
  // BM_Farneback_irtrack_split ran the pipeline at 6.73-6.79 ms and the columns at 8.29-8.56
  // in minutes when one CPU read the other's writes at 107-109 GB/s (a throwaway probe like
  // bench_memory's BM_ReadWrittenBy), and at 11.2-15.1 against 9.1-11.1 ms when it read them
  // at 31-41 GB/s (its own at 64-112).
  const int batches = box_batches(h);
  const auto last_row = [&](int j) { return box_last_row(j, h, m); };
  if (scratch_.empty()) scratch_.resize(1);
  Scratch& s = scratch_[0];
  const int ring_rows = 2 * m + 2 + 2 * kBoxSolveRows;
  grow_box_scratch(&s, w, m);
  const auto ring = [&](int p, int q) { return s.ring_row(p, q, ring_rows, w); };
  const std::array<double*, 5> vsum_rows = s.vsum_rows();
  double* const* vsum = vsum_rows.data();
  const auto make_rows = [&](int q0, int q1) {
    for (int q = q0; q < q1; ++q) {
      float* const out[5] = {ring(0, q), ring(1, q), ring(2, q), ring(3, q), ring(4, q)};
      update_matrix_row(q, out, 0, w);
    }
  };
  const auto flow_row = [&](int pl, int y) -> float* { return (pl == 0 ? u_ : v_).row(y); };
  const auto solve_batch = [&](int j) { box_batch(j, m, scale, ring, vsum, 0, w, BoxSpan{0, w, nullptr}, flow_row, s); };
  // Helper t's (1 .. threads - 1) rows of the stage batch j reads first.
  const auto share = [&](int j, int t, int* q0, int* q1) {
    const int lo = last_row(j - 1) + 1, n = last_row(j) + 1 - lo;
    *q0 = lo + static_cast<int>(static_cast<int64_t>(n) * (t - 1) / (threads - 1));
    *q1 = lo + static_cast<int>(static_cast<int64_t>(n) * t / (threads - 1));
  };
  grow_part_counters();
  // [0]: batches solved; [t]: stages helper t has made its rows of.
  for (int t = 0; t <= threads; ++t) part_solved_[t].store(0, std::memory_order_relaxed);
  std::atomic<int>& solved = part_solved_[0];
  pool_->parallel_for(static_cast<size_t>(threads), [&](size_t tb, size_t te, int) {
    for (size_t tt = tb; tt < te; ++tt) {
      const int t = static_cast<int>(tt);
      for (int j = 0; j < batches; ++j) {
        if (t == 0) {
          for (int o = 1; o < threads; ++o) wait_for_at_least(part_solved_[o], j + 1);
          solve_batch(j);
          solved.store(j + 1, std::memory_order_release);
          continue;
        }
        int q0, q1;
        share(j, t, &q0, &q1);
        wait_for_at_least(solved, j - 1);  // stage j overwrites the ring rows batch j - 2 read
        make_rows(q0, q1);
        part_solved_[t].store(j + 1, std::memory_order_release);
      }
    }
  });
}

void FarnebackFlow::iterate_opencv_sweeps(size_t li, int m, int winsize, int iterations, bool expand_next) {
  const int w = u_.w, h = u_.h, threads = pool_->threads();
  const double scale = 1.0 / (winsize * winsize);
  // Each iteration is iterate_opencv_box's sweep with one part (whole rows, the flow in place), and
  // iteration s + 1 can start on a batch once iteration s has solved the rows its matrix rows read:
  // it follows s down the image two batches behind, on another thread. Sweep s runs on the thread
  // of rank s mod threads counted from the level's lead (thread lead + s mod threads), with that
  // thread's ring and vertical sums, so no matrix row and no partial sum crosses cores, only flow
  // rows (those s + 1 reads after s wrote them). One flow serves all sweeps: sweep s writes a row
  // after making its matrix row, which it makes after sweep s - 1 wrote that row, so each row holds
  // iteration s - 1's flow until sweep s has read it. Every sweep's operations are the one-thread
  // sweep's: the same bits. With 5 iterations on 2 threads the lead runs 3 sweeps, the other 2 (the
  // pair took as long with 5 iterations as with 6), so the lead moves to the thread that ran its
  // sweeps fastest (next_sweep_lead: this VM's two CPUs differ). Two ways to give the second thread
  // part of the last sweep measured no faster (docs/performance-log.md, fifteenth session): making
  // its matrix rows ahead of it (as iterate_opencv_pipeline's helpers; those rows cross cores), or
  // taking over its right half of the columns from the batch it arrives at (slower).
  // With expand_next (the full-resolution level, part of its next frame's expansion left to
  // the sweeps: deferred_slot_), the thread of rank 1 first expands that frame's rows from
  // deferred_from_ on, one by one, and sweep 0 follows it down: on 2 threads that thread runs
  // 2 sweeps to the lead's 3 and had most of a sweep to spare in some minutes, while the
  // expansion split by rows before the level took ~0.5 ms of a ~7 ms pair. Sweep 0 makes
  // matrix row q once the rows of R1 its taps can read are expanded (rows_read_below; rows
  // above q are made first). Every R1 row has its bits whoever makes it when. The pair at 2
  // threads 0.954 of its time before, the stream 0.967 (12 alternating rounds each of
  // bench_frame_dynamics, tools/scripts/ab_bench.sh).
  const int batches = box_batches(h);
  const auto last_row = [&](int j) { return box_last_row(j, h, m); };
  if (static_cast<int>(scratch_.size()) < threads) scratch_.resize(static_cast<size_t>(threads));
  grow_sweep_counters(iterations);
  for (int i = 0; i < iterations; ++i) sweep_solved_[i].store(0, std::memory_order_relaxed);
  const int ring_rows = 2 * m + 2 + kBoxSolveRows;
  const auto flow_row = [&](int pl, int y) -> float* { return (pl == 0 ? u_ : v_).row(y); };
  const int lead = (lead_fixed_ >= 0 ? lead_fixed_ : sweep_lead_[li]) % threads;
  std::fill(sweep_busy_.begin(), sweep_busy_.end(), SweepBusy{});  // threads entries (grow_sweep_counters)
  const int expanding_slot = expand_next ? deferred_slot_ : -1;
  next_rows_expanded_.store(expanding_slot >= 0 ? deferred_from_ : h, std::memory_order_relaxed);
  std::chrono::steady_clock::duration expanding{0};  // the expansion's time on rank 1
  pool_->parallel_for(static_cast<size_t>(threads), [&](size_t tb, size_t te, int) {
    for (size_t tt = tb; tt < te; ++tt) {
      const int t = static_cast<int>(tt);
      const int rank = (t - lead + threads) % threads;
      Scratch& s = scratch_[static_cast<size_t>(t)];
      grow_box_scratch(&s, w, m);
      const auto ring = [&](int p, int q) { return s.ring_row(p, q, ring_rows, w); };
      const std::array<double*, 5> vsum_rows = s.vsum_rows();
      double* const* vsum = vsum_rows.data();
      const auto start = std::chrono::steady_clock::now();
      std::chrono::steady_clock::duration waited{0};
      int sweeps = 0;
      // Rows of R1 beyond a matrix row its taps may read (sweep 0 with expand_next), from the
      // largest downward flow (minmax skips NaN, which reads nothing).
      int r1_reach = 0;
      if (expanding_slot >= 0 && rank == 0) {
        float lo = 0.0f, hi = 0.0f;
        for (int y = 0; y < h; ++y) t_->minmax(v_.row(y), w, &lo, &hi);
        r1_reach = rows_read_below(hi, h);
      }
      if (expanding_slot >= 0 && rank == 1) {  // the expansion's time is not this thread's sweeps'
        const auto t0 = std::chrono::steady_clock::now();
        expand_full_level_rows(expanding_slot, deferred_from_, s, &next_rows_expanded_);
        expanding = std::chrono::steady_clock::now() - t0;
        waited += expanding;
      }
      // Thread t takes every threads-th sweep from its rank after the lead: the lead runs
      // sweeps 0, threads, 2 threads, ..., the most of any thread when they do not divide.
      for (int sw = (t - lead + threads) % threads; sw < iterations; sw += threads, ++sweeps) {
        for (int j = 0; j < batches; ++j) {
          // Sweep sw - 1 has solved the batches holding this batch's new matrix rows.
          const int need = std::min(batches, last_row(j) / kBoxSolveRows + 1);
          if (sw > 0) timed_wait(sweep_solved_[sw - 1], need, &waited);
          if (sw == 0 && expanding_slot >= 0)
            timed_wait(next_rows_expanded_, std::min(h, last_row(j) + r1_reach + 1), &waited);
          for (int q = last_row(j - 1) + 1; q <= last_row(j); ++q) {
            float* const out[5] = {ring(0, q), ring(1, q), ring(2, q), ring(3, q), ring(4, q)};
            update_matrix_row(q, out, 0, w);
          }
          box_batch(j, m, scale, ring, vsum, 0, w, BoxSpan{0, w, nullptr}, flow_row, s);
          sweep_solved_[sw].store(j + 1, std::memory_order_release);
        }
      }
      sweep_busy_[static_cast<size_t>(t)] = SweepBusy{std::chrono::steady_clock::now() - start - waited, sweeps};
    }
  });
  if (expanding_slot >= 0) {
    // Balance for the next frame: rank 1's expansion and sweeps against the lead's sweeps.
    // Which side has time to spare moves with the VM's phases (rank 1's sweeps took 1.2-1.4x
    // the lead's per sweep in some minutes, throwaway timers here; in others it idled for most
    // of one), so half the difference moves to or from the rows expanded before the level, at
    // this frame's cost per row. With all rows deferred and 16 rows moved per frame instead,
    // the pair ran 7 % slower than before in some minutes (20 of 20 alternating rounds).
    const double lead_busy = std::chrono::duration<double>(sweep_busy_[static_cast<size_t>(lead)].busy).count();
    const double rank1_busy =
        std::chrono::duration<double>(sweep_busy_[static_cast<size_t>((lead + 1) % threads)].busy + expanding).count();
    const int rows_here = h - deferred_from_;
    if (rows_here < 16) {
      if (lead_busy > rank1_busy) full_level_pre_rows_ -= 16;  // nothing to measure a row by: try some
    } else {
      const double per_row = std::chrono::duration<double>(expanding).count() / rows_here;
      const double move = 0.5 * (rank1_busy - lead_busy) / std::max(per_row, 1e-9);
      full_level_pre_rows_ += static_cast<int>(std::max(-0.25 * h, std::min(0.25 * h, move)));
    }
    full_level_pre_rows_ = std::max(0, std::min(h, full_level_pre_rows_));
    deferred_slot_ = -1;
  }
  sweep_lead_[li] = next_sweep_lead(sweep_busy_, lead);
}

int FarnebackFlow::rows_read_below(float max_down, int h) {
  // Row y + dy's taps are rows floor(y + dy) and the one below; the 3x3 block of flow within a
  // pixel reads row y + 1 whatever the flow. One row more for safety; an unbounded or
  // image-sized flow waits for every row.
  if (!(max_down < static_cast<float>(h))) return h;
  return 2 + static_cast<int>(std::ceil(std::max(max_down, 0.0f)));
}

int FarnebackFlow::next_sweep_lead(const std::vector<SweepBusy>& busy, int lead) {
  // Each thread's busy time per sweep (its waits for the sweep before left out). The two
  // virtual CPUs of this VM run at different speeds for minutes at a time (the 1-thread pair
  // 12.3-13.5 ms on one, 15.5-16.5 on the other, in the same minutes), and at 5 iterations on
  // 2 threads the lead runs 3 sweeps: on the slower CPU the sweeps took 9.9-10.0 ms, handed
  // to the faster 8.5-9.1 (docs/performance-log.md, eighteenth session). A thread must be
  // 3 % faster per sweep to take the lead: a follower's sweeps also read the flow rows the
  // lead has just written on the other core, so at equal speeds it measures slightly slower
  // and the lead stays.
  const auto per_sweep = [&](int t) {
    const SweepBusy& b = busy[static_cast<size_t>(t)];
    return b.sweeps > 0 ? std::chrono::duration<double>(b.busy).count() / b.sweeps : -1.0;
  };
  const int n = static_cast<int>(busy.size());
  if (lead < 0 || lead >= n || per_sweep(lead) < 0) return lead >= 0 && lead < n ? lead : 0;
  int fastest = lead;
  for (int t = 0; t < n; ++t)
    if (per_sweep(t) >= 0 && per_sweep(t) < per_sweep(fastest)) fastest = t;
  return per_sweep(fastest) < 0.97 * per_sweep(lead) ? fastest : lead;
}

double FarnebackFlow::SplitTiming::estimate(int k) const {
  const int n = std::min(count[k], kSamples);
  return n == 0 ? 0.0 : *std::min_element(ms[k], ms[k] + n);
}

int FarnebackFlow::SplitTiming::fastest() const {
  int best = -1;
  for (int k = 0; k < kSplits; ++k)
    if (count[k] > 0 && (best < 0 || estimate(k) < estimate(best))) best = k;
  return std::max(best, 0);
}

FarnebackFlow::BoxSplit FarnebackFlow::choose_box_split(size_t li) const {
  if (pool_ == nullptr || pool_->threads() < 2) return BoxSplit::kColumns;  // one part: the sweep in place
  if (box_split_ != BoxSplit::kAuto) return box_split_;
  // Every split in turn for the first kFirst frames each (columns first; a split's first
  // frame pays for its buffers), then the fastest, with one of the others (in turn) again
  // every kRetry frames (1.3 s of a 25 fps video), or every 4 kRetry while that one is more
  // than 20 % slower (each try costs that much for one frame): the VM's phases change which
  // one wins within minutes.
  constexpr int kFirst = 2, kRetry = 32;
  const SplitTiming& t = split_timing_[li];
  const int least = static_cast<int>(std::min_element(t.count, t.count + kSplits) - t.count);
  if (t.count[least] < kFirst) return kSplitOrder[least];
  const int fastest = t.fastest();
  const int other = (fastest + 1 + t.next_other % (kSplits - 1)) % kSplits;
  const bool far_apart = t.estimate(other) > 1.2 * t.estimate(fastest);
  if (t.since_other + 1 < (far_apart ? 4 * kRetry : kRetry)) return kSplitOrder[fastest];
  return kSplitOrder[other];
}

void FarnebackFlow::record_box_split(size_t li, BoxSplit used, std::chrono::steady_clock::duration took) {
  if (pool_ == nullptr || pool_->threads() < 2 || box_split_ != BoxSplit::kAuto) return;
  SplitTiming& t = split_timing_[li];
  const int k = static_cast<int>(std::find(kSplitOrder, kSplitOrder + kSplits, used) - kSplitOrder);
  t.ms[k][t.count[k] % SplitTiming::kSamples] = std::chrono::duration<double, std::milli>(took).count();
  ++t.count[k];
  if (t.fastest() == k) {
    ++t.since_other;
  } else {
    t.since_other = 0;
    ++t.next_other;
  }
}

bool FarnebackFlow::prepare_levels(int W, int H, const FarnebackParams& p) {
  const double key[6] = {static_cast<double>(W), static_cast<double>(H), p.pyr_scale,
                         static_cast<double>(p.levels), static_cast<double>(p.winsize),
                         p.gaussian_window ? 1.0 : 0.0};
  if (std::equal(key, key + 6, level_key_)) return false;
  std::copy(key, key + 6, level_key_);
  const int count = level_count(W, H, p);
  levels_.assign(static_cast<size_t>(count + 1), Level{});
  split_shift_.assign(levels_.size(), pending_shift_);
  sweep_lead_.assign(levels_.size(), 0);
  full_level_pre_rows_ = 0;
  split_timing_.assign(levels_.size(), SplitTiming{});
  split_used_.assign(levels_.size(), BoxSplit::kColumns);
  for (int k = 0; k <= count; ++k) {
    Level& lv = levels_[static_cast<size_t>(k)];
    double scale = 1;
    for (int i = 0; i < k; ++i) scale *= p.pyr_scale;
    // OpenCV's per-level smoothing of the full-resolution image before resampling.
    const double sigma = (1.0 / scale - 1) * 0.5;
    const int ksize = std::max(static_cast<int>(std::lrint(sigma * 5)) | 1, 3);
    lv.scale = scale;
    lv.w = static_cast<int>(std::lrint(W * scale));
    lv.h = static_cast<int>(std::lrint(H * scale));
    lv.blur = gaussian_kernel_half(ksize, sigma);
    lv.image_x = linear_taps(W, lv.w);
    lv.image_y = linear_taps(H, lv.h);
  }
  for (int k = 0; k < count; ++k) {
    Level& lv = levels_[static_cast<size_t>(k)];
    const Level& coarser = levels_[static_cast<size_t>(k + 1)];
    lv.flow_x = linear_taps(coarser.w, lv.w);
    lv.flow_y = linear_taps(coarser.h, lv.h);
  }
  window_ = p.gaussian_window ? farneback_window_kernel(p.winsize / 2) : std::vector<float>();
  return true;
}

Status FarnebackFlow::check_call(ConstPlane8 next, const FarnebackParams& p, FloatPlane u, FloatPlane v) {
  IRTRACK_RETURN_IF_ERROR(check_plane(next, "farneback: next frame"));
  IRTRACK_RETURN_IF_ERROR(check_plane(u, "farneback: flow u"));
  IRTRACK_RETURN_IF_ERROR(check_plane(v, "farneback: flow v"));
  IRTRACK_RETURN_IF_ERROR(check_same_size(next, u, "farneback: flow u"));
  IRTRACK_RETURN_IF_ERROR(check_same_size(next, v, "farneback: flow v"));
  if (next.width < 16 || next.height < 16)
    return Status::Error("farneback: frames must be at least 16x16 (got " + std::to_string(next.width) +
                         "x" + std::to_string(next.height) + ")");
  if (!(p.pyr_scale > 0 && p.pyr_scale < 1)) return Status::Error("farneback: pyr_scale must be in (0, 1)");
  if (p.levels < 0 || p.levels > 32) return Status::Error("farneback: levels must be in [0, 32]");
  if (p.winsize < 1 || p.winsize > 255) return Status::Error("farneback: winsize must be in [1, 255]");
  if (p.iterations < 1 || p.iterations > 1000) return Status::Error("farneback: iterations must be in [1, 1000]");
  if (p.poly_n != 5 && p.poly_n != 7) return Status::Error("farneback: poly_n must be 5 or 7");
  if (!(p.poly_sigma >= 0 && p.poly_sigma < 100)) return Status::Error("farneback: poly_sigma must be in [0, 100)");
  return Status::Ok();
}

void FarnebackFlow::expand_frame(ConstPlane8 frame, int slot, bool defer_full_level) {
  const int W = frame.width, H = frame.height;
  full_.resize(W, H);
  parallel_rows(H, [&](int y0, int y1, Scratch&) {
    for (int y = y0; y < y1; ++y) {
      const uint8_t* s = frame.row(y);
      float* d = full_.row(y);
      for (int x = 0; x < W; ++x) d[x] = static_cast<float>(s[x]);
    }
  }, kBalancedGrain);
  for (size_t li = 0; li < levels_.size(); ++li) {
    // The column blocks of this slot are another frame's: iterate_opencv_box copies them anew.
    for (ColumnBlock& b : level_rb_[slot][li]) b.planes = 0;
    if (li == 0 && defer_full_level) continue;
    const auto start = std::chrono::steady_clock::now();
    build_level_image(full_, levels_[li], &level_img_);
    poly_expand(level_img_, &level_r_[slot][5 * li]);
    if (li == 0) full_level_expansion_ = std::chrono::steady_clock::now() - start;
  }
  // A deferred full-resolution level is expanded by iterate_opencv_sweeps, from full_ and
  // into level_img_, which nothing else writes until then; its first deferred_from_ rows
  // here, by every thread (full_level_pre_rows_, balanced after each frame by
  // iterate_opencv_sweeps).
  deferred_slot_ = defer_full_level ? slot : -1;
  if (!defer_full_level) return;
  const Level& lv = levels_[0];
  Plane* r = &level_r_[slot][0];
  level_img_.resize(lv.w, lv.h);
  for (int p = 0; p < 5; ++p) r[p].resize(lv.w, lv.h);
  deferred_from_ = std::min(lv.h, std::max(0, full_level_pre_rows_));
  const auto start = std::chrono::steady_clock::now();
  full_level_expansion_ = std::chrono::steady_clock::duration{0};
  if (deferred_from_ == 0) return;
  parallel_rows(std::min(lv.h, deferred_from_ + poly_n_), [&](int y0, int y1, Scratch& s) {
    grow_blur_scratch(&s, W, lv);
    for (int y = y0; y < y1; ++y) blurred_row(full_, lv, y, level_img_.row(y), s);
  }, kBalancedGrain);
  parallel_rows(deferred_from_, [&](int y0, int y1, Scratch& s) {
    grow_poly_scratch(&s, lv.w);
    for (int y = y0; y < y1; ++y) poly_row(level_img_, r, y, s);
  }, kBalancedGrain);
  full_level_expansion_ = std::chrono::steady_clock::now() - start;
}

bool FarnebackFlow::full_level_follows_sweeps(const FarnebackParams& p) const {
  return pool_ != nullptr && pool_->threads() > 1 && !p.gaussian_window && p.opencv_box_sums &&
         choose_box_split(0) == BoxSplit::kSweeps;
}

void FarnebackFlow::setup(const FarnebackParams& p, int W, int H) {
  t_ = rows_ ? rows_ : &farneback_rows();
  if (poly_n_ != p.poly_n || poly_g_.empty() || poly_sigma_ != p.poly_sigma) {
    farneback_poly_setup(p.poly_n, p.poly_sigma, &poly_g_, &poly_xg_, &poly_xxg_, poly_ig_);
    poly_n_ = p.poly_n;
    poly_sigma_ = p.poly_sigma;
    have_prev_ = false;
  }
  if (prepare_levels(W, H, p)) have_prev_ = false;
  for (auto& slot : level_r_) slot.resize(5 * levels_.size());
  for (auto& slot : level_rb_) slot.resize(levels_.size());
}

Status FarnebackFlow::compute(ConstPlane8 prev, ConstPlane8 next, const FarnebackParams& p, FloatPlane u,
                              FloatPlane v) {
  IRTRACK_RETURN_IF_ERROR(check_plane(prev, "farneback: previous frame"));
  IRTRACK_RETURN_IF_ERROR(check_same_size(prev, next, "farneback: frames"));
  IRTRACK_RETURN_IF_ERROR(check_call(next, p, u, v));
  setup(p, prev.width, prev.height);
  expand_frame(prev, prev_slot_);
  expand_frame(next, 1 - prev_slot_, full_level_follows_sweeps(p));
  solve_levels(p, u, v);
  return Status::Ok();
}

Status FarnebackFlow::compute_next(ConstPlane8 next, const FarnebackParams& p, FloatPlane u, FloatPlane v) {
  IRTRACK_RETURN_IF_ERROR(check_call(next, p, u, v));
  setup(p, next.width, next.height);
  if (!have_prev_ || next.width != stream_w_ || next.height != stream_h_)
    return Status::Error("farneback: compute_next needs an earlier frame of the same size and parameters "
                         "(call push_frame or compute first)");
  expand_frame(next, 1 - prev_slot_, full_level_follows_sweeps(p));
  solve_levels(p, u, v);
  return Status::Ok();
}

Status FarnebackFlow::push_frame(ConstPlane8 frame, const FarnebackParams& p) {
  IRTRACK_RETURN_IF_ERROR(check_plane(frame, "farneback: frame"));
  if (frame.width < 16 || frame.height < 16) return Status::Error("farneback: frames must be at least 16x16");
  setup(p, frame.width, frame.height);
  expand_frame(frame, prev_slot_);
  have_prev_ = true;
  stream_w_ = frame.width;
  stream_h_ = frame.height;
  return Status::Ok();
}

Status FarnebackFlow::reserve(int width, int height, const FarnebackParams& p) {
  if (width < 16 || height < 16) return Status::Error("farneback: reserve needs a size of at least 16x16");
  const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
  std::vector<uint8_t> flat(n, 128);
  std::vector<float> u(n), v(n);
  const ConstPlane8 frame{flat.data(), width, height, width};
  const FloatPlane pu{u.data(), width, height, width}, pv{v.data(), width, height, width};
  const BoxSplit chosen = box_split_;
  const bool several_threads = pool_ != nullptr && pool_->threads() > 1;
  // Two calls: each writes both frame slots, yet without reserve the second call of a stream
  // still touched ~640 new pages at 640x512 (a throwaway count of minor faults per call).
  // Then one under each other split, which write parts of the buffers the first one grew.
  const BoxSplit splits[] = {BoxSplit::kColumns, BoxSplit::kColumns, BoxSplit::kPipeline, BoxSplit::kSweeps};
  Status st = Status::Ok();
  for (size_t k = 0; st.ok() && k < (several_threads ? 4u : 2u); ++k) {
    box_split_ = splits[k];
    st = compute(frame, frame, p, pu, pv);
  }
  box_split_ = chosen;
  std::fill(split_timing_.begin(), split_timing_.end(), SplitTiming{});
  std::fill(split_shift_.begin(), split_shift_.end(), pending_shift_);
  std::fill(sweep_lead_.begin(), sweep_lead_.end(), 0);
  full_level_pre_rows_ = 0;
  have_prev_ = false;
  return st;
}

void FarnebackFlow::solve_levels(const FarnebackParams& p, FloatPlane u, FloatPlane v) {
  const int W = u.width, H = u.height;
  const int m = p.winsize / 2;
  const float box_scale = static_cast<float>(1.0 / (p.winsize * p.winsize));
  const float up = static_cast<float>(1.0 / p.pyr_scale);
  for (size_t li = levels_.size(); li-- > 0;) {
    const Level& lv = levels_[li];
    const int w = lv.w, h = lv.h;
    u_.resize(w, h);
    v_.resize(w, h);
    if (li + 1 < levels_.size()) {
      // Coarser flow, bilinearly resampled (horizontal, then vertical, as cv::resize) and
      // scaled to this level's pixels.
      const LinearTaps& xt = lv.flow_x;
      const LinearTaps& yt = lv.flow_y;
      parallel_rows(h, [&](int y0, int y1, Scratch& sc) {
        for (auto* buf : {&sc.a, &sc.b}) grow(buf, w);
        for (int pl = 0; pl < 2; ++pl) {
          const Plane& src = pl == 0 ? pu_ : pv_;
          Plane& d = pl == 0 ? u_ : v_;
          // Source rows are Plane rows: the resampler's read one past a row's last tap stays
          // inside the plane or its padding.
          auto resampled_row = [&](int sy, float* o) {
            t_->resample_row(src.row(sy), xt.index.data(), xt.frac.data(), o, w);
          };
          SourceRowCache cache(sc.a.data(), sc.b.data());
          for (int y = y0; y < y1; ++y) {
            const int sy = yt.index[static_cast<size_t>(y)];
            const float f = yt.frac[static_cast<size_t>(y)];
            const float* r0 = cache.get(sy, resampled_row);
            float* o = d.row(y);
            if (f == 0.0f) {  // clamped edge rows only
              for (int x = 0; x < w; ++x) o[x] = r0[x] * up;
            } else {
              const float* r1 = cache.get(sy + 1, resampled_row);
              r0 = cache.get(sy, resampled_row);  // may have been evicted by the fetch of sy + 1
              t_->blend_rows(r0, r1, f, up, o, w);
            }
          }
        }
      }, kBalancedGrain);
    } else if (p.use_initial_flow) {
      // Area-average the given full-resolution flow down to this level, scaled.
      const double fx = static_cast<double>(W) / w, fy = static_cast<double>(H) / h;
      for (int pl = 0; pl < 2; ++pl) {
        const FloatPlane& src = pl == 0 ? u : v;
        Plane& d = pl == 0 ? u_ : v_;
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x) {
            const double x0 = x * fx, x1 = (x + 1) * fx, y0 = y * fy, y1 = (y + 1) * fy;
            double acc = 0;
            for (int sy = static_cast<int>(y0); sy < std::min(H, static_cast<int>(std::ceil(y1))); ++sy) {
              const double wy = std::min<double>(sy + 1, y1) - std::max<double>(sy, y0);
              for (int sx = static_cast<int>(x0); sx < std::min(W, static_cast<int>(std::ceil(x1))); ++sx) {
                const double wx = std::min<double>(sx + 1, x1) - std::max<double>(sx, x0);
                acc += wx * wy * src.row(sy)[sx];
              }
            }
            d.row(y)[x] = static_cast<float>(acc / (fx * fy)) * static_cast<float>(lv.scale);
          }
      }
    } else {
      std::fill(u_.begin(), u_.begin() + static_cast<ptrdiff_t>(w) * h, 0.0f);
      std::fill(v_.begin(), v_.begin() + static_cast<ptrdiff_t>(w) * h, 0.0f);
    }
    r0_ = &level_r_[prev_slot_][5 * li];
    r1_ = &level_r_[1 - prev_slot_][5 * li];
    r0b_ = &level_rb_[prev_slot_][li];
    r1b_ = &level_rb_[1 - prev_slot_][li];
    flow_in_blocks_ = false;
    level_shift_ = split_shift_[li];
    part_busy_[0] = part_busy_[1] = std::chrono::steady_clock::duration{0};
    // Each iteration: matrices from the current flow, window average, solve (OpenCV's
    // UpdateMatrices + UpdateFlow, fused into one sweep).
    const bool opencv_box = !p.gaussian_window && p.opencv_box_sums;
    // Every split's buffers before the first frame that might take it (kAuto tries each).
    if (opencv_box && pool_ != nullptr && pool_->threads() > 1) grow_sweep_counters(p.iterations);
    // The next frame's full-resolution level, if its expansion was left to the sweeps: that
    // was decided from this level's split (full_level_follows_sweeps), which it keeps.
    const bool follow = li == 0 && deferred_slot_ >= 0;
    const BoxSplit split = follow ? BoxSplit::kSweeps : opencv_box ? choose_box_split(li) : BoxSplit::kColumns;
    split_used_[li] = split;
    const auto started = std::chrono::steady_clock::now();
    // The full-resolution level is timed with the part of the next frame's expansion made
    // before it (all of it for the splits other than the sweeps), so that kAuto compares like
    // with like.
    const auto expansion = li == 0 ? full_level_expansion_ : std::chrono::steady_clock::duration{0};
    if (opencv_box && split == BoxSplit::kSweeps) {
      iterate_opencv_sweeps(li, m, p.winsize, p.iterations, follow);
    } else {
      for (int it = 0; it < p.iterations; ++it) {
        if (opencv_box && split == BoxSplit::kPipeline) iterate_opencv_pipeline(m, p.winsize);
        else if (opencv_box) iterate_opencv_box(m, p.winsize);
        else iterate(m, p.gaussian_window ? 1.0f : box_scale, p.gaussian_window ? window_.data() : nullptr);
      }
    }
    if (flow_in_blocks_) {  // each part's own columns back into the planes
      const int parts = column_parts(w);  // > 1: chunk k of parts to thread k
      pool_->parallel_for(static_cast<size_t>(parts), [&](size_t b, size_t e, int) {
        for (size_t k = b; k < e; ++k) {
          const int x0 = column_part_begin(static_cast<int>(k), parts, w);
          const int x1 = column_part_begin(static_cast<int>(k) + 1, parts, w);
          const ColumnBlock& f = flow_b_[k];
          for (int y = 0; y < h; ++y) {
            std::memcpy(u_.row(y) + x0, f.row(0, y) + x0, static_cast<size_t>(x1 - x0) * sizeof(float));
            std::memcpy(v_.row(y) + x0, f.row(1, y) + x0, static_cast<size_t>(x1 - x0) * sizeof(float));
          }
        }
      });
      flow_in_blocks_ = false;
    }
    if (opencv_box) record_box_split(li, split, std::chrono::steady_clock::now() - started + expansion);
    // Two parts: move their boundary 16 columns towards the part that worked less (content and
    // the two CPUs' speeds both differ), for the next frame. Where the columns are split
    // changes no bits, only the time.
    if (opencv_box && split == BoxSplit::kColumns && column_parts(w) == 2) {
      const auto b0 = part_busy_[0].count(), b1 = part_busy_[1].count();
      if (b0 * 100 > b1 * 104) split_shift_[li] -= 16;
      else if (b1 * 100 > b0 * 104) split_shift_[li] += 16;
      split_shift_[li] = std::max(-max_split_shift(w), std::min(max_split_shift(w), split_shift_[li]));
    }
    std::swap(u_, pu_);
    std::swap(v_, pv_);
  }
  parallel_rows(H, [&](int y0, int y1, Scratch&) {
    for (int y = y0; y < y1; ++y) {
      std::memcpy(u.row(y), pu_.row(y), static_cast<size_t>(W) * sizeof(float));
      std::memcpy(v.row(y), pv_.row(y), static_cast<size_t>(W) * sizeof(float));
    }
  }, kBalancedGrain);
  // The next frame of this call is the previous frame of a following compute_next.
  prev_slot_ = 1 - prev_slot_;
  have_prev_ = true;
  stream_w_ = W;
  stream_h_ = H;
}

}  // namespace irtrack

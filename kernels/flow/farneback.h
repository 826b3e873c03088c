// Dense optical flow by Farneback's polynomial expansion, written here (no OpenCV), following
// the algorithm of OpenCV's calcOpticalFlowFarneback (4.x CPU path) step by step:
//  * level count reduced while the coarsest level stays >= 32 px on both sides;
//  * level k: the full-resolution image blurred with a Gaussian (sigma = (1/scale - 1) / 2,
//    size round(5 sigma) | 1, at least 3; reflect-101 borders) and resampled bilinearly to
//    round(W*scale) x round(H*scale) (only the samples the resize reads are computed);
//  * polynomial expansion (poly_n, poly_sigma) into 5 coefficient planes;
//  * the flow of the coarser level resampled and scaled by 1/pyr_scale (or the initial flow,
//    area-resampled, with use_initial_flow; else zero);
//  * `iterations` rounds of: window average (box, or Gaussian with gaussian_window) of the
//    motion matrices, 2x2 solve, matrix update with the new flow.
// Where rounding matters it is OpenCV's: the polynomial expansion keeps OpenCV's float/double
// mix, and the box window (by default) its running float64 sums and float64 solve, because
// on rank-deficient windows (structure constant along one axis) the solve amplifies rounding
// residue ~1000x. Differences that stay within the tests' tolerance: separable blurs run
// vertical-then-horizontal, and only the samples the resampling reads are computed. With
// opencv_box_sums = false the iteration is one fused sweep (matrices made row by row in a
// ring, never stored) with float32 sliding box sums restarted every 16 rows and a float32
// solve: faster, same endpoint accuracy, but maps of rank-deficient extremes can differ.
// All ISAs and all thread counts give bit-identical flow in both modes.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <memory>
#include <vector>

#include "kernels/common/aligned_vector.h"
#include "kernels/common/plane.h"
#include "kernels/common/thread_pool.h"
#include "kernels/flow/farneback_rows.h"
#include "kernels/flow/farneback_setup.h"

namespace irtrack {

struct FarnebackParams {
  double pyr_scale = 0.5;
  int levels = 5;
  int winsize = 9;
  int iterations = 5;
  int poly_n = 5;
  double poly_sigma = 1.1;
  bool gaussian_window = false;   // OPTFLOW_FARNEBACK_GAUSSIAN
  bool use_initial_flow = false;  // OPTFLOW_USE_INITIAL_FLOW: u, v hold the initial flow
  // Box window only: OpenCV's running float64 sums (its rounding, bit for bit) instead of the
  // faster float32 sliding sums. Matters on rank-deficient windows, where the solve
  // amplifies rounding and OpenCV's flow is set by its sums' drift (see the file comment).
  bool opencv_box_sums = true;
};

using FloatPlane = PlaneView<float>;

class FarnebackFlow {
 public:
  // Flow from `prev` to `next` (same size, >= 16x16) into u (x) and v (y), full size.
  Status compute(ConstPlane8 prev, ConstPlane8 next, const FarnebackParams& params, FloatPlane u,
                 FloatPlane v);
  // Streaming use (a video): the flow from the previous frame — the `next` of the last
  // compute/compute_next, or the frame given to push_frame — to `next`. The previous frame's
  // pyramid and expansion are kept, so each frame is expanded once; results are identical
  // to compute(previous, next).
  Status compute_next(ConstPlane8 next, const FarnebackParams& params, FloatPlane u, FloatPlane v);
  Status push_frame(ConstPlane8 frame, const FarnebackParams& params);
  // Sets up every buffer a width x height stream with `params` uses at this thread pool's
  // size, and touches it, so a video's first flows run at the speed of the later ones (without
  // it the first call pays for tens of MB of first-use page faults: 80-190 ms, the second
  // ~20 ms, against ~8-13 ms later). Runs the flow of two flat frames (allocating them)
  // twice, then under each other box split the chooser may take, and forgets it: the next
  // call starts a new stream (push_frame or compute) and the split chooser starts afresh.
  // Call it before the first frame when the size is known; it changes no result.
  Status reserve(int width, int height, const FarnebackParams& params);
  void set_rows(const FarnebackRowTable* rows) { rows_ = rows; }
  void set_thread_pool(ThreadPool* pool) { pool_ = pool; }
  // At 2 threads the OpenCV-compatible box splits each level's columns in two, the boundary
  // moving by 16 columns after each frame towards the part that took less time, at most a
  // quarter of the level's width either way. This sets every level's offset from the even
  // split (columns, a multiple of 16 towards zero, then limited to that range; for tests —
  // the flow's bits never depend on it).
  void set_split_shift(int columns) {
    pending_shift_ = columns / 16 * 16;
    std::fill(split_shift_.begin(), split_shift_.end(), pending_shift_);
  }

  // How several threads share the OpenCV-compatible box (the default window): each level's
  // columns split into parts, one per thread; a pipeline, one thread summing and solving
  // while the others make the next rows' matrices; or whole sweeps, the level's iterations on
  // the threads in turn, each following the one before down the rows. On this VM which one is
  // fastest changes with the minutes (see iterate_opencv_pipeline and iterate_opencv_sweeps),
  // so by default (kAuto) each level times all three and keeps the fastest, trying one of the
  // others again every 32 frames (128 while it is more than 20 % slower). The flow's bits
  // never depend on the choice; forcing one is for tests and benchmarks.
  enum class BoxSplit { kAuto, kColumns, kPipeline, kSweeps };
  void set_box_split(BoxSplit split) { box_split_ = split; }
  // The split the last call used at pyramid level `level` (0: full resolution; kColumns at
  // one thread and for the other windows).
  BoxSplit last_box_split(int level) const {
    return level >= 0 && level < static_cast<int>(split_used_.size()) ? split_used_[static_cast<size_t>(level)]
                                                                        : BoxSplit::kColumns;
  }

  // With whole sweeps, the thread that runs sweep 0 (then every threads-th): by default, per
  // level, the one measured fastest per sweep in the last call (see next_sweep_lead). This
  // fixes it (`thread` in [0, threads), or -1 for the default; for tests — the flow's bits
  // never depend on it).
  void set_sweep_lead(int thread) { lead_fixed_ = thread; }
  // With whole sweeps on several threads the next frame's full-resolution level is expanded
  // beside its sweeps: its first `rows` rows with the other levels, by every thread, the rest
  // by the thread of rank 1 while sweep 0 follows it down (balanced after each frame, so this
  // holds for the next call only; for tests — the flow's bits never depend on it).
  void set_full_level_pre_rows(int rows) { full_level_pre_rows_ = rows; }
  // The lead the next call's sweeps take at pyramid level `level` (with none fixed).
  int sweep_lead(int level) const {
    return level >= 0 && level < static_cast<int>(sweep_lead_.size()) ? sweep_lead_[static_cast<size_t>(level)] : 0;
  }
  // One thread's part of a call's sweeps: its busy time (its waits left out) and how many it ran.
  struct SweepBusy {
    std::chrono::steady_clock::duration busy{0};
    int sweeps = 0;
  };
  // The next lead after a call with `busy` per thread: the thread with the lowest busy time
  // per sweep if that is more than 3 % below the current lead's, else the current lead.
  static int next_sweep_lead(const std::vector<SweepBusy>& busy, int lead);

  // How many rows below a matrix row the matrix update's taps can read in the next frame's
  // expansion when the flow moves at most max_down rows down (h: the level's height, returned
  // when the flow is unbounded): how far sweep 0 stays behind that expansion.
  static int rows_read_below(float max_down, int h);

  // The pyramid sizes compute() will use for a W x H input (for tests and tools).
  static int level_count(int width, int height, const FarnebackParams& params);

 private:
  // A float plane with kPad readable floats before and after it: the vector matrix update
  // loads a few columns beyond a row's ends (values it then discards). Row 0 starts on a
  // 64-byte boundary, so with widths a multiple of 16 every row does (the matrix update's
  // aligned loads).
  struct Plane {
    static constexpr size_t kPad = 64;  // floats, a whole number of cache lines
    AlignedVector<float> data;
    int w = 0, h = 0;
    void resize(int nw, int nh) {
      w = nw;
      h = nh;
      if (data.size() < static_cast<size_t>(nw) * nh + 2 * kPad) data.resize(static_cast<size_t>(nw) * nh + 2 * kPad);
    }
    float* begin() { return data.data() + kPad; }
    float* row(int y) { return begin() + static_cast<ptrdiff_t>(y) * w; }
    const float* row(int y) const { return data.data() + kPad + static_cast<ptrdiff_t>(y) * w; }
  };
  // Per-thread scratch rows, on cache-line boundaries (box_rows_f64 ran 30 % faster on
  // aligned rows than on rows split across lines, in a throwaway harness).
  struct Scratch {
    AlignedVector<float> a, b, c, d, ext[5];
    AlignedVector<float> ring[5];       // motion-matrix rows of the iteration sweeps
    AlignedVector<double> vsum[5];      // running vertical sums of the OpenCV-compatible box
    AlignedVector<double> box_scratch;  // box_rows_f64's transposed columns
    std::vector<const float*> ptrs;
    // Plane p's slot for matrix row q in a ring of ring_rows rows of w floats.
    float* ring_row(int p, int q, int ring_rows, int w) {
      return ring[p].data() + static_cast<ptrdiff_t>(q % ring_rows) * w;
    }
    std::array<double*, 5> vsum_rows() {
      return {vsum[0].data(), vsum[1].data(), vsum[2].data(), vsum[3].data(), vsum[4].data()};
    }
  };

  // Columns [x0, x1) of `planes` planes of h rows stored apart: rows of `stride` floats (a
  // multiple of 16) on 64-byte boundaries, with readable padding around. One thread's block of
  // planes split by columns (see iterate_opencv_box), copied from the planes once per frame:
  // on this VM two threads sweeping the two column halves of shared planes each ran about
  // 1.5x slower than on blocks of their own (a throwaway harness of the level-0 sweep). Not
  // for sharing: one thread alone reads a column half of planes (1280-byte runs 2560 bytes
  // apart) 1.5x slower than a row half (bench_memory's BM_PlaneRead).
  struct ColumnBlock {
    static constexpr size_t kPad = 64;
    AlignedVector<float> data;
    int x0 = 0, x1 = 0, h = 0, planes = 0, stride = 0;
    // Columns [nx0, nx1); the storage is sized for `widest` columns (>= nx1 - nx0) so that
    // later shapes up to that wide reuse it.
    void shape(int nx0, int nx1, int nh, int nplanes, int widest) {
      x0 = nx0;
      x1 = nx1;
      h = nh;
      planes = nplanes;
      stride = (nx1 - nx0 + 15) / 16 * 16;
      const size_t widest_stride = static_cast<size_t>((std::max(widest, nx1 - nx0) + 15) / 16 * 16);
      const size_t size = widest_stride * nh * nplanes + 2 * kPad;
      if (data.size() < size) data.resize(size);
    }
    bool has(int nx0, int nx1, int nh) const { return x0 == nx0 && x1 == nx1 && h == nh && planes > 0; }
    // Row y of plane p, indexed by image column: row(p, y)[x] for x in [x0, x1).
    float* row(int p, int y) {
      return data.data() + kPad + (static_cast<ptrdiff_t>(p) * h + y) * stride - x0;
    }
    const float* row(int p, int y) const {
      return data.data() + kPad + (static_cast<ptrdiff_t>(p) * h + y) * stride - x0;
    }
  };
  // One column part of a level: its own columns [x0, x1), the columns its sweeps make matrix
  // rows of [lo, hi) (box_slid_columns), and its block of R planes [b0, b1), wide enough for the
  // matrix update's contiguous taps around [lo, hi).
  struct PartColumns {
    int x0, x1, lo, hi, b0, b1;
  };
  // Part k with its boundaries `shift` columns off the even split (see column_part_begin), or
  // where this level's balance moved them (level_shift_).
  PartColumns part_columns(int k, int parts, int w, int m, int shift) const;
  PartColumns part_columns(int k, int parts, int w, int m) const { return part_columns(k, parts, w, m, level_shift_); }
  // The widest [lo, hi) and [b0, b1) part k can have at any shift (x0, x1 unset): its blocks
  // are allocated that wide once, so a moving boundary never reallocates them mid-stream.
  PartColumns widest_part_columns(int k, int parts, int w, int m) const;
  // Whether a level w wide uses column blocks with window radius m: columns split over several
  // parts whose halos lie within their neighbours' own columns (one neighbour holds each
  // halo's flow).
  bool use_blocks(int w, int m) const;

  // fn(row_begin, row_end, scratch) over contiguous row chunks, one per thread; with grain > 0
  // balanced (ThreadPool::parallel_for_balanced: several calls per thread, pieces of at least
  // `grain` rows moving to a thread done early) — for rows whose values do not depend on the
  // range they are computed in.
  template <class F>
  void parallel_rows(int rows, const F& fn, int grain = 0);
  // The OpenCV-compatible box splits each level's columns into parts, part k on thread k
  // (see iterate_opencv_box): column_parts(w) parts of a level w wide; part k is
  // [column_part_begin(k), column_part_begin(k + 1)). Every other step splits rows: on this
  // VM the vertical passes (blurs, polynomial expansion) split into column halves of the
  // planes took 2-3x the CPU time they take at 1 thread (perf of the 2-thread pair; the
  // column halves' short runs, as BM_PlaneRead).
  int column_parts(int w) const;
  int column_part_begin(int k, int parts, int w, int shift) const;
  int column_part_begin(int k, int parts, int w) const { return column_part_begin(k, parts, w, level_shift_); }
  // The furthest two parts' boundary moves from the even split, either way: a quarter of the
  // level, in whole vectors.
  static int max_split_shift(int w);
  // Everything about one pyramid level that depends only on sizes and parameters, computed
  // once per input size (so a steady stream of frames allocates nothing).
  struct Level {
    int w = 0, h = 0;
    double scale = 1;
    std::vector<float> blur;         // half Gaussian kernel applied before resampling
    LinearTaps image_x, image_y;     // full-resolution image -> this level
    LinearTaps flow_x, flow_y;       // next coarser level's flow -> this level
  };
  // Returns true when the level setup changed (cached expansions are then stale).
  bool prepare_levels(int width, int height, const FarnebackParams& params);
  Status check_call(ConstPlane8 next, const FarnebackParams& params, FloatPlane u, FloatPlane v);
  void setup(const FarnebackParams& params, int width, int height);
  // Frame's pyramid and expansion into level_r_[slot]; with defer_full_level all but the
  // full-resolution level, which iterate_opencv_sweeps expands while its first sweep runs
  // (deferred_slot_).
  void expand_frame(ConstPlane8 frame, int slot, bool defer_full_level = false);
  // Whether the next frame's full-resolution expansion can follow its level's sweeps: several
  // threads, the OpenCV box and whole sweeps at level 0.
  bool full_level_follows_sweeps(const FarnebackParams& params) const;
  // The deferred full-resolution level of frame `slot` from row `first` on, row by row on this
  // thread (its scratch s), each row's count published in *ready once its 5 planes are written.
  void expand_full_level_rows(int slot, int first, Scratch& s, std::atomic<int>* ready);
  void solve_levels(const FarnebackParams& params, FloatPlane u, FloatPlane v);
  void build_level_image(const Plane& full, const Level& level, Plane* out);
  // Source row sy of `full` blurred and resampled to the level's width (OpenCV's per-level
  // GaussianBlur then resize, one row), into dst; s sized by grow_blur_scratch.
  void blurred_row(const Plane& full, const Level& level, int sy, float* dst, Scratch& s) const;
  static void grow_blur_scratch(Scratch* s, int full_width, const Level& level);
  void poly_expand(const Plane& img, Plane* r);
  // Row y of img's polynomial expansion into the 5 planes r; s sized by grow_poly_scratch.
  void poly_row(const Plane& img, Plane* r, int y, Scratch& s) const;
  void grow_poly_scratch(Scratch* s, int w) const;
  // FarnebackUpdateMatrices of row y (current level, current flow) into `out`, columns
  // [x_begin, x_end); with part >= 0 from that column part's blocks.
  void update_matrix_row(int y, float* const out[5], int x_begin, int x_end, int part = -1) const;
  // One Farneback iteration at the current level: (u_, v_) -> new flow in (u_, v_).
  void iterate(int m, float scale, const float* kernel);
  // The same iteration with OpenCV's running float64 box sums, columns split over threads.
  void iterate_opencv_box(int m, int winsize);
  // The same with the threads in a pipeline over the rows (at least 2 threads).
  void iterate_opencv_pipeline(int m, int winsize);
  // All `iterations` of level li at once, each a whole-width sweep on one thread (sweep s on
  // the thread of rank s mod threads counted from the level's lead), each following the one
  // before down the rows (at least 2 threads); then the level's next lead from the threads'
  // busy times.
  void iterate_opencv_sweeps(size_t li, int m, int winsize, int iterations, bool expand_next = false);
  // A box sweep's buffers in s: the ring of matrix rows w wide (room for either sweep's
  // ring), the vertical sums, box_rows_f64's scratch, the row pointers.
  static void grow_box_scratch(Scratch* s, int w, int m);
  // part_solved_ with room for either box split at the pool's thread count.
  void grow_part_counters();
  // sweep_solved_ with room for `iterations` sweeps, sweep_busy_ with one entry per thread.
  void grow_sweep_counters(int iterations);
  // Batch j of either sweep, on columns [lo, hi) of the matrix rows in a ring (ring(p, q):
  // plane p of matrix row q): at j == 0 the vertical sums' start from rows 0 .. m - 1, then
  // box_rows_f64 of the batch's rows on `span`, row y's new flow into flow_row(0 or 1, y).
  template <class Ring, class FlowRow>
  void box_batch(int j, int m, double scale, const Ring& ring, double* const vsum[5], int lo, int hi,
                 const BoxSpan& span, const FlowRow& flow_row, Scratch& s) const;
  // The box split this frame uses at level li (kAuto resolved), and the time it took.
  BoxSplit choose_box_split(size_t li) const;
  void record_box_split(size_t li, BoxSplit used, std::chrono::steady_clock::duration took);

  const FarnebackRowTable* rows_ = nullptr;
  const FarnebackRowTable* t_ = nullptr;  // resolved for the current call
  ThreadPool* pool_ = nullptr;
  std::vector<Scratch> scratch_;
  Plane full_;             // the frame being expanded, as float
  Plane level_img_;        // one image at the current level
  // The slot whose full-resolution level is still to expand (-1: none), the time the last
  // full-resolution expansion made in expand_frame took, and the rows iterate_opencv_sweeps'
  // expansion of that level has made.
  int deferred_slot_ = -1;
  int deferred_from_ = 0;        // its rows before this were expanded with the other levels
  int full_level_pre_rows_ = 0;  // how many that is for the next frame
  std::chrono::steady_clock::duration full_level_expansion_{0};
  std::atomic<int> next_rows_expanded_{0};
  // Polynomial coefficients, 5 planes per level, of two frames: slot prev_slot_ holds the
  // previous frame, the other slot the next one.
  std::vector<Plane> level_r_[2];
  int prev_slot_ = 0;
  bool have_prev_ = false;
  int stream_w_ = 0, stream_h_ = 0;
  const Plane* r0_ = nullptr;  // the current level's planes of each frame
  const Plane* r1_ = nullptr;
  // With column blocks: the same per part (level_rb_[slot][level][part], 5 planes each; copied
  // from the planes by the first iteration that needs them), and the flow at this level per
  // part (2 planes: u, v) and the flow an iteration writes.
  std::vector<std::vector<ColumnBlock>> level_rb_[2];
  std::vector<ColumnBlock>* r0b_ = nullptr;
  std::vector<ColumnBlock>* r1b_ = nullptr;
  std::vector<ColumnBlock> flow_b_, next_flow_b_;
  bool flow_in_blocks_ = false;  // the level's current flow is in flow_b_, not u_ and v_
  // Two column parts' boundary offset per level (columns, a multiple of 16), balanced after
  // each frame from the parts' busy time in its iterations; the current level's offset.
  std::vector<int> split_shift_;
  int pending_shift_ = 0;  // set_split_shift's offset, for levels made after it
  int level_shift_ = 0;
  std::chrono::steady_clock::duration part_busy_[2] = {};
  BoxSplit box_split_ = BoxSplit::kAuto;
  // Per level, for kAuto: the last kSamples times of the level's iterations with each split
  // ([k] for kSplitOrder[k]), how many there are, frames since one other than the fastest
  // ran, and which of the others the next try takes.
  static constexpr int kSplits = 3;
  static constexpr BoxSplit kSplitOrder[kSplits] = {BoxSplit::kColumns, BoxSplit::kPipeline, BoxSplit::kSweeps};
  struct SplitTiming {
    static constexpr int kSamples = 4;
    double ms[kSplits][kSamples] = {};
    int count[kSplits] = {};
    int since_other = 0;
    int next_other = 0;
    // The fastest of a split's last samples: noise here only adds time (a frame that paid for
    // an allocation or that the VM descheduled; runs of them last several frames, which a
    // median of three let through).
    double estimate(int k) const;
    // The split with the lowest estimate among those timed (0 when none is).
    int fastest() const;
  };
  std::vector<SplitTiming> split_timing_;
  std::vector<BoxSplit> split_used_;  // per level, by the last call
  Plane u_, v_, pu_, pv_;  // flow at this level and the previous (coarser) one
  Plane nu_, nv_;          // the flow an iteration writes
  // The OpenCV-compatible box over threads: batches each column part has solved (the
  // pipeline: [0] batches solved, [t] stages helper t has made), and per batch the
  // horizontal running sums handed from one part to the next (BoxSpan::run).
  std::unique_ptr<std::atomic<int>[]> part_solved_;
  int part_solved_size_ = 0;
  // Per level the thread that runs sweep 0 of iterate_opencv_sweeps, set_sweep_lead's thread
  // (-1: none), and each thread's busy time in the last sweeps.
  std::vector<int> sweep_lead_;
  int lead_fixed_ = -1;
  std::vector<SweepBusy> sweep_busy_;
  // Batches each sweep of iterate_opencv_sweeps has solved.
  std::unique_ptr<std::atomic<int>[]> sweep_solved_;
  int sweep_solved_size_ = 0;
  std::vector<double> box_run_;
  std::vector<Level> levels_;  // [0] full resolution ... [back] coarsest
  double level_key_[6] = {-1, -1, -1, -1, -1, -1};
  std::vector<float> window_;  // Gaussian window weights (gaussian_window only)
  std::vector<float> poly_g_, poly_xg_, poly_xxg_;
  double poly_ig_[4] = {0, 0, 0, 0};
  int poly_n_ = 0;
  double poly_sigma_ = -1;
};

}  // namespace irtrack

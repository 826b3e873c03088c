// Farneback flow end to end without OpenCV: bit-identical across ISAs and thread counts,
// recovers known shifts of synthetic textures, and rejects bad input clearly.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "kernels/flow/farneback.h"
#include "kernels/flow/flow_normalize.h"

namespace irtrack {
namespace {

// A textured image sampled at (x - dx, y - dy): the second frame of a pair moved by
// (dx, dy) px. Strong gradients at periods of 20-60 px, where Farneback's quadratic model
// holds; `seed` varies the phases.
std::vector<uint8_t> texture(int w, int h, double dx, double dy, uint32_t seed) {
  const double p1 = 0.7 * seed, p2 = 1.3 * seed;
  std::vector<uint8_t> img(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double X = x - dx, Y = y - dy;
      const double v = 128 + 40 * std::sin(0.21 * X + 0.13 * Y + p1) + 30 * std::cos(0.11 * X - 0.27 * Y + p2) +
                       20 * std::sin(0.085 * X + 0.06 * Y);
      img[static_cast<size_t>(y) * w + x] = static_cast<uint8_t>(std::lrint(v));
    }
  return img;
}

struct Flow {
  std::vector<float> u, v;
  Flow(int w, int h) : u(static_cast<size_t>(w) * h), v(static_cast<size_t>(w) * h) {}
  bool operator==(const Flow& o) const {  // bit for bit
    return u.size() == o.u.size() && v.size() == o.v.size() &&
           std::memcmp(u.data(), o.u.data(), u.size() * sizeof(float)) == 0 &&
           std::memcmp(v.data(), o.v.data(), v.size() * sizeof(float)) == 0;
  }
};

Flow run(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, int w, int h, const FarnebackParams& p,
         const FarnebackRowTable* rows, ThreadPool* pool,
         FarnebackFlow::BoxSplit split = FarnebackFlow::BoxSplit::kAuto) {
  Flow f(w, h);
  FarnebackFlow ff;
  ff.set_rows(rows);
  ff.set_thread_pool(pool);
  ff.set_box_split(split);
  const Status st = ff.compute({a.data(), w, h, w}, {b.data(), w, h, w}, p, {f.u.data(), w, h, w}, {f.v.data(), w, h, w});
  EXPECT_TRUE(st.ok()) << st.message();
  return f;
}

const char* split_name(FarnebackFlow::BoxSplit split) {
  switch (split) {
    case FarnebackFlow::BoxSplit::kAuto: return "auto";
    case FarnebackFlow::BoxSplit::kColumns: return "columns";
    case FarnebackFlow::BoxSplit::kPipeline: return "pipeline";
    case FarnebackFlow::BoxSplit::kSweeps: return "sweeps";
  }
  return "?";
}

TEST(Farneback, EveryIsaAndThreadCountGivesTheReferenceBits) {
  // (283 wide: 2 and 4 column parts at 2 and 4 threads, with column blocks; with winsize 151
  // their halos reach past the neighbours' columns, so the parts share the planes instead.
  // Every case with each way several threads share the box: column parts and the pipeline.)
  struct Case { int w, h; bool gaussian; int poly_n; bool opencv_sums; int winsize = 9; };
  for (const Case c : {Case{16, 16, false, 5, true}, Case{37, 23, false, 5, true}, Case{80, 64, true, 7, true},
                       Case{160, 128, false, 5, true}, Case{160, 128, false, 5, false}, Case{37, 23, false, 7, false},
                       Case{283, 41, false, 5, true}, Case{283, 41, false, 5, true, 151}}) {
    const auto a = texture(c.w, c.h, 0, 0, 1), b = texture(c.w, c.h, 1.3, -0.7, 1);
    FarnebackParams p;
    p.gaussian_window = c.gaussian;
    p.opencv_box_sums = c.opencv_sums;
    p.poly_n = c.poly_n;
    p.poly_sigma = c.poly_n == 7 ? 1.5 : 1.1;
    p.winsize = c.winsize;
    const Flow ref = run(a, b, c.w, c.h, p, &farneback_rows_reference(), nullptr);
    for (Isa isa : available_isas())
      for (int threads : {1, 2, 4}) {
        ThreadPool pool(threads);
        for (auto split : {FarnebackFlow::BoxSplit::kColumns, FarnebackFlow::BoxSplit::kPipeline,
                           FarnebackFlow::BoxSplit::kSweeps}) {
          if (threads == 1 && split != FarnebackFlow::BoxSplit::kColumns) continue;  // one thread has no split
          const Flow got = run(a, b, c.w, c.h, p, &farneback_rows_for(isa), &pool, split);
          ASSERT_TRUE(ref == got) << isa_name(isa) << " threads " << threads << " " << c.w << "x" << c.h << " "
                                  << split_name(split);
        }
      }
  }
}

// Two column parts split anywhere (the boundary normally follows the parts' measured time):
// the same bits, including splits whose halos reach past the neighbour (shared planes) and
// offsets clamped at the 64-column minimum.
TEST(Farneback, TwoColumnPartsSplitAnywhereGiveTheReferenceBits) {
  const int w = 283, h = 70;
  const auto a = texture(w, h, 0, 0, 4), b = texture(w, h, 1.1, 0.6, 4);
  const Flow ref = run(a, b, w, h, FarnebackParams{}, &farneback_rows_reference(), nullptr);
  ThreadPool pool(2);
  for (int shift : {-200, -64, -16, 16, 48, 96, 200}) {
    Flow got(w, h);
    FarnebackFlow ff;
    ff.set_thread_pool(&pool);
    ff.set_split_shift(shift);
    ASSERT_TRUE(ff.compute({a.data(), w, h, w}, {b.data(), w, h, w}, FarnebackParams{}, {got.u.data(), w, h, w},
                           {got.v.data(), w, h, w}).ok());
    ASSERT_TRUE(ref == got) << "shift " << shift;
  }
}

// Whole sweeps with any thread leading (the default moves the lead to the thread measured
// fastest): the same bits, at 2 and 3 threads, with 5 iterations (the lead runs one more
// sweep than the others) and 4 (at 3 threads two of them one more).
TEST(Farneback, WholeSweepsLedByAnyThreadGiveTheReferenceBits) {
  const int w = 160, h = 128;
  const auto a = texture(w, h, 0, 0, 6), b = texture(w, h, -0.9, 1.4, 6);
  for (int iterations : {5, 4}) {
    FarnebackParams p;
    p.iterations = iterations;
    const Flow ref = run(a, b, w, h, p, &farneback_rows_reference(), nullptr);
    for (int threads : {2, 3}) {
      ThreadPool pool(threads);
      for (int lead = 0; lead < threads; ++lead) {
        Flow got(w, h);
        FarnebackFlow ff;
        ff.set_thread_pool(&pool);
        ff.set_box_split(FarnebackFlow::BoxSplit::kSweeps);
        ff.set_sweep_lead(lead);
        ASSERT_TRUE(ff.compute({a.data(), w, h, w}, {b.data(), w, h, w}, p, {got.u.data(), w, h, w},
                               {got.v.data(), w, h, w}).ok());
        ASSERT_TRUE(ref == got) << "threads " << threads << " lead " << lead << " iterations " << iterations;
      }
    }
  }
}

// The next frame's full-resolution level expanded beside the sweeps (rank 1 expands, sweep 0
// follows it down): any split of its rows between before and during the sweeps, any lead,
// pairs and streams, flow reaching up to 7 rows down (sweep 0 waits for the rows its taps
// read): the one-thread bits.
TEST(Farneback, FullLevelExpandedBesideTheSweepsGivesTheReferenceBits) {
  const int w = 160, h = 128;
  const auto a = texture(w, h, 0, 0, 8), b = texture(w, h, 1.5, 7.0, 8), c = texture(w, h, -2.0, 3.5, 8);
  const FarnebackParams p;
  const Flow ref_ab = run(a, b, w, h, p, &farneback_rows_reference(), nullptr);
  const Flow ref_bc = run(b, c, w, h, p, &farneback_rows_reference(), nullptr);
  for (int threads : {2, 3}) {
    ThreadPool pool(threads);
    for (int pre_rows : {0, 1, 37, h - 1, h})
      for (int lead = 0; lead < 2; ++lead) {
        FarnebackFlow ff;
        ff.set_thread_pool(&pool);
        ff.set_box_split(FarnebackFlow::BoxSplit::kSweeps);
        ff.set_sweep_lead(lead);
        Flow got(w, h);
        ff.set_full_level_pre_rows(pre_rows);
        ASSERT_TRUE(ff.compute({a.data(), w, h, w}, {b.data(), w, h, w}, p, {got.u.data(), w, h, w},
                               {got.v.data(), w, h, w}).ok());
        ASSERT_TRUE(ref_ab == got) << "pair, threads " << threads << " pre_rows " << pre_rows << " lead " << lead;
        ff.set_full_level_pre_rows(pre_rows);
        ASSERT_TRUE(ff.compute_next({c.data(), w, h, w}, p, {got.u.data(), w, h, w}, {got.v.data(), w, h, w}).ok());
        ASSERT_TRUE(ref_bc == got) << "stream, threads " << threads << " pre_rows " << pre_rows << " lead " << lead;
      }
  }
}

// Sweep 0's distance behind the expansion: the 3x3 block's row below and the flow's reach, and
// the whole level for flow as tall as the level or unbounded.
TEST(Farneback, RowsReadBelowCoverTheFlowsReach) {
  EXPECT_EQ(FarnebackFlow::rows_read_below(0.0f, 512), 2);
  EXPECT_EQ(FarnebackFlow::rows_read_below(-30.0f, 512), 2);  // upward flow reads rows made already
  EXPECT_EQ(FarnebackFlow::rows_read_below(0.4f, 512), 3);
  EXPECT_EQ(FarnebackFlow::rows_read_below(7.0f, 512), 9);
  EXPECT_EQ(FarnebackFlow::rows_read_below(7.01f, 512), 10);
  EXPECT_EQ(FarnebackFlow::rows_read_below(600.0f, 512), 512);
  EXPECT_EQ(FarnebackFlow::rows_read_below(std::numeric_limits<float>::infinity(), 512), 512);
}

// The lead goes to the thread with the least busy time per sweep once that is more than 3 %
// below the lead's; threads that ran no sweep are not candidates.
TEST(Farneback, SweepLeadMovesToTheFastestThreadPerSweep) {
  using Busy = FarnebackFlow::SweepBusy;
  const auto ms = [](double v) {
    return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double, std::milli>(v));
  };
  // Lead 0 ran 3 sweeps in 9 ms (3 per sweep), thread 1 two in 5 (2.5): thread 1 leads.
  EXPECT_EQ(FarnebackFlow::next_sweep_lead({Busy{ms(9), 3}, Busy{ms(5), 2}}, 0), 1);
  // 2.95 per sweep against 3: under 3 % faster, the lead stays.
  EXPECT_EQ(FarnebackFlow::next_sweep_lead({Busy{ms(9), 3}, Busy{ms(5.9), 2}}, 0), 0);
  // The lead is the faster one: it stays.
  EXPECT_EQ(FarnebackFlow::next_sweep_lead({Busy{ms(6), 3}, Busy{ms(5), 2}}, 0), 0);
  EXPECT_EQ(FarnebackFlow::next_sweep_lead({Busy{ms(5), 2}, Busy{ms(9), 3}}, 1), 0);
  // Three threads: the fastest of the others, not merely one faster than the lead.
  EXPECT_EQ(FarnebackFlow::next_sweep_lead({Busy{ms(6), 2}, Busy{ms(2.8), 1}, Busy{ms(2.2), 1}}, 0), 2);
  // A thread without sweeps (more threads than iterations) is never chosen.
  EXPECT_EQ(FarnebackFlow::next_sweep_lead({Busy{ms(3), 1}, Busy{ms(0), 0}}, 0), 0);
  // A lead out of range falls back to thread 0.
  EXPECT_EQ(FarnebackFlow::next_sweep_lead({Busy{ms(3), 1}, Busy{ms(3), 1}}, 5), 0);
}

// Streaming with the thread count changing between frames: the previous frame's expansion,
// kept from a call with another column split (or none), still gives the pair's bits.
TEST(Farneback, StreamingAcrossThreadCountsGivesThePairsBits) {
  const int w = 283, h = 41;
  std::vector<std::vector<uint8_t>> frames;
  for (int t = 0; t < 6; ++t) frames.push_back(texture(w, h, 0.6 * t, -0.4 * t, 3));
  ThreadPool two(2), four(4);
  ThreadPool* pools[] = {&two, nullptr, &two, &four, &two};
  FarnebackFlow stream;
  stream.set_thread_pool(&two);
  ASSERT_TRUE(stream.push_frame({frames[0].data(), w, h, w}, FarnebackParams{}).ok());
  for (int t = 1; t < 6; ++t) {
    stream.set_thread_pool(pools[t - 1]);
    Flow got(w, h);
    ASSERT_TRUE(stream.compute_next({frames[t].data(), w, h, w}, FarnebackParams{}, {got.u.data(), w, h, w},
                                    {got.v.data(), w, h, w}).ok());
    const Flow want = run(frames[t - 1], frames[t], w, h, FarnebackParams{}, nullptr, nullptr);
    ASSERT_TRUE(want == got) << "frame " << t;
  }
}

// Streaming at 2 threads with the box split chosen by time (the default): the first frames
// take the three splits in turn and later ones the fastest, or another now and then; every
// frame has the pair's bits whichever ran, at every level.
TEST(Farneback, StreamingWhileTheBoxSplitChangesGivesThePairsBits) {
  const int w = 283, h = 150;
  std::vector<std::vector<uint8_t>> frames;
  for (int t = 0; t < 10; ++t) frames.push_back(texture(w, h, 0.5 * t, 0.3 * t, 5));
  ThreadPool two(2);
  FarnebackFlow stream;
  stream.set_thread_pool(&two);
  ASSERT_TRUE(stream.push_frame({frames[0].data(), w, h, w}, FarnebackParams{}).ok());
  int used[3] = {0, 0, 0};  // frames whose full-resolution level ran column parts / the pipeline / sweeps
  for (int t = 1; t < 10; ++t) {
    Flow got(w, h);
    ASSERT_TRUE(stream.compute_next({frames[t].data(), w, h, w}, FarnebackParams{}, {got.u.data(), w, h, w},
                                    {got.v.data(), w, h, w}).ok());
    const FarnebackFlow::BoxSplit split = stream.last_box_split(0);
    ++used[split == FarnebackFlow::BoxSplit::kColumns ? 0 : split == FarnebackFlow::BoxSplit::kPipeline ? 1 : 2];
    const Flow want = run(frames[t - 1], frames[t], w, h, FarnebackParams{}, nullptr, nullptr);
    ASSERT_TRUE(want == got) << "frame " << t;
  }
  EXPECT_GE(used[0], 2);  // each split's first two frames come first
  EXPECT_GE(used[1], 2);
  EXPECT_GE(used[2], 2);
}

TEST(Farneback, StreamingGivesTheSameBitsAsPairs) {
  const int w = 96, h = 80;
  // (Default parameters: OpenCV's running box sums.)
  std::vector<std::vector<uint8_t>> frames;
  for (int t = 0; t < 4; ++t) frames.push_back(texture(w, h, 0.6 * t, -0.4 * t, 7));
  FarnebackFlow stream;
  ASSERT_TRUE(stream.push_frame({frames[0].data(), w, h, w}, FarnebackParams{}).ok());
  for (int t = 1; t < 4; ++t) {
    Flow got(w, h);
    ASSERT_TRUE(stream.compute_next({frames[t].data(), w, h, w}, FarnebackParams{}, {got.u.data(), w, h, w},
                                    {got.v.data(), w, h, w}).ok());
    const Flow want = run(frames[t - 1], frames[t], w, h, FarnebackParams{}, nullptr, nullptr);
    ASSERT_TRUE(want == got) << "frame " << t;
  }
  // Without a first frame, or after a size change, compute_next is an error.
  FarnebackFlow fresh;
  std::vector<float> u(64 * 64), v(64 * 64);
  std::vector<uint8_t> small(64 * 64, 9);
  EXPECT_FALSE(fresh.compute_next({small.data(), 64, 64, 64}, FarnebackParams{}, {u.data(), 64, 64, 64}, {v.data(), 64, 64, 64}).ok());
  EXPECT_FALSE(stream.compute_next({small.data(), 64, 64, 64}, FarnebackParams{}, {u.data(), 64, 64, 64}, {v.data(), 64, 64, 64}).ok());
}

TEST(Farneback, RecoversAKnownShift) {
  const int w = 160, h = 128;
  for (auto shift : {std::pair<double, double>{1.5, -0.75}, {-3.0, 2.0}, {0.25, 0.5}}) {
    const auto a = texture(w, h, 0, 0, 3), b = texture(w, h, shift.first, shift.second, 3);
    const Flow f = run(a, b, w, h, FarnebackParams{}, nullptr, nullptr);
    double su = 0, sv = 0;
    int n = 0;
    for (int y = 16; y < h - 16; ++y)
      for (int x = 16; x < w - 16; ++x) {
        su += f.u[static_cast<size_t>(y) * w + x];
        sv += f.v[static_cast<size_t>(y) * w + x];
        ++n;
      }
    EXPECT_NEAR(su / n, shift.first, 0.05) << shift.first;
    EXPECT_NEAR(sv / n, shift.second, 0.05) << shift.second;
  }
}

TEST(Farneback, InitialFlowIsUsed) {
  const int w = 64, h = 64;
  const auto a = texture(w, h, 0, 0, 5), b = texture(w, h, 2.0, 0, 5);
  FarnebackParams p;
  p.levels = 0;
  p.iterations = 1;
  const Flow cold = run(a, b, w, h, p, nullptr, nullptr);
  // Started 8 px off, one iteration cannot come back: the result must differ from the cold
  // start, which proves the initial flow is read (and scaled as the level's flow).
  p.use_initial_flow = true;
  Flow warm(w, h);
  std::fill(warm.u.begin(), warm.u.end(), 10.0f);
  FarnebackFlow ff;
  ASSERT_TRUE(ff.compute({a.data(), w, h, w}, {b.data(), w, h, w}, p, {warm.u.data(), w, h, w}, {warm.v.data(), w, h, w}).ok());
  const size_t c = static_cast<size_t>(32) * w + 32;
  EXPECT_NEAR(cold.u[c], 2.0, 0.3);
  EXPECT_GT(std::fabs(warm.u[c] - cold.u[c]), 1.0);
}

TEST(Farneback, LevelCountShrinksForSmallImages) {
  FarnebackParams p;
  EXPECT_EQ(FarnebackFlow::level_count(640, 512, p), 4);  // 40x32 is the coarsest >= 32
  EXPECT_EQ(FarnebackFlow::level_count(64, 64, p), 1);
  EXPECT_EQ(FarnebackFlow::level_count(16, 16, p), 0);
  p.levels = 2;
  EXPECT_EQ(FarnebackFlow::level_count(640, 512, p), 2);
}

TEST(Farneback, BadInputIsAClearError) {
  std::vector<uint8_t> a(64 * 64), b(64 * 60);
  std::vector<float> u(64 * 64), v(64 * 64);
  FarnebackFlow ff;
  FarnebackParams p;
  auto err = [&](ConstPlane8 pa, ConstPlane8 pb, const FarnebackParams& pp) {
    return ff.compute(pa, pb, pp, {u.data(), pa.width, pa.height, pa.width}, {v.data(), pa.width, pa.height, pa.width});
  };
  Status st = err({a.data(), 64, 64, 64}, {b.data(), 64, 60, 64}, p);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("sizes differ"), std::string::npos);
  st = err({a.data(), 15, 64, 64}, {a.data(), 15, 64, 64}, p);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("at least 16x16"), std::string::npos);
  EXPECT_FALSE(err({nullptr, 64, 64, 64}, {a.data(), 64, 64, 64}, p).ok());
  EXPECT_FALSE(err({a.data(), 64, 64, 63}, {a.data(), 64, 64, 64}, p).ok());  // stride < width
  FarnebackParams bad = p;
  bad.pyr_scale = 1.0;
  EXPECT_FALSE(err({a.data(), 64, 64, 64}, {a.data(), 64, 64, 64}, bad).ok());
  bad = p;
  bad.poly_n = 6;
  EXPECT_FALSE(err({a.data(), 64, 64, 64}, {a.data(), 64, 64, 64}, bad).ok());
  bad = p;
  bad.iterations = 0;
  EXPECT_FALSE(err({a.data(), 64, 64, 64}, {a.data(), 64, 64, 64}, bad).ok());
}

TEST(FlowNormalize, MinMaxToUint8AsThePapersCode) {
  const int w = 5, h = 2;
  std::vector<float> c = {-2.0f, -1.0f, 0.0f, 1.0f, 2.0f, 0.5f, -0.5f, 1.99f, -1.99f, 0.0f};
  std::vector<uint8_t> out(static_cast<size_t>(w) * h);
  ASSERT_TRUE(normalize_flow_to_u8({c.data(), w, h, w}, {out.data(), w, h, w}).ok());
  EXPECT_EQ(out[0], 0);
  EXPECT_EQ(out[4], 255);
  EXPECT_EQ(out[2], 127);  // 2 * 63.75 + 0 = 127.5 -> 127
  EXPECT_EQ(out[1], 63);
  for (size_t i = 0; i < c.size(); ++i) {
    const float want = c[i] * static_cast<float>(255.0 / 4.0) + static_cast<float>(2.0 * 255.0 / 4.0);
    EXPECT_EQ(out[i], static_cast<uint8_t>(static_cast<int>(want)));
  }
  std::vector<float> flat(10, 3.0f);
  ASSERT_TRUE(normalize_flow_to_u8({flat.data(), w, h, w}, {out.data(), w, h, w}).ok());
  for (uint8_t o : out) EXPECT_EQ(o, 0);
  flat[3] = NAN;
  EXPECT_FALSE(normalize_flow_to_u8({flat.data(), w, h, w}, {out.data(), w, h, w}).ok());
}

}  // namespace
}  // namespace irtrack

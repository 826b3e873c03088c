// Farneback vs OpenCV 4.6's cv::calcOpticalFlowFarneback (same parameters) on real frame pairs
// of every ../shared/data/antiuav-ir clip (gaps of 1 and 3 frames) and on synthetic shifted
// textures: mean endpoint difference <= 0.01 px, 99.9th percentile <= 0.1 px; the normalised
// uint8 maps within one level of the OpenCV-based maps on >= 99.5 % of pixels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

#include "kernels/flow/farneback.h"
#include "kernels/flow/flow_normalize.h"
#include "kernels/framediff/frame_dynamics.h"

namespace irtrack {
namespace {

struct Stats {
  double mean = 0, p999 = 0;
  double within_one_u = 0, within_one_v = 0;  // share of pixels of the uint8 maps within 1 level
};

int cv_flags(const FarnebackParams& p) {
  return (p.gaussian_window ? cv::OPTFLOW_FARNEBACK_GAUSSIAN : 0) | (p.use_initial_flow ? cv::OPTFLOW_USE_INITIAL_FLOW : 0);
}

// The paper's map: cv2.normalize(c, None, 0, 255, NORM_MINMAX).astype(uint8).
cv::Mat opencv_map(const cv::Mat& c) {
  cv::Mat n;
  cv::normalize(c, n, 0, 255, cv::NORM_MINMAX);
  cv::Mat out(c.size(), CV_8U);
  for (int y = 0; y < c.rows; ++y)
    for (int x = 0; x < c.cols; ++x) out.at<uint8_t>(y, x) = static_cast<uint8_t>(static_cast<int>(n.at<float>(y, x)));
  return out;
}

Stats compare(const cv::Mat& a, const cv::Mat& b, const FarnebackParams& p, const cv::Mat& init = cv::Mat()) {
  const int w = a.cols, h = a.rows;
  cv::Mat ref = init.empty() ? cv::Mat() : init.clone();
  cv::calcOpticalFlowFarneback(a, b, ref, p.pyr_scale, p.levels, p.winsize, p.iterations, p.poly_n, p.poly_sigma, cv_flags(p));
  std::vector<float> u(static_cast<size_t>(w) * h), v(u.size());
  if (!init.empty())
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        u[static_cast<size_t>(y) * w + x] = init.at<cv::Vec2f>(y, x)[0];
        v[static_cast<size_t>(y) * w + x] = init.at<cv::Vec2f>(y, x)[1];
      }
  FarnebackFlow ff;
  const Status st = ff.compute({a.data, w, h, static_cast<ptrdiff_t>(a.step)}, {b.data, w, h, static_cast<ptrdiff_t>(b.step)}, p,
                               {u.data(), w, h, w}, {v.data(), w, h, w});
  EXPECT_TRUE(st.ok()) << st.message();
  std::vector<double> e(u.size());
  Stats s;
  cv::Mat cu(h, w, CV_32F), cvv(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const cv::Vec2f o = ref.at<cv::Vec2f>(y, x);
      const size_t i = static_cast<size_t>(y) * w + x;
      e[i] = std::hypot(o[0] - u[i], o[1] - v[i]);
      s.mean += e[i];
      cu.at<float>(y, x) = o[0];
      cvv.at<float>(y, x) = o[1];
    }
  s.mean /= static_cast<double>(e.size());
  std::nth_element(e.begin(), e.begin() + static_cast<ptrdiff_t>(e.size() * 999 / 1000), e.end());
  s.p999 = e[e.size() * 999 / 1000];
  const cv::Mat mu = opencv_map(cu), mv = opencv_map(cvv);
  std::vector<uint8_t> ou(u.size()), ov(u.size());
  EXPECT_TRUE(normalize_flow_to_u8({u.data(), w, h, w}, {ou.data(), w, h, w}).ok());
  EXPECT_TRUE(normalize_flow_to_u8({v.data(), w, h, w}, {ov.data(), w, h, w}).ok());
  size_t ok_u = 0, ok_v = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      ok_u += std::abs(ou[i] - mu.at<uint8_t>(y, x)) <= 1;
      ok_v += std::abs(ov[i] - mv.at<uint8_t>(y, x)) <= 1;
    }
  s.within_one_u = static_cast<double>(ok_u) / static_cast<double>(u.size());
  s.within_one_v = static_cast<double>(ok_v) / static_cast<double>(u.size());
  return s;
}

void expect_close(const Stats& s, const std::string& what, bool check_maps = true) {
  EXPECT_LE(s.mean, 0.01) << what;
  EXPECT_LE(s.p999, 0.1) << what;
  if (check_maps) {
    EXPECT_GE(s.within_one_u, 0.995) << what;
    EXPECT_GE(s.within_one_v, 0.995) << what;
  }
  std::printf("%-34s mean %.5f px  p99.9 %.5f px  maps within 1: u %.4f v %.4f\n", what.c_str(), s.mean, s.p999,
              s.within_one_u, s.within_one_v);
}

std::string clip_dir() { return std::string(IRTRACK_SHARED_DIR) + "/data/antiuav-ir"; }

// Gray frames (paper's channel mean) at the given indices of a clip.
std::vector<cv::Mat> decode_gray(const std::string& path, const std::vector<int>& wanted) {
  cv::VideoCapture cap(path);
  EXPECT_TRUE(cap.isOpened()) << path;
  std::vector<cv::Mat> out;
  cv::Mat frame;
  const int last = *std::max_element(wanted.begin(), wanted.end());
  for (int t = 0; t <= last && cap.read(frame); ++t) {
    if (std::find(wanted.begin(), wanted.end(), t) == wanted.end()) continue;
    cv::Mat g(frame.rows, frame.cols, CV_8U);
    EXPECT_TRUE(convert_to_gray({frame.data, frame.cols, frame.rows, static_cast<ptrdiff_t>(frame.step), PixelFormat::kBgr8},
                                {g.data, g.cols, g.rows, static_cast<ptrdiff_t>(g.step)}).ok());
    out.push_back(g);
  }
  return out;
}

TEST(FarnebackVsOpenCV, RealFramePairsOfEveryClip) {
  if (!std::filesystem::exists(clip_dir())) {
    EXPECT_EQ(std::getenv("IRTRACK_REQUIRE_SHARED"), nullptr) << "shared data missing in CI";
    GTEST_SKIP() << "no ../shared/data (fresh clone)";
  }
  cv::setNumThreads(1);
  for (const char* clip : {"clip04", "clip05", "clip07", "clip09", "clip18"}) {
    const std::vector<int> frames = {100, 101, 103, 250, 251, 253};
    const auto g = decode_gray(clip_dir() + "/" + clip + "/IR.avi", frames);
    ASSERT_EQ(g.size(), frames.size()) << clip;
    for (int base : {0, 3})
      for (int k : {1, 2}) {  // gap 1 (frames base, base+1) and gap 3 (base, base+2 -> t+3)
        const int t0 = frames[static_cast<size_t>(base)], t1 = frames[static_cast<size_t>(base + k)];
        const std::string what = std::string(clip) + " t=" + std::to_string(t0) + " gap " + std::to_string(t1 - t0);
        // The default (OpenCV's running float64 box sums): every criterion, maps included.
        expect_close(compare(g[static_cast<size_t>(base)], g[static_cast<size_t>(base + k)], FarnebackParams{}), what);
        // The faster float32 sliding sums: the endpoint criteria. Their maps can shift where a
        // flow extreme sits on a rank-deficient window (a reticle line, constant along x),
        // where the solve amplifies rounding ~1000x and OpenCV's value is its own sums' drift
        // (clip07 250 -> 253: at (513, 253) OpenCV's g22 sum is 2.89e-4, the exact sum
        // 3.61e-4), so maps are not asserted for them.
        FarnebackParams fast;
        fast.opencv_box_sums = false;
        expect_close(compare(g[static_cast<size_t>(base)], g[static_cast<size_t>(base + k)], fast), what + " (fast sums)",
                     /*check_maps=*/false);
      }
  }
}

cv::Mat shifted_texture(int w, int h, double dx, double dy) {
  cv::Mat img(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double X = x - dx, Y = y - dy;
      const double v = 128 + 40 * std::sin(0.21 * X + 0.13 * Y) + 30 * std::cos(0.11 * X - 0.27 * Y) +
                       20 * std::sin(0.05 * X * 1.7 + 0.06 * Y);
      img.at<uint8_t>(y, x) = static_cast<uint8_t>(std::lrint(v));
    }
  return img;
}

TEST(FarnebackVsOpenCV, SyntheticShiftsAndOptions) {
  cv::setNumThreads(1);
  const cv::Mat a = shifted_texture(320, 256, 0, 0);
  for (auto sh : {std::pair<double, double>{1.0, 0.5}, {-2.5, 1.5}, {4.0, -3.0}}) {
    const cv::Mat b = shifted_texture(320, 256, sh.first, sh.second);
    expect_close(compare(a, b, FarnebackParams{}), "shift " + std::to_string(sh.first) + "," + std::to_string(sh.second));
  }
  const cv::Mat b = shifted_texture(320, 256, 1.5, -1.0);
  FarnebackParams g;
  g.gaussian_window = true;
  expect_close(compare(a, b, g), "gaussian window");
  FarnebackParams p7;
  p7.poly_n = 7;
  p7.poly_sigma = 1.5;
  expect_close(compare(a, b, p7), "poly_n 7");
  const cv::Mat odd_a = shifted_texture(173, 91, 0, 0), odd_b = shifted_texture(173, 91, 0.7, 0.4);
  expect_close(compare(odd_a, odd_b, FarnebackParams{}), "173x91");
  expect_close(compare(shifted_texture(16, 16, 0, 0), shifted_texture(16, 16, 0.5, 0.25), FarnebackParams{}), "16x16");
  FarnebackParams init;
  init.use_initial_flow = true;
  init.levels = 0;  // level 0 only, so the (exact) same-size copy of the initial flow is what is tested
  cv::Mat start(256, 320, CV_32FC2, cv::Scalar(1.5f, -1.0f));
  expect_close(compare(a, b, init, start), "initial flow");
}

}  // namespace
}  // namespace irtrack

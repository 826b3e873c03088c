// `irtrack dynamics`: frame-dynamics inputs (frame difference or optical flow) of a video.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "engine/formats/frame_key.h"
#include "engine/formats/npy.h"
#include "kernels/flow/farneback.h"
#include "kernels/flow/flow_normalize.h"
#include "kernels/framediff/frame_dynamics.h"
#include "tools/irtrack/args.h"
#include "tools/irtrack/commands.h"

namespace irtrack::cli {
namespace {

namespace fs = std::filesystem;

const char kHelp[] =
    "usage: irtrack dynamics --mode fd|of --video PATH --output-dir DIR [options]\n"
    "  --video PATH     a video file, or a folder of images (frame order: all-digit names by\n"
    "                   value, then the others by name; 8/16-bit gray or BGR)\n"
    "  --frames A:B     frames A .. B-1 in decode order, as a Python slice (either side may be\n"
    "                   empty); earlier frames are still read so frame A has its history\n"
    "  --save-flow      (of) also write DIR/<t>.flow.npy, HxWx2 float32 (u, v), flow t-1 -> t\n"
    "  --threads N      worker threads for the flow (default 1)\n"
    "  --flow-sums opencv|fast  box sums of the flow: OpenCV's float64 running sums\n"
    "                   (default; its maps, bit for bit in its rounding) or float32 sliding\n"
    "                   sums (faster; maps may shift on rank-deficient windows)\n"
    "  --isa NAME       force scalar|sse4|avx2|avx512|neon kernels\n"
    "writes DIR/<t>.npy, the HxWx3 uint8 input image: [g, |g-g1|, |g-g2|] (fd) or\n"
    "[g, v, u] (of; each flow component min-max normalised to 0..255, truncated).\n"
    "Sequence start: frame 0 uses itself as history (d1 = d2 = 0, zero flow), frame 1 uses\n"
    "frame 0 for t-2.\n";

// Frames of a video file or an image folder, in order.
class FrameSource {
 public:
  Status open(const std::string& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
      for (const auto& e : fs::directory_iterator(path, ec))
        if (e.is_regular_file()) files_.push_back(e.path());
      std::sort(files_.begin(), files_.end(), [](const fs::path& a, const fs::path& b) {
        return frame_name_less(a.stem().string(), b.stem().string());
      });
      if (files_.empty()) return Status::Error(path + ": folder holds no images");
      return Status::Ok();
    }
    if (!fs::exists(path, ec)) return Status::Error(path + ": no such file or folder");
    video_ = std::make_unique<cv::VideoCapture>(path);
    if (!video_->isOpened()) return Status::Error(path + ": cannot open the video (unknown format or codec)");
    return Status::Ok();
  }
  // False at the end; a frame that cannot be read is an error.
  bool next(cv::Mat* frame, Status* st) {
    if (video_) return video_->read(*frame);
    if (index_ >= files_.size()) return false;
    *frame = cv::imread(files_[index_].string(), cv::IMREAD_UNCHANGED);
    if (frame->empty()) {
      *st = Status::Error(files_[index_].string() + ": cannot read the image");
      return false;
    }
    ++index_;
    return true;
  }

 private:
  std::unique_ptr<cv::VideoCapture> video_;
  std::vector<fs::path> files_;
  size_t index_ = 0;
};

Status frame_view(const cv::Mat& m, FrameView* out) {
  PixelFormat f;
  if (m.type() == CV_8UC1) f = PixelFormat::kGray8;
  else if (m.type() == CV_8UC3) f = PixelFormat::kBgr8;
  else if (m.type() == CV_16UC1) f = PixelFormat::kGray16;
  else return Status::Error("unsupported pixel type (need 8-bit gray, 8-bit BGR or 16-bit gray)");
  *out = {m.data, m.cols, m.rows, static_cast<ptrdiff_t>(m.step), f};
  return Status::Ok();
}

Status parse_range(const std::string& text, long long* a, long long* b) {
  const size_t colon = text.find(':');
  if (colon == std::string::npos) return Status::Error("--frames: expected A:B, got '" + text + "'");
  const std::string sa = text.substr(0, colon), sb = text.substr(colon + 1);
  *a = 0;
  *b = -1;  // open end
  if (!sa.empty()) IRTRACK_RETURN_IF_ERROR(to_int("--frames", sa, a));
  if (!sb.empty()) IRTRACK_RETURN_IF_ERROR(to_int("--frames", sb, b));
  if (*a < 0 || (!sb.empty() && *b < 0)) return Status::Error("--frames: negative frame numbers are not supported");
  return Status::Ok();
}

// Interleaves three planes into H x W x 3.
void interleave3(const uint8_t* a, const uint8_t* b, const uint8_t* c, size_t n, std::vector<uint8_t>* out) {
  out->resize(3 * n);
  for (size_t i = 0; i < n; ++i) {
    (*out)[3 * i] = a[i];
    (*out)[3 * i + 1] = b[i];
    (*out)[3 * i + 2] = c[i];
  }
}

}  // namespace

int cmd_dynamics(int argc, char** argv) {
  ArgSpec spec;
  spec.value_flags = {"--mode", "--video", "--frames", "--output-dir", "--threads", "--isa", "--flow-sums"};
  spec.switches = {"--save-flow", "--help"};
  Args args;
  Status st = parse_args(argc, argv, 2, spec, &args);
  if (args.switches.count("--help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const std::string mode = args.get("--mode", "");
  if (st.ok() && mode != "fd" && mode != "of") st = Status::Error("--mode must be fd or of");
  if (st.ok() && !args.has("--video")) st = Status::Error("--video is required");
  if (st.ok() && !args.has("--output-dir")) st = Status::Error("--output-dir is required");
  if (st.ok() && !args.positional.empty()) st = Status::Error("unexpected argument '" + args.positional[0] + "'");
  long long first = 0, end = -1, threads = 1;
  if (st.ok()) st = parse_range(args.get("--frames", ":"), &first, &end);
  if (st.ok()) st = to_int("--threads", args.get("--threads", "1"), &threads);
  if (st.ok() && (threads < 1 || threads > 256)) st = Status::Error("--threads must be in [1, 256]");
  if (st.ok()) st = apply_isa_flag(args);
  if (st.ok() && args.switches.count("--save-flow") && mode != "of") st = Status::Error("--save-flow needs --mode of");
  const std::string sums = args.get("--flow-sums", "opencv");
  if (st.ok() && sums != "opencv" && sums != "fast") st = Status::Error("--flow-sums must be opencv or fast");
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack dynamics: %s\n\n%s", st.message().c_str(), kHelp);
    return 2;
  }
  FrameSource source;
  st = source.open(args.get("--video", ""));
  const std::string dir = args.get("--output-dir", "");
  std::error_code ec;
  if (st.ok()) {
    fs::create_directories(dir, ec);
    if (ec) st = Status::Error("cannot create " + dir + ": " + ec.message());
  }
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack dynamics: %s\n", st.message().c_str());
    return 1;
  }

  ThreadPool pool(static_cast<int>(threads));
  FarnebackFlow flow;
  flow.set_thread_pool(&pool);
  FarnebackParams params;  // the paper's: 0.5, 5, 9, 5, 5, 1.1, flags 0
  params.opencv_box_sums = sums == "opencv";
  FrameHistory history;
  cv::Mat frame;
  std::vector<uint8_t> gray, d1, d2, v8, u8, hwc;
  std::vector<float> u, v, uv;
  int width = 0, height = 0, written = 0;
  double work_ms = 0, setup_ms = 0;
  for (long long t = 0; end < 0 || t < end; ++t) {
    if (!source.next(&frame, &st)) break;
    FrameView fv;
    st = frame_view(frame, &fv);
    if (st.ok() && t > 0 && (fv.width != width || fv.height != height))
      st = Status::Error("frame size changed from " + std::to_string(width) + "x" + std::to_string(height));
    if (!st.ok()) {
      std::fprintf(stderr, "irtrack dynamics: frame %lld: %s\n", t, st.message().c_str());
      return 1;
    }
    width = fv.width;
    height = fv.height;
    const size_t n = static_cast<size_t>(width) * height;
    gray.resize(n);
    if (t == 0 && mode == "of") {
      // The flow's buffers set up before the first frame, so the first flows run at the
      // later ones' speed (FarnebackFlow::reserve); timed apart from the per-frame work.
      const auto r0 = std::chrono::steady_clock::now();
      st = flow.reserve(width, height, params);
      setup_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - r0).count();
      if (!st.ok()) {
        std::fprintf(stderr, "irtrack dynamics: frame %lld: %s\n", t, st.message().c_str());
        return 1;
      }
    }
    const auto t0 = std::chrono::steady_clock::now();
    const Plane8 g{gray.data(), width, height, width};
    st = convert_to_gray(fv, g);
    const bool wanted = t >= first;
    if (st.ok() && mode == "fd") {
      if (wanted) {
        d1.resize(n);
        d2.resize(n);
        const ConstPlane8 cg = as_const(g);
        st = frame_difference(cg, history.prev(cg), history.prev2(cg), {d1.data(), width, height, width},
                              {d2.data(), width, height, width});
        if (st.ok()) interleave3(gray.data(), d1.data(), d2.data(), n, &hwc);
      }
      if (st.ok()) st = history.push(as_const(g));
    } else if (st.ok()) {
      u.assign(n, 0.0f);
      v.assign(n, 0.0f);
      const FloatPlane pu{u.data(), width, height, width}, pv{v.data(), width, height, width};
      if (t == 0 || !wanted) {
        st = flow.push_frame(as_const(g), params);  // no previous frame / not written: zero flow
      } else {
        st = flow.compute_next(as_const(g), params, pu, pv);
      }
      if (st.ok() && wanted) {
        v8.resize(n);
        u8.resize(n);
        st = normalize_flow_to_u8({v.data(), width, height, width}, {v8.data(), width, height, width});
        if (st.ok()) st = normalize_flow_to_u8({u.data(), width, height, width}, {u8.data(), width, height, width});
        if (st.ok()) interleave3(gray.data(), v8.data(), u8.data(), n, &hwc);
      }
    }
    // Per written frame: the frames before --frames A only build the history.
    if (wanted) work_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (st.ok() && wanted) {
      const std::string base = dir + "/" + std::to_string(t);
      st = write_npy(base + ".npy", NpyDtype::kUint8, {height, width, 3}, hwc.data());
      if (st.ok() && args.switches.count("--save-flow")) {
        uv.resize(2 * n);
        for (size_t i = 0; i < n; ++i) {
          uv[2 * i] = u[i];
          uv[2 * i + 1] = v[i];
        }
        st = write_npy(base + ".flow.npy", NpyDtype::kFloat32, {height, width, 2}, uv.data());
      }
      ++written;
    }
    if (!st.ok()) {
      std::fprintf(stderr, "irtrack dynamics: frame %lld: %s\n", t, st.message().c_str());
      return 1;
    }
  }
  if (!st.ok()) {
    std::fprintf(stderr, "irtrack dynamics: %s\n", st.message().c_str());
    return 1;
  }
  if (written == 0) {
    std::fprintf(stderr, "irtrack dynamics: no frame in the requested range\n");
    return 1;
  }
  std::printf("%d frames written to %s (%dx%d, mode %s, isa %s, %lld threads): %.2f ms/frame for gray + %s",
              written, dir.c_str(), width, height, mode.c_str(), isa_name(active_isa()), threads,
              work_ms / written, mode == "fd" ? "frame difference" : "Farneback flow + normalisation");
  if (mode == "of") std::printf(" (setting the flow's buffers up first: %.1f ms, once)", setup_ms);
  std::printf("\n");
  return 0;
}

}  // namespace irtrack::cli

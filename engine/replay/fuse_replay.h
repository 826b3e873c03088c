// Offline replay of the tracker's post-detection stage on stored detections: per source
// (one detector / fold) a score cut and top-k per frame, WBF across sources, best box,
// TC-Filtering, optional gap filling; one challenge-format track per sequence.
//
// Two fusion conventions:
//  * standard (default): every source is a model in every frame (a source without boxes
//    in a frame is a model that found nothing), in command-line order, always fused — the
//    live tracker's view, where all detectors run on every frame;
//  * authors: as the released scripts do it — only sources with boxes in the frame take
//    part, ordered by their best box's rank in the frame's score-sorted list; a frame with
//    one such source keeps that source's boxes unfused (raw scores, no clipping).
#pragma once

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "engine/formats/challenge_format.h"
#include "engine/formats/coco_detections.h"
#include "engine/tracker/track_state.h"
#include "kernels/boxes/wbf.h"

namespace irtrack {

struct ReplaySource {
  std::string name;
  const std::vector<CocoDetection>* detections = nullptr;
  double min_score = 0.0;  // keep boxes with score >= min_score (the authors used 0)
  size_t top_k = 3;        // then at most top_k best boxes per frame (the authors used 3)
  double weight = 1.0;     // WBF model weight
};

enum class FusionConvention { kStandard, kAuthors };

struct ReplayOptions {
  int default_width = 640, default_height = 512;
  std::map<std::string, std::pair<int, int>> size_for;  // per-sequence frame size
  WbfParams wbf;
  TrackerParams tracker;
  FusionConvention convention = FusionConvention::kStandard;
  bool fill_gaps = false;
};

struct SequenceTrack {
  std::string sequence;
  int width = 0, height = 0;
  TrackResult track;  // res + frames, in frame order over every frame seen in any source
  size_t frames_with_box = 0;
};

using ProgressFn = std::function<void(const std::string& message)>;

// Sequences come out sorted by name. Errors name the source and the entry.
Status replay_fusion(const std::vector<ReplaySource>& sources, const ReplayOptions& options,
                     std::vector<SequenceTrack>* out, const ProgressFn& progress = nullptr);

}  // namespace irtrack

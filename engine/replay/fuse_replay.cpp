// Offline fusion replay (see fuse_replay.h).
#include "engine/replay/fuse_replay.h"

#include <algorithm>

#include "engine/formats/frame_key.h"

namespace irtrack {
namespace {

struct FrameLess {
  bool operator()(const std::string& a, const std::string& b) const { return frame_name_less(a, b); }
};
// Per frame: each source's normalised boxes (index = source).
using FrameBoxes = std::vector<std::vector<ScoredBox>>;
using SequenceFrames = std::map<std::string, FrameBoxes, FrameLess>;

// Python's sorted(key=score, reverse=True): descending, ties keep input order.
void sort_by_score_desc_stable(std::vector<ScoredBox>* v) {
  std::stable_sort(v->begin(), v->end(),
                   [](const ScoredBox& a, const ScoredBox& b) { return a.score > b.score; });
}

Status group_sources(const std::vector<ReplaySource>& sources, const ReplayOptions& options,
                     std::map<std::string, SequenceFrames>* seqs) {
  for (size_t s = 0; s < sources.size(); ++s) {
    const ReplaySource& src = sources[s];
    if (src.detections == nullptr) return Status::Error("source " + src.name + ": no detections");
    for (size_t i = 0; i < src.detections->size(); ++i) {
      const CocoDetection& d = (*src.detections)[i];
      if (d.score < src.min_score) continue;
      int w = options.default_width, h = options.default_height;
      const auto it = options.size_for.find(d.sequence);
      if (it != options.size_for.end()) std::tie(w, h) = it->second;
      FrameBoxes& fb = (*seqs)[d.sequence][d.frame];
      fb.resize(sources.size());
      fb[s].push_back({d.x / w, d.y / h, (d.x + d.w) / w, (d.y + d.h) / h, d.score, d.category});
    }
  }
  for (auto& seq : *seqs)
    for (auto& frame : seq.second) {
      frame.second.resize(sources.size());
      for (size_t s = 0; s < sources.size(); ++s) {
        sort_by_score_desc_stable(&frame.second[s]);
        if (frame.second[s].size() > sources[s].top_k) frame.second[s].resize(sources[s].top_k);
      }
    }
  return Status::Ok();
}

// The released scripts' model order: sources by the rank of their best box in the frame's
// merged, score-sorted list (ties: source order), absent sources left out.
void authors_model_order(const FrameBoxes& fb, std::vector<size_t>* order) {
  order->clear();
  for (size_t s = 0; s < fb.size(); ++s)
    if (!fb[s].empty()) order->push_back(s);
  std::stable_sort(order->begin(), order->end(), [&fb](size_t a, size_t b) {
    return fb[a].front().score > fb[b].front().score;
  });
}

}  // namespace

Status replay_fusion(const std::vector<ReplaySource>& sources, const ReplayOptions& options,
                     std::vector<SequenceTrack>* out, const ProgressFn& progress) {
  out->clear();
  if (sources.empty()) return Status::Error("replay needs at least one detection source");
  if (options.default_width <= 0 || options.default_height <= 0)
    return Status::Error("image size must be positive");
  std::map<std::string, SequenceFrames> seqs;
  IRTRACK_RETURN_IF_ERROR(group_sources(sources, options, &seqs));

  WbfFuser fuser;
  std::vector<WbfModelInput> models;
  std::vector<size_t> order;
  std::vector<FusedBox> fused;
  size_t done = 0;
  for (const auto& seq : seqs) {
    SequenceTrack st;
    st.sequence = seq.first;
    st.width = options.default_width;
    st.height = options.default_height;
    const auto it = options.size_for.find(seq.first);
    if (it != options.size_for.end()) std::tie(st.width, st.height) = it->second;
    TrackState tracker(options.tracker, st.width, st.height);
    std::vector<OptionalXywh>& res = st.track.res;
    for (const auto& frame : seq.second) {
      const FrameBoxes& fb = frame.second;
      models.clear();
      if (options.convention == FusionConvention::kAuthors) {
        authors_model_order(fb, &order);
      } else {
        order.resize(fb.size());
        for (size_t s = 0; s < fb.size(); ++s) order[s] = s;
      }
      for (size_t s : order) models.push_back({fb[s].data(), fb[s].size(), sources[s].weight});

      if (options.convention == FusionConvention::kAuthors && models.size() == 1) {
        fused.clear();  // one source: its boxes pass unfused, best first
        for (size_t j = 0; j < models[0].count; ++j) {
          const ScoredBox& b = models[0].boxes[j];
          fused.push_back({b.x1, b.y1, b.x2, b.y2, b.score, b.label, 1});
        }
      } else {
        Status fs = fuser.fuse(models.data(), models.size(), options.wbf, &fused);
        if (!fs.ok()) return fs.prefix("sequence " + seq.first + " frame " + frame.first);
      }
      const TrackStep step = tracker.update(fused.data(), fused.size());
      OptionalXywh o;
      if (step.kind != TrackStep::kNone) {
        o.present = true;
        o.box = {step.box.x1 * st.width, step.box.y1 * st.height,
                 (step.box.x2 - step.box.x1) * st.width, (step.box.y2 - step.box.y1) * st.height};
        ++st.frames_with_box;
      }
      res.push_back(o);
      st.track.frames.push_back(frame.first);
    }
    if (options.fill_gaps) {
      fill_track_gaps(&res);
      st.frames_with_box = static_cast<size_t>(
          std::count_if(res.begin(), res.end(), [](const OptionalXywh& r) { return r.present; }));
    }
    ++done;
    if (progress)
      progress("sequence " + std::to_string(done) + "/" + std::to_string(seqs.size()) + " " +
               seq.first + ": " + std::to_string(res.size()) + " frames, " +
               std::to_string(st.frames_with_box) + " with a target");
    out->push_back(std::move(st));
  }
  return Status::Ok();
}

}  // namespace irtrack

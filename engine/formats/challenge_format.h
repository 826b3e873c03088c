// Anti-UAV challenge files.
//  * labels, IR_label.json: {"exist": [0|1, ...], "gt_rect": [[x, y, w, h] | [], ...]},
//    one entry per frame (exist may also be true/false); both arrays must have equal length.
//  * results: {"res": [[x, y, w, h] | [] | [0], ...]} with, as irtrack writes them, an
//    optional "frames": ["<frame>", ...] of the same length, without repeats.
// Numbers must be finite and widths/heights >= 0; anything else is an error naming the
// file and the frame index.
#pragma once

#include <string>
#include <vector>

#include "engine/eval/antiuav_score.h"
#include "engine/tracker/gap_fill.h"
#include "kernels/common/status.h"

namespace irtrack {

Status parse_labels(const std::string& text, const std::string& what, std::vector<LabelFrame>* out);
Status read_labels(const std::string& path, std::vector<LabelFrame>* out);

struct TrackResult {
  std::vector<OptionalXywh> res;
  std::vector<std::string> frames;  // empty when the file has none
};

Status parse_results(const std::string& text, const std::string& what, TrackResult* out);
Status read_results(const std::string& path, TrackResult* out);
// Serialises as {"res": [...], "frames": [...]} (frames omitted when empty).
std::string results_to_json(const TrackResult& r);

}  // namespace irtrack

// Anti-UAV challenge files (see challenge_format.h).
#include "engine/formats/challenge_format.h"

#include <cmath>
#include <set>

#include "engine/formats/json_file.h"

namespace irtrack {
namespace {

Status frame_error(const std::string& what, const char* field, size_t i, const std::string& msg) {
  return Status::Error(what + ": " + field + "[" + std::to_string(i) + "]: " + msg);
}

// Reads [x, y, w, h]; `allow_zero_marker` accepts [0] as "empty" (results files).
Status parse_rect(const nlohmann::json& v, bool allow_zero_marker, bool* present, XywhBox* box) {
  if (!v.is_array()) return Status::Error(std::string("expected an array, got ") + json_type_word(v));
  *present = false;
  if (v.empty()) return Status::Ok();
  if (v.size() == 1 && allow_zero_marker && v[0].is_number() && v[0].get<double>() == 0.0)
    return Status::Ok();
  if (v.size() != 4) return Status::Error("expected [] or [x, y, w, h], got " + std::to_string(v.size()) + " values");
  double d[4];
  for (int k = 0; k < 4; ++k) {
    if (!v[k].is_number()) return Status::Error(std::string("expected numbers, got ") + json_type_word(v[k]));
    d[k] = v[k].get<double>();
    if (!std::isfinite(d[k])) return Status::Error("non-finite value");
  }
  if (d[2] < 0 || d[3] < 0) return Status::Error("negative width or height");
  *box = {d[0], d[1], d[2], d[3]};
  *present = true;
  return Status::Ok();
}

}  // namespace

Status parse_labels(const std::string& text, const std::string& what, std::vector<LabelFrame>* out) {
  nlohmann::json doc;
  IRTRACK_RETURN_IF_ERROR(parse_json_text(text, what, &doc));
  if (!doc.is_object()) return Status::Error(what + ": expected an object with exist and gt_rect");
  const auto exist = doc.find("exist");
  const auto rect = doc.find("gt_rect");
  if (exist == doc.end() || !exist->is_array()) return Status::Error(what + ": 'exist' must be an array");
  if (rect == doc.end() || !rect->is_array()) return Status::Error(what + ": 'gt_rect' must be an array");
  if (exist->size() != rect->size())
    return Status::Error(what + ": 'exist' has " + std::to_string(exist->size()) +
                         " entries but 'gt_rect' has " + std::to_string(rect->size()));
  out->assign(exist->size(), LabelFrame{});
  for (size_t i = 0; i < exist->size(); ++i) {
    const nlohmann::json& e = (*exist)[i];
    LabelFrame& f = (*out)[i];
    if (e.is_boolean()) {
      f.exist = e.get<bool>();
    } else if (e.is_number_integer() && (e.get<int64_t>() == 0 || e.get<int64_t>() == 1)) {
      f.exist = e.get<int64_t>() == 1;
    } else {
      return frame_error(what, "exist", i, "must be 0, 1, true or false");
    }
    bool present = false;
    Status st = parse_rect((*rect)[i], false, &present, &f.rect);
    if (!st.ok()) return frame_error(what, "gt_rect", i, st.message());
    // The organisers skip present frames whose rect is empty or all zero.
    f.has_rect = present && (f.rect.x + f.rect.y + f.rect.w + f.rect.h) != 0.0;
  }
  return Status::Ok();
}

Status read_labels(const std::string& path, std::vector<LabelFrame>* out) {
  std::string text;
  IRTRACK_RETURN_IF_ERROR(read_text_file(path, &text));
  return parse_labels(text, path, out);
}

Status parse_results(const std::string& text, const std::string& what, TrackResult* out) {
  nlohmann::json doc;
  IRTRACK_RETURN_IF_ERROR(parse_json_text(text, what, &doc));
  if (!doc.is_object()) return Status::Error(what + ": expected an object with 'res'");
  const auto res = doc.find("res");
  if (res == doc.end() || !res->is_array()) return Status::Error(what + ": 'res' must be an array");
  out->res.assign(res->size(), OptionalXywh{});
  out->frames.clear();
  for (size_t i = 0; i < res->size(); ++i) {
    OptionalXywh& r = out->res[i];
    Status st = parse_rect((*res)[i], true, &r.present, &r.box);
    if (!st.ok()) return frame_error(what, "res", i, st.message());
  }
  const auto frames = doc.find("frames");
  if (frames != doc.end()) {
    if (!frames->is_array() || frames->size() != res->size())
      return Status::Error(what + ": 'frames' must be an array as long as 'res'");
    std::set<std::string> seen;
    for (size_t i = 0; i < frames->size(); ++i) {
      if (!(*frames)[i].is_string()) return frame_error(what, "frames", i, "must be a string");
      const std::string& name = (*frames)[i].get_ref<const std::string&>();
      if (!seen.insert(name).second) return frame_error(what, "frames", i, "repeats frame '" + name + "'");
      out->frames.push_back(name);
    }
  }
  return Status::Ok();
}

Status read_results(const std::string& path, TrackResult* out) {
  std::string text;
  IRTRACK_RETURN_IF_ERROR(read_text_file(path, &text));
  return parse_results(text, path, out);
}

std::string results_to_json(const TrackResult& r) {
  // ordered_json keeps "res" first, as the challenge files have it.
  nlohmann::ordered_json res = nlohmann::ordered_json::array();
  for (const OptionalXywh& o : r.res) {
    if (o.present)
      res.push_back({o.box.x, o.box.y, o.box.w, o.box.h});
    else
      res.push_back(nlohmann::ordered_json::array());
  }
  nlohmann::ordered_json doc = {{"res", std::move(res)}};
  if (!r.frames.empty()) doc["frames"] = r.frames;
  return doc.dump() + "\n";
}

}  // namespace irtrack

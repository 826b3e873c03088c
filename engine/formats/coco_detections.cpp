// COCO-style detection lists (see coco_detections.h).
#include "engine/formats/coco_detections.h"

#include <cmath>

#include "engine/formats/frame_key.h"
#include "engine/formats/json_file.h"

namespace irtrack {
namespace {

Status entry_error(const std::string& what, size_t i, const std::string& msg) {
  return Status::Error(what + ": entry " + std::to_string(i) + ": " + msg);
}

Status finite_number(const nlohmann::json& v, const char* field, double* out) {
  if (!v.is_number())
    return Status::Error(std::string(field) + " must be a number, got " + json_type_word(v));
  *out = v.get<double>();
  if (!std::isfinite(*out)) return Status::Error(std::string(field) + " is not finite");
  return Status::Ok();
}

Status parse_entry(const nlohmann::json& e, CocoDetection* d) {
  if (!e.is_object()) return Status::Error(std::string("expected an object, got ") + json_type_word(e));
  const auto id = e.find("image_id");
  if (id == e.end() || !id->is_string()) return Status::Error("image_id must be a string path");
  IRTRACK_RETURN_IF_ERROR(split_image_id(id->get_ref<const std::string&>(), &d->sequence, &d->frame));
  const auto bbox = e.find("bbox");
  if (bbox == e.end() || !bbox->is_array() || bbox->size() != 4)
    return Status::Error("bbox must be an array of 4 numbers [x, y, w, h]");
  const char* names[4] = {"bbox[0]", "bbox[1]", "bbox[2]", "bbox[3]"};
  double v[4];
  for (int k = 0; k < 4; ++k) IRTRACK_RETURN_IF_ERROR(finite_number((*bbox)[k], names[k], &v[k]));
  if (v[2] < 0 || v[3] < 0) return Status::Error("bbox has a negative width or height");
  d->x = v[0];
  d->y = v[1];
  d->w = v[2];
  d->h = v[3];
  const auto score = e.find("score");
  if (score == e.end()) return Status::Error("score is missing");
  IRTRACK_RETURN_IF_ERROR(finite_number(*score, "score", &d->score));
  if (d->score < 0 || d->score > 1) return Status::Error("score must be in [0, 1]");
  d->category = 0;
  const auto cat = e.find("category_id");
  if (cat != e.end()) {
    if (!cat->is_number_integer()) return Status::Error("category_id must be an integer");
    d->category = cat->get<int>();
  }
  return Status::Ok();
}

}  // namespace

Status parse_coco_detections(const std::string& text, const std::string& what,
                             std::vector<CocoDetection>* out) {
  nlohmann::json doc;
  IRTRACK_RETURN_IF_ERROR(parse_json_text(text, what, &doc));
  if (!doc.is_array())
    return Status::Error(what + ": expected a JSON array of detections, got " + json_type_word(doc));
  out->clear();
  out->reserve(doc.size());
  for (size_t i = 0; i < doc.size(); ++i) {
    CocoDetection d;
    Status st = parse_entry(doc[i], &d);
    if (!st.ok()) return entry_error(what, i, st.message());
    out->push_back(std::move(d));
  }
  return Status::Ok();
}

Status read_coco_detections(const std::string& path, std::vector<CocoDetection>* out) {
  std::string text;
  IRTRACK_RETURN_IF_ERROR(read_text_file(path, &text));
  return parse_coco_detections(text, path, out);
}

}  // namespace irtrack

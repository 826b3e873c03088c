// Frame naming and order (see frame_key.h).
#include "engine/formats/frame_key.h"

#include <algorithm>
#include <cctype>

namespace irtrack {
namespace {
bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}
// Compares two digit strings by numeric value without overflow.
int compare_numeric(const std::string& a, const std::string& b) {
  const size_t za = std::min(a.find_first_not_of('0'), a.size());
  const size_t zb = std::min(b.find_first_not_of('0'), b.size());
  const size_t la = a.size() - za, lb = b.size() - zb;
  if (la != lb) return la < lb ? -1 : 1;
  return a.compare(za, la, b, zb, lb);
}
}  // namespace

Status split_image_id(const std::string& image_id, std::string* sequence, std::string* frame) {
  const size_t slash = image_id.find_last_of('/');
  if (slash == std::string::npos || slash == 0)
    return Status::Error("image_id '" + image_id + "' is not of the form .../<sequence>/<frame>.<ext>");
  const size_t prev = image_id.find_last_of('/', slash - 1);
  const size_t seq_begin = prev == std::string::npos ? 0 : prev + 1;
  *sequence = image_id.substr(seq_begin, slash - seq_begin);
  std::string file = image_id.substr(slash + 1);
  const size_t dot = file.find_last_of('.');
  *frame = dot == std::string::npos ? file : file.substr(0, dot);
  if (sequence->empty() || frame->empty())
    return Status::Error("image_id '" + image_id + "' has an empty sequence or frame name");
  return Status::Ok();
}

bool frame_name_less(const std::string& a, const std::string& b) {
  const bool na = all_digits(a), nb = all_digits(b);
  if (na != nb) return na;
  if (na) {
    const int c = compare_numeric(a, b);
    if (c != 0) return c < 0;
  }
  return a < b;
}

}  // namespace irtrack

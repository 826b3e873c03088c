// Naming of frames in detection files: an image path ending in <sequence>/<frame>.<ext>.
#pragma once

#include <string>

#include "kernels/common/status.h"

namespace irtrack {

// "/any/dir/SEQ/000123.jpg" -> sequence "SEQ", frame "000123". The path needs at least a
// parent folder and a non-empty file stem.
Status split_image_id(const std::string& image_id, std::string* sequence, std::string* frame);

// Frame order: all-digit names compare by value (then by text, so "7" < "007" is fixed),
// and come before other names, which compare as text.
bool frame_name_less(const std::string& a, const std::string& b);

}  // namespace irtrack

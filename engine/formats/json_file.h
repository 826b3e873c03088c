// Reading and writing JSON files with errors that name the file and the place.
// JSON goes through nlohmann-json (Debian's nlohmann-json3-dev); this layer adds file
// handling and safe atomic writes (a partly written result never replaces a good one).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "kernels/common/status.h"

namespace irtrack {

Status read_text_file(const std::string& path, std::string* out);
Status parse_json_text(const std::string& text, const std::string& what, nlohmann::json* out);
Status read_json_file(const std::string& path, nlohmann::json* out);
// Writes to PATH.tmp then renames over PATH.
Status write_text_file_atomic(const std::string& path, const std::string& text);

// A JSON value's type as a word, for messages ("expected a number, got string").
const char* json_type_word(const nlohmann::json& v);

}  // namespace irtrack

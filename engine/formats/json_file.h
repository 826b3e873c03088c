// Reading JSON files with errors that name the file and the place. JSON goes through
// nlohmann-json (Debian's nlohmann-json3-dev); file handling is engine/io/file_io.h.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "engine/io/file_io.h"
#include "kernels/common/status.h"

namespace irtrack {

Status parse_json_text(const std::string& text, const std::string& what, nlohmann::json* out);
Status read_json_file(const std::string& path, nlohmann::json* out);

// A JSON value's type as a word, for messages ("expected a number, got string").
const char* json_type_word(const nlohmann::json& v);

}  // namespace irtrack

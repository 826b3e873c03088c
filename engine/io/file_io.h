// Whole-file reads and atomic writes, for every reader and writer of the project.
#pragma once

#include <string>

#include "kernels/common/status.h"

namespace irtrack {

Status read_text_file(const std::string& path, std::string* out);
// Writes to PATH.tmp then renames over PATH, so a failed write never damages PATH.
Status write_text_file_atomic(const std::string& path, const std::string& text);

}  // namespace irtrack

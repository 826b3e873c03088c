// The file a tensor's .npy gets under `irtrack infer --output-dir / --dump-all`: its ONNX name
// with path separators and other odd characters as '_' (shared with `irtrack compare`, which
// finds a model's tensors in such folders by the same rule).
#pragma once

#include <cctype>
#include <string>

namespace irtrack::cli {

inline std::string tensor_file_name(const std::string& name) {
  std::string s = name;
  for (char& c : s)
    if (!(isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) c = '_';
  if (s.empty() || s[0] == '.') s = "_" + s;
  return s + ".npy";
}

}  // namespace irtrack::cli

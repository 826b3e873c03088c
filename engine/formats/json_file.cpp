// JSON file I/O (see json_file.h).
#include "engine/formats/json_file.h"


namespace irtrack {

Status parse_json_text(const std::string& text, const std::string& what, nlohmann::json* out) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    return Status::Error(what + ": empty file (expected JSON)");
  // allow_exceptions=false: a parse failure yields a discarded value, never a throw.
  *out = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (out->is_discarded()) {
    // Re-parse with a SAX handler only to learn where it failed.
    struct Locator : nlohmann::json_sax<nlohmann::json> {
      size_t pos = 0;
      std::string why;
      bool null() override { return true; }
      bool boolean(bool) override { return true; }
      bool number_integer(number_integer_t) override { return true; }
      bool number_unsigned(number_unsigned_t) override { return true; }
      bool number_float(number_float_t, const string_t&) override { return true; }
      bool string(string_t&) override { return true; }
      bool binary(binary_t&) override { return true; }
      bool start_object(std::size_t) override { return true; }
      bool key(string_t&) override { return true; }
      bool end_object() override { return true; }
      bool start_array(std::size_t) override { return true; }
      bool end_array() override { return true; }
      bool parse_error(std::size_t p, const std::string&,
                       const nlohmann::detail::exception& ex) override {
        pos = p;
        why = ex.what();
        return false;
      }
    } locator;
    nlohmann::json::sax_parse(text, &locator, nlohmann::json::input_format_t::json, false);
    return Status::Error(what + ": malformed JSON at byte " + std::to_string(locator.pos) +
                         " (" + locator.why + ")");
  }
  return Status::Ok();
}

Status read_json_file(const std::string& path, nlohmann::json* out) {
  std::string text;
  IRTRACK_RETURN_IF_ERROR(read_text_file(path, &text));
  return parse_json_text(text, path, out);
}

const char* json_type_word(const nlohmann::json& v) {
  switch (v.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::object: return "object";
    case nlohmann::json::value_t::array: return "array";
    case nlohmann::json::value_t::string: return "string";
    case nlohmann::json::value_t::boolean: return "boolean";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
    case nlohmann::json::value_t::number_float: return "number";
    default: return "other";
  }
}

}  // namespace irtrack

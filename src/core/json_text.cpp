#include "priortrack/core/json_text.h"

#include <algorithm>
#include <cctype>
#include <nlohmann/json.hpp>

namespace priortrack {

int line_of_offset(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
}

int line_of_parse_error_byte(std::string_view text, std::size_t byte) {
  return line_of_offset(text, byte == 0 ? 0 : byte - 1);
}

int line_of_key(std::string_view text, std::string_view key) {
  const std::string needle = "\"" + std::string(key) + "\"";
  const std::size_t pos = text.find(needle);
  return pos == std::string_view::npos ? 0 : line_of_offset(text, pos);
}

namespace {

// Offset of `literal` standing alone as a JSON number (not inside a longer token), or npos.
std::size_t find_number_literal(std::string_view text, std::string_view literal) {
  auto is_number_char = [](char c) {
    return std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == 'e' || c == 'E' || c == '+' || c == '-';
  };
  for (std::size_t pos = text.find(literal); pos != std::string_view::npos; pos = text.find(literal, pos + 1)) {
    const bool starts = pos == 0 || !is_number_char(text[pos - 1]);
    const std::size_t end = pos + literal.size();
    const bool ends = end >= text.size() || !is_number_char(text[end]);
    if (starts && ends) return pos;
  }
  return std::string_view::npos;
}

}  // namespace

ParseError json_parse_error(std::string_view text, const std::string& source, const std::exception& error,
                            const std::string& what) {
  using nlohmann::json;
  if (const auto* parse = dynamic_cast<const json::parse_error*>(&error))
    return ParseError(source, line_of_parse_error_byte(text, parse->byte), what, parse->what());
  if (const auto* range = dynamic_cast<const json::out_of_range*>(&error); range && range->id == 406) {
    // "[json.exception.out_of_range.406] number overflow parsing '1e999'"
    const std::string message = range->what();
    const std::size_t open = message.find('\''), close = message.rfind('\'');
    if (open != std::string::npos && close > open) {
      const std::string literal = message.substr(open + 1, close - open - 1);
      const std::size_t pos = find_number_literal(text, literal);
      return ParseError(source, pos == std::string_view::npos ? 0 : line_of_offset(text, pos),
                        "a number within the range of double (|x| < 1.8e308)", quoted(literal));
    }
  }
  return ParseError(source, 0, "valid JSON of the expected shape", error.what());
}

}  // namespace priortrack

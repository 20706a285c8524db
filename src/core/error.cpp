#include "priortrack/core/error.h"

#include <charconv>

namespace priortrack {

namespace {
std::string parse_message(const std::string& file, int line, const std::string& expected,
                          const std::string& found) {
  std::string where = file.empty() ? std::string("<input>") : file;
  if (line > 0) where += ":" + std::to_string(line);
  return where + ": expected " + expected + ", found " + found;
}
}  // namespace

ParseError::ParseError(std::string file, int line, const std::string& expected,
                       const std::string& found)
    : Error(parse_message(file, line, expected, found)), file_(std::move(file)), line_(line) {}

InternalError::InternalError(const std::string& what, std::source_location where)
    : Error(std::string("internal error at ") + where.file_name() + ":" +
            std::to_string(where.line()) + ": " + what) {}

std::string quoted(const std::string& token) {
  if (token.empty()) return "<end of input>";
  std::string shown = token.size() > 40 ? token.substr(0, 40) + "..." : token;
  return "'" + shown + "'";
}

std::string number_text(double value) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, r.ptr);
}

}  // namespace priortrack

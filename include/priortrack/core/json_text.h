// priortrack/core/json_text.h — where in a JSON text a problem is, for error messages.
//
// nlohmann::json keeps no positions in its values and reports syntax errors as byte counts,
// so every JSON reader of priortrack (camera, pose layout, observations, ...) turns those into
// the 1-based line numbers of ParseError (core/error.h) through these helpers:
//
//   try { j = nlohmann::json::parse(text.begin(), text.end()); }
//   catch (const nlohmann::json::exception& e) { throw json_parse_error(text, path, e); }
//
// json_parse_error names the line of a syntax error (the line holding the offending byte) and,
// for a number outside the range of double such as 1e999, the line of that literal; any other
// nlohmann exception becomes a ParseError of the file too, so no bare library message reaches
// the user.
#pragma once

#include <cstddef>
#include <exception>
#include <string>
#include <string_view>

#include "priortrack/core/error.h"

namespace priortrack {

/// 1-based line holding the byte at 0-based `offset` (the last line when offset is past the end).
int line_of_offset(std::string_view text, std::size_t offset);

/// 1-based line of nlohmann's `parse_error::byte` (the count of bytes read, the offending byte
/// being the last of them); 1 for byte 0.
int line_of_parse_error_byte(std::string_view text, std::size_t byte);

/// Line of the first `"key"` in the text, 0 when the key does not occur.
int line_of_key(std::string_view text, std::string_view key);

/// The ParseError of `source` for an exception thrown while parsing or reading the JSON `text`:
/// nlohmann's parse_error (at its line: "expected `what`", e.g. "OpenPose JSON"), a number
/// overflow (at the literal's line: "a number within the range of double"), or any other
/// exception (line 0, its message).
ParseError json_parse_error(std::string_view text, const std::string& source, const std::exception& error,
                            const std::string& what = "valid JSON");

}  // namespace priortrack

// src/io/text_scan.h — private helpers shared by the ASF, AMC and BVH readers and writers.
//
// The readers work line by line: mocap files are line oriented (one AMC bone per line, one BVH
// frame per line), line numbers are needed for every error message, and a line splitter plus
// std::from_chars is an order of magnitude faster than an istringstream per token (a 900 KB AMC
// parses in a few milliseconds).
#pragma once

#include <numbers>
#include <string>
#include <string_view>
#include <vector>

namespace priortrack::io_detail {

/// Degrees to radians (ASF/AMC and BVH angles are in degrees).
inline constexpr double kDegToRad = std::numbers::pi / 180.0;

/// Splits text into lines, accepting LF, CRLF and lone CR endings and skipping a UTF-8 BOM.
class LineReader {
 public:
  explicit LineReader(std::string_view text);

  /// Next line without its ending; false at end of input. Line numbers are 1-based.
  bool next(std::string_view* line);
  /// Number of the line last returned by next() (0 before the first call).
  int line_number() const noexcept { return line_number_; }
  /// Number of the last line of the input (for "ended early" messages).
  int last_line_number() const noexcept { return line_number_ > 0 ? line_number_ : 1; }
  /// Pushes the line last returned back, so that the next call returns it again.
  void unread();

 private:
  std::string_view text_;
  size_t pos_ = 0;
  size_t previous_pos_ = 0;
  int line_number_ = 0;
};

bool is_space(char c) noexcept;
std::string_view trim(std::string_view s) noexcept;
/// Whitespace-separated tokens of `line` (spaces, tabs, stray CR, form feeds), appended to `tokens`
/// after clearing it.
void split_tokens(std::string_view line, std::vector<std::string_view>* tokens);
bool iequals(std::string_view a, std::string_view b) noexcept;

/// Parses a whole token as a finite double ("+1.5", "-.25", "7.6e-016"); false for anything
/// else, including NaN and infinities (they are never valid mocap values).
bool parse_double(std::string_view token, double* out) noexcept;
/// Parses a whole token as a decimal integer.
bool parse_int(std::string_view token, long long* out) noexcept;

/// Appends `value` in plain decimal notation (never an exponent), with `significant` significant
/// digits but at least `min_decimals` and at most max(min_decimals, significant) decimals,
/// trailing zeros removed and "-0" printed as "0". The absolute error is at most
/// 0.5 * 10^-min_decimals, so with min_decimals = 6 angles in degrees round-trip to < 1e-6 degree.
void append_number(std::string* out, double value, int significant, int min_decimals = 6);
std::string format_number(double value, int significant, int min_decimals = 6);

/// Like append_number, but falls back to the shortest exact representation (possibly with an
/// exponent) when that would lose more than a relative 1e-9: for scale factors such as a unit or
/// a frame time, which must survive however small or large they are.
void append_scale(std::string* out, double value, int significant);

}  // namespace priortrack::io_detail

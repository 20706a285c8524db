#include "io/text_scan.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <system_error>

namespace priortrack::io_detail {

LineReader::LineReader(std::string_view text) : text_(text) {
  if (text_.size() >= 3 && static_cast<unsigned char>(text_[0]) == 0xEF &&
      static_cast<unsigned char>(text_[1]) == 0xBB && static_cast<unsigned char>(text_[2]) == 0xBF) {
    pos_ = 3;
  }
  previous_pos_ = pos_;
}

bool LineReader::next(std::string_view* line) {
  if (pos_ >= text_.size()) return false;
  previous_pos_ = pos_;
  size_t end = pos_;
  while (end < text_.size() && text_[end] != '\n' && text_[end] != '\r') ++end;
  *line = text_.substr(pos_, end - pos_);
  if (end < text_.size()) {
    // CRLF counts as one ending; a lone CR (classic Mac) or LF as one each.
    if (text_[end] == '\r' && end + 1 < text_.size() && text_[end + 1] == '\n') end += 2;
    else end += 1;
  }
  pos_ = end;
  ++line_number_;
  return true;
}

void LineReader::unread() {
  if (pos_ != previous_pos_) {
    pos_ = previous_pos_;
    --line_number_;
  }
}

bool is_space(char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

std::string_view trim(std::string_view s) noexcept {
  size_t b = 0, e = s.size();
  while (b < e && is_space(s[b])) ++b;
  while (e > b && is_space(s[e - 1])) --e;
  return s.substr(b, e - b);
}

void split_tokens(std::string_view line, std::vector<std::string_view>* tokens) {
  tokens->clear();
  size_t i = 0;
  const size_t n = line.size();
  while (i < n) {
    while (i < n && is_space(line[i])) ++i;
    if (i >= n) break;
    size_t j = i;
    while (j < n && !is_space(line[j])) ++j;
    tokens->push_back(line.substr(i, j - i));
    i = j;
  }
}

bool iequals(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

bool parse_double(std::string_view token, double* out) noexcept {
  if (token.empty()) return false;
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (*first == '+') {
    ++first;
    if (first == last || *first == '-' || *first == '+') return false;
  }
  // from_chars accepts "nan", "inf" and "infinity"; only digits and '.' may start a value here.
  const char lead = (*first == '-' && first + 1 < last) ? first[1] : *first;
  if (!((lead >= '0' && lead <= '9') || lead == '.')) return false;
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(first, last, v, std::chars_format::general);
  if (ec != std::errc() || ptr != last || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool parse_int(std::string_view token, long long* out) noexcept {
  if (token.empty()) return false;
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (*first == '+') ++first;
  long long v = 0;
  const auto [ptr, ec] = std::from_chars(first, last, v, 10);
  if (ec != std::errc() || ptr != last || first == last) return false;
  *out = v;
  return true;
}

void append_number(std::string* out, double value, int significant, int min_decimals) {
  if (!std::isfinite(value)) {
    // Writers validate their input; this only keeps the output readable if one slips through.
    out->append(std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf"));
    return;
  }
  int decimals = min_decimals;
  if (value != 0.0) {
    const int magnitude = static_cast<int>(std::floor(std::log10(std::abs(value))));
    decimals = std::max(decimals, significant - 1 - magnitude);
  }
  // Beyond `significant` decimals the digits are noise for mocap values (1e-14 degrees is a
  // rounding residue); capping keeps files readable without costing precision that matters.
  decimals = std::clamp(decimals, 0, std::max(min_decimals, significant));
  std::array<char, 400> buf{};
  const auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), value, std::chars_format::fixed, decimals);
  std::string_view s(buf.data(), ec == std::errc() ? static_cast<size_t>(ptr - buf.data()) : 0);
  if (s.find('.') != std::string_view::npos) {
    while (!s.empty() && s.back() == '0') s.remove_suffix(1);
    if (!s.empty() && s.back() == '.') s.remove_suffix(1);
  }
  if (s == "-0" || s.empty()) s = "0";
  out->append(s);
}

void append_scale(std::string* out, double value, int significant) {
  std::string s;
  append_number(&s, value, significant);
  double back = 0;
  if (parse_double(s, &back) && std::abs(back - value) <= 1e-9 * std::abs(value)) {
    out->append(s);
    return;
  }
  std::array<char, 64> buf{};
  const auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  out->append(buf.data(), ec == std::errc() ? static_cast<size_t>(ptr - buf.data()) : 0);
}

std::string format_number(double value, int significant, int min_decimals) {
  std::string s;
  append_number(&s, value, significant, min_decimals);
  return s;
}

}  // namespace priortrack::io_detail

// priortrack/core/error.h — the project's exception types.
//
// Error policy (docs/ARCHITECTURE.md): bad user input throws an exception whose message names
// the file, the line and what was expected versus what was found; broken internal invariants
// throw InternalError with the source location; solver outcomes are returned as Summary
// structs, never thrown.
//
//   throw ParseError(path, 17, "a number for channel Xrotation", "'abc'");
//   // what(): "walk.bvh:17: expected a number for channel Xrotation, found 'abc'"
#pragma once

#include <source_location>
#include <stdexcept>
#include <string>

namespace priortrack {

/// Base class of every exception priortrack throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Malformed or inconsistent input file. line() is 1-based; 0 when the problem is not tied
/// to one line (e.g. a file that ends early reports its last line).
class ParseError : public Error {
 public:
  ParseError(std::string file, int line, const std::string& expected, const std::string& found);
  const std::string& file() const noexcept { return file_; }
  int line() const noexcept { return line_; }

 private:
  std::string file_;
  int line_;
};

/// A user-supplied argument or value that is invalid (wrong dimension, NaN, unknown name...).
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

/// An I/O failure (cannot open, cannot write, cannot rename).
class IoError : public Error {
 public:
  using Error::Error;
};

/// A broken internal invariant: a bug in priortrack, reported with its source location.
class InternalError : public Error {
 public:
  explicit InternalError(const std::string& what,
                         std::source_location where = std::source_location::current());
};

/// Throws InternalError when `condition` is false. Cheap enough for hot paths' entry checks.
inline void ensure(bool condition, const char* what,
                   std::source_location where = std::source_location::current()) {
  if (!condition) throw InternalError(what, where);
}

/// Quotes a token for error messages: 'abc', or <end of file> for an empty token.
std::string quoted(const std::string& token);

/// For the Options structs' IsValid(std::string* error): stores `why` in *error (when given)
/// and returns false, e.g. `if (n < 1) return invalid_option(error, "n must be >= 1");`.
inline bool invalid_option(std::string* error, std::string why) {
  if (error) *error = std::move(why);
  return false;
}

/// A number as a message shows it: shortest round-trip form (0.5, 1e-09, nan, inf).
std::string number_text(double value);

}  // namespace priortrack

// InputError: a bad input file or flag, reported to the user as one line that starts with where
// the problem is:  "<file>:<line>:<column>: <key path>: expected <what>, got <what came>".
//
// The command-line tools print it as "error: <message>" on stderr and exit with code 2
// (docs/errors.md). It derives from flatquad::Error, the library's boundary exception.
#pragma once

#include <string>

#include "flatquad/core/error.hpp"

namespace flatquad::cli {

/// A position in an input file, 1-based; 0 means unknown.
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
};

/// "file:line:column" (or "file:line", or "file" when line or column are unknown).
inline std::string to_string(const SourceLocation& where) {
  std::string s = where.file.empty() ? std::string("<input>") : where.file;
  if (where.line > 0) {
    s += ":" + std::to_string(where.line);
    if (where.column > 0) s += ":" + std::to_string(where.column);
  }
  return s;
}

class InputError : public Error {
 public:
  /// `what` is the part after the location, e.g. "plan.spline.order: expected an integer >= 5,
  /// got 3".
  InputError(const SourceLocation& where, const std::string& what)
      : Error(to_string(where) + ": " + what), where_(where), message_(what) {}

  const SourceLocation& where() const { return where_; }
  /// The message without its location: "<key path>: <what>".
  const std::string& message() const { return message_; }

 private:
  SourceLocation where_;
  std::string message_;
};

}  // namespace flatquad::cli

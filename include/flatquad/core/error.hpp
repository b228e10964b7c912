// flatquad::Error: the one exception type thrown at API and CLI boundaries.
//
// Hot paths (solver callbacks, ODE right-hand sides, controller steps) never throw; they return a
// status. Error is for construction-time and input problems: its message says what was expected
// and what came.
#pragma once

#include <stdexcept>
#include <string>

namespace flatquad {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// Throws Error(message) when `condition` is false.
inline void require(bool condition, const std::string& message) {
  if (!condition) throw Error(message);
}

}  // namespace flatquad

// Small pieces both commands share: exit codes, error printing, output-path checks.
#pragma once

#include <exception>
#include <filesystem>
#include <iostream>
#include <new>
#include <string>

#include "input_error.hpp"

namespace flatquad::cli {

/// Exit codes (docs/errors.md).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   ///< solver, verification or tracking failure
inline constexpr int kExitBadInput = 2;  ///< bad scenario, plan file or command line

/// Prints "error: <message>" on stderr, one line.
inline void print_error(const std::string& message) {
  std::string line = message;
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  std::cerr << "error: " << line << std::endl;
}

inline void print_warning(const std::string& message) {
  std::cerr << "warning: " << message << std::endl;
}

/// The body of a command's main(): runs `run`, and turns an exception that escapes it into one
/// line, "error: out of memory" or "error: internal error: ...", and exit code 1.
inline int run_guarded(int (*run)(int, char**), int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    print_error("out of memory");
  } catch (const std::exception& e) {
    print_error(std::string("internal error: ") + e.what());
  } catch (...) {
    print_error("internal error");
  }
  return kExitFailure;
}

/// Checks that `path` can be a file we create: not a directory, its directory exists. `flag`
/// names the option in the message. Throws InputError.
inline void check_output_file(const std::string& path, const std::string& flag) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path p(path);
  const SourceLocation where{"command line", 0, 0};
  if (path.empty()) throw InputError(where, flag + ": expected a file name, got nothing");
  if (fs::is_directory(p, ec)) {
    throw InputError(where, flag + ": expected a file name, got the directory '" + path + "'");
  }
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  if (!fs::is_directory(dir, ec)) {
    throw InputError(where, flag + ": expected a file in an existing directory, got '" + path +
                                "' (no directory '" + dir.string() + "')");
  }
}

}  // namespace flatquad::cli

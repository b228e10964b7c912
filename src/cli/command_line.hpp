// Parsing a command's line with CLI11, the same way in every tool.
#pragma once

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "cli_common.hpp"

namespace flatquad::cli {

/// Parses argv into `app`. Returns nothing when the command goes on, or the exit code to return:
/// 0 after --help or --version (CLI11 printed it), kExitBadInput for a bad command line, after
/// one line "error: command line: ... (see <command> --help)".
inline std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv,
                                             const std::string& command) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    print_error(std::string("command line: ") + e.what() + " (see " + command + " --help)");
    return kExitBadInput;
  }
  return std::nullopt;
}

}  // namespace flatquad::cli

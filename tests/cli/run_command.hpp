// Runs one of the real executables in a child process and captures its exit status and output,
// for the command-line tests.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace flatquad::testing {

struct CommandResult {
  int exit_code = -1;  ///< exit status, or -1 when killed by a signal
  int signal = 0;      ///< the signal that ended it, 0 if none
  std::string out;     ///< stdout
  std::string err;     ///< stderr
};

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

/// A fresh, empty directory under the system temporary directory, removed on destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    std::string templ =
        (std::filesystem::temp_directory_path() / ("flatquad-" + tag + "-XXXXXX")).string();
    path_ = ::mkdtemp(templ.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// Starts `argv[0]` with `argv` in `cwd`; stdout and stderr go to files in `capture_dir`.
/// Returns the child's pid.
inline pid_t start_command(const std::vector<std::string>& argv, const std::filesystem::path& cwd,
                           const std::filesystem::path& capture_dir) {
  const std::string out_path = (capture_dir / "stdout.txt").string();
  const std::string err_path = (capture_dir / "stderr.txt").string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(cwd.c_str()) != 0) ::_exit(127);
    const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (out < 0 || err < 0) ::_exit(127);
    ::dup2(out, 1);
    ::dup2(err, 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  return pid;
}

inline CommandResult wait_command(pid_t pid, const std::filesystem::path& capture_dir) {
  CommandResult r;
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  r.out = read_file(capture_dir / "stdout.txt");
  r.err = read_file(capture_dir / "stderr.txt");
  std::error_code ec;
  std::filesystem::remove(capture_dir / "stdout.txt", ec);
  std::filesystem::remove(capture_dir / "stderr.txt", ec);
  return r;
}

/// Runs the command to completion. Captured output is staged in `capture_dir` (which must not be
/// a directory the test inspects for created files).
inline CommandResult run_command(const std::vector<std::string>& argv,
                                 const std::filesystem::path& cwd,
                                 const std::filesystem::path& capture_dir) {
  return wait_command(start_command(argv, cwd, capture_dir), capture_dir);
}

/// The lines of `text` (without the trailing newline).
inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream s(text);
  std::string line;
  while (std::getline(s, line)) out.push_back(line);
  return out;
}

/// Names of the entries of a directory, sorted.
inline std::vector<std::string> list_dir(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

/// JSON text (plan summaries, tracking summaries) without the lines of wall-clock times, the
/// `*_seconds` keys: the only fields that may differ between two runs of the same input.
inline std::string without_timings(const std::string& text) {
  std::string out;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    if (line.find("_seconds\"") == std::string::npos) out += line + "\n";
    start = end + 1;
  }
  return out;
}

}  // namespace flatquad::testing

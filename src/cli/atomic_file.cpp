// Atomic output files and signal cleanup; see atomic_file.hpp.
#include "atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "flatquad/core/error.hpp"

namespace flatquad::cli {

namespace {

// Temporary paths the signal handler must remove. Slots are claimed under a mutex by normal code;
// the handler only reads them (async-signal-safe: plain loads and unlink()).
constexpr int kSlots = 64;
constexpr std::size_t kPathMax = 4096;
char g_paths[kSlots][kPathMax];
volatile std::sig_atomic_t g_in_use[kSlots];
std::mutex g_mutex;

int claim_slot(const std::string& path) {
  if (path.size() + 1 > kPathMax) return -1;
  std::lock_guard<std::mutex> lock(g_mutex);
  for (int i = 0; i < kSlots; ++i) {
    if (!g_in_use[i]) {
      std::memcpy(g_paths[i], path.c_str(), path.size() + 1);
      std::atomic_signal_fence(std::memory_order_seq_cst);
      g_in_use[i] = 1;
      return i;
    }
  }
  return -1;
}

void release_slot(int slot) {
  if (slot < 0) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  g_in_use[slot] = 0;
}

extern "C" void cleanup_and_reraise(int sig) {
  for (int i = 0; i < kSlots; ++i) {
    if (g_in_use[i]) ::unlink(g_paths[i]);
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

mode_t file_mode() {
  static const mode_t mode = [] {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    return static_cast<mode_t>(0666 & ~mask);
  }();
  return mode;
}

}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  namespace fs = std::filesystem;
  const fs::path target(path_);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  const std::string name = target.filename().string();
  require(!name.empty() && name != "." && name != "..",
          "cannot write '" + path_ + "': expected a file name, got a directory");
  std::string templ = (dir / ("." + name + ".tmp-XXXXXX")).string();
  // Claim the cleanup slot before the file exists, so a signal between mkstemp and the claim
  // cannot leave it behind; the slot's path is updated once mkstemp has chosen the name.
  slot_ = claim_slot(templ);
  const int fd = ::mkstemp(templ.data());
  if (fd < 0) {
    const int err = errno;
    release_slot(slot_);
    slot_ = -1;
    throw Error("cannot write '" + path_ + "': cannot create a temporary file in '" +
                dir.string() + "': " + std::strerror(err));
  }
  temp_path_ = templ;
  if (slot_ >= 0) {
    std::lock_guard<std::mutex> lock(g_mutex);
    std::memcpy(g_paths[slot_], temp_path_.c_str(), temp_path_.size() + 1);
  }
  ::fchmod(fd, file_mode());
  file_ = ::fdopen(fd, "wb");
  if (!file_) {
    ::close(fd);
    discard();
    throw Error("cannot write '" + path_ + "': fdopen failed");
  }
}

AtomicFile::~AtomicFile() { discard(); }

void AtomicFile::discard() {
  if (file_) {
    std::fclose(file_);
    file_ = nullptr;
  }
  if (!temp_path_.empty()) {
    ::unlink(temp_path_.c_str());
    temp_path_.clear();
  }
  release_slot(slot_);
  slot_ = -1;
}

void AtomicFile::write(const char* data, std::size_t size) {
  if (!file_ || failed_) return;
  if (std::fwrite(data, 1, size, file_) != size) failed_ = true;
}

void AtomicFile::commit() {
  require(file_ != nullptr, "cannot write '" + path_ + "': the file is already closed");
  bool ok = !failed_ && std::fflush(file_) == 0 && ::fsync(::fileno(file_)) == 0;
  const int err = errno;
  ok = (std::fclose(file_) == 0) && ok;
  file_ = nullptr;
  if (!ok) {
    discard();
    throw Error("cannot write '" + path_ + "': " + std::strerror(err));
  }
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    const int rename_err = errno;
    discard();
    throw Error("cannot write '" + path_ + "': " + std::strerror(rename_err));
  }
  temp_path_.clear();
  release_slot(slot_);
  slot_ = -1;
}

void write_file_atomically(const std::string& path, const std::string& contents) {
  AtomicFile file(path);
  file.write(contents);
  file.commit();
}

void install_signal_cleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction action {};
    action.sa_handler = &cleanup_and_reraise;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0;
    ::sigaction(SIGINT, &action, nullptr);
    ::sigaction(SIGTERM, &action, nullptr);
    ::sigaction(SIGHUP, &action, nullptr);
  });
}

}  // namespace flatquad::cli

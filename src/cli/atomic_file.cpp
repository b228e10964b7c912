// Atomic output files and signal cleanup; see atomic_file.hpp.
#include "atomic_file.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sys/stat.h>
#include <sys/syscall.h>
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

// The thread that installed the handlers (main). Libraries start threads of their own (the BLAS
// under Ipopt), and the kernel may run the handler on any of them, concurrently with the main
// thread creating or renaming a file; the handler therefore forwards the signal to the main
// thread, which blocks it around those steps (SignalBlock), so the slots it reads are complete.
volatile std::sig_atomic_t g_main_tid = 0;

extern "C" void cleanup_and_reraise(int sig) {
  const auto self = static_cast<std::sig_atomic_t>(::syscall(SYS_gettid));
  if (g_main_tid != 0 && self != g_main_tid) {
    ::syscall(SYS_tgkill, ::getpid(), g_main_tid, sig);  // pending there until it unblocks
    return;
  }
  for (int i = 0; i < kSlots; ++i) {
    if (g_in_use[i]) ::unlink(g_paths[i]);
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

/// Blocks SIGINT, SIGTERM and SIGHUP in this thread while it lives.
class SignalBlock {
 public:
  SignalBlock() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    ::pthread_sigmask(SIG_BLOCK, &set, &previous_);
  }
  ~SignalBlock() { ::pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }
  SignalBlock(const SignalBlock&) = delete;
  SignalBlock& operator=(const SignalBlock&) = delete;

 private:
  sigset_t previous_;
};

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
  int fd = -1;
  {
    // Signals wait until the file exists and its name is in the cleanup slot.
    const SignalBlock block;
    slot_ = claim_slot(templ);
    fd = ::mkstemp(templ.data());
    if (fd >= 0 && slot_ >= 0) {
      std::lock_guard<std::mutex> lock(g_mutex);
      std::memcpy(g_paths[slot_], templ.c_str(), templ.size() + 1);
    }
  }
  if (fd < 0) {
    const int err = errno;
    release_slot(slot_);
    slot_ = -1;
    throw Error("cannot write '" + path_ + "': cannot create a temporary file in '" + dir.string() +
                "': " + std::strerror(err));
  }
  temp_path_ = templ;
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
  const SignalBlock block;  // the rename and the release of the slot go together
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
    g_main_tid = static_cast<std::sig_atomic_t>(::syscall(SYS_gettid));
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

// Atomic output files: data goes to a temporary file in the destination's directory, which is
// renamed over the destination only when complete (rename(2) is atomic within a file system).
// A reader therefore sees either the old file or the new one, never part of one.
//
// install_signal_cleanup() makes SIGINT and SIGTERM remove the temporary files in flight before
// the process dies with the signal, so an interrupted run leaves nothing behind either.
#pragma once

#include <cstdio>
#include <string>

namespace flatquad::cli {

class AtomicFile {
 public:
  /// Creates the temporary file next to `path`. Throws flatquad::Error when it cannot.
  explicit AtomicFile(std::string path);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  /// Removes the temporary file unless commit() succeeded.
  ~AtomicFile();

  void write(const char* data, std::size_t size);
  void write(const std::string& s) { write(s.data(), s.size()); }
  /// Flushes, syncs and renames the temporary file to the destination. Throws flatquad::Error on
  /// failure (the destination is then untouched and the temporary file removed).
  void commit();

  const std::string& path() const { return path_; }
  const std::string& temporary_path() const { return temp_path_; }

 private:
  void discard();

  std::string path_;
  std::string temp_path_;
  std::FILE* file_ = nullptr;
  int slot_ = -1;
  bool failed_ = false;
};

/// Writes `contents` to `path` through an AtomicFile.
void write_file_atomically(const std::string& path, const std::string& contents);

/// Installs SIGINT/SIGTERM handlers that unlink the temporary files of live AtomicFiles and then
/// re-raise the signal with its default action (exit status 128 + signal). Idempotent. Call it
/// from the main thread (the one that writes the files): a signal that the kernel hands to
/// another thread is forwarded there.
void install_signal_cleanup();

}  // namespace flatquad::cli

// libFuzzer target: the plan-summary reader (flatquad-track --plan plan.json) on arbitrary
// bytes, through a scratch file (the reader takes a path). The property is in fuzz_checks.hpp.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "fuzz_checks.hpp"

namespace {

std::string scratch_path() {
  std::error_code ec;
  const std::filesystem::path shm("/dev/shm");
  const std::filesystem::path dir =
      std::filesystem::is_directory(shm, ec) ? shm : std::filesystem::temp_directory_path();
  return (dir / ("flatquad-fuzz-" + std::to_string(::getpid()) + ".json")).string();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = scratch_path();
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string bad = flatquad::fuzz::check_plan_json(text, path);
  std::remove(path.c_str());
  if (!bad.empty()) {
    std::fprintf(stderr, "fuzz_plan_json: %s\n", bad.c_str());
    std::abort();
  }
  return 0;
}

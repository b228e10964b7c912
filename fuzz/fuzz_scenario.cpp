// libFuzzer target: the scenario loader (src/cli/scenario_loader.cpp) on arbitrary bytes.
// The property is in fuzz_checks.hpp; a violation aborts, so libFuzzer keeps the input.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string bad = flatquad::fuzz::check_scenario(text);
  if (!bad.empty()) {
    std::fprintf(stderr, "fuzz_scenario: %s\n", bad.c_str());
    std::abort();
  }
  return 0;
}

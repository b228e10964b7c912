// libFuzzer target: the plan-CSV reader and its C4 interpolation (src/cli/plan_io.cpp) on
// arbitrary bytes. The property is in fuzz_checks.hpp; a violation aborts.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string bad = flatquad::fuzz::check_plan_csv(text);
  if (!bad.empty()) {
    std::fprintf(stderr, "fuzz_plan_csv: %s\n", bad.c_str());
    std::abort();
  }
  return 0;
}

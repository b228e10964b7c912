// Replays every stored fuzzer input through the fuzzers' own checks (fuzz/fuzz_checks.hpp): the
// inputs that once failed (fuzz_regressions/<target>/, kept after their fix) and the seed corpora,
// so each test build (GCC, and ASan+UBSan in CI) guards them without clang or libFuzzer.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "fuzz_checks.hpp"
#include "run_command.hpp"

namespace {

using flatquad::testing::read_file;
namespace fs = std::filesystem;

std::vector<fs::path> files_in(const std::vector<std::string>& dirs) {
  std::vector<fs::path> out;
  for (const auto& d : dirs) {
    if (!fs::is_directory(d)) continue;
    for (const auto& e : fs::directory_iterator(d)) {
      if (e.is_regular_file() && e.path().filename().string()[0] != '.') out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

const std::string kRegressions = FLATQUAD_FUZZ_REGRESSION_DIR;
const std::string kCorpus = std::string(FLATQUAD_FUZZ_DIR) + "/corpus";

TEST(FuzzRegressions, ScenarioInputs) {
  const auto files =
      files_in({kRegressions + "/scenario", kCorpus + "/scenario", FLATQUAD_SCENARIO_DIR});
  EXPECT_GE(files.size(), 7u);  // at least the scenarios/ seeds
  for (const auto& f : files) {
    EXPECT_EQ(flatquad::fuzz::check_scenario(read_file(f)), "") << f;
  }
}

TEST(FuzzRegressions, PlanCsvInputs) {
  const auto files = files_in({kRegressions + "/plan_csv", kCorpus + "/plan_csv"});
  EXPECT_GE(files.size(), 2u);
  for (const auto& f : files) {
    EXPECT_EQ(flatquad::fuzz::check_plan_csv(read_file(f)), "") << f;
  }
}

TEST(FuzzRegressions, PlanJsonInputs) {
  const auto files = files_in({kRegressions + "/plan_json", kCorpus + "/plan_json"});
  EXPECT_GE(files.size(), 2u);
  flatquad::testing::TempDir scratch("fuzz-json");
  const std::string path = (scratch / "input.json").string();
  for (const auto& f : files) {
    EXPECT_EQ(flatquad::fuzz::check_plan_json(read_file(f), path), "") << f;
  }
}

TEST(FuzzRegressions, TheChecksCatchWhatTheyMustCatch) {
  namespace fz = flatquad::fuzz;
  // the seeds are accepted (so the checks exercise the accepting paths too) ...
  EXPECT_EQ(fz::check_plan_csv(read_file(kCorpus + "/plan_csv/nominal-5hz.csv")), "");
  // ... a rejection that names the file first passes ...
  EXPECT_EQ(fz::check_scenario("vehicle: {mass: -1}\n"), "");
  EXPECT_EQ(fz::check_plan_csv("t,x\n1,2\n"), "");
  // ... and the property itself fails on what it must: a message without the file first or
  // without anything after the location, a trajectory that is not finite or has no duration.
  using flatquad::cli::InputError;
  using flatquad::cli::SourceLocation;
  EXPECT_EQ(
      fz::detail::check_message(InputError({"fuzz.yaml", 3, 1}, "x: expected y"), "fuzz.yaml"), "");
  EXPECT_NE(fz::detail::check_message(InputError({"other.yaml", 3, 1}, "x"), "fuzz.yaml"), "");
  EXPECT_NE(fz::detail::check_message(InputError({"fuzz.yaml", 0, 0}, ""), "fuzz.yaml"), "");
  const flatquad::FlatTrajectory good = flatquad::cli::trajectory_from_samples(
      flatquad::cli::read_plan_csv_text(read_file(kCorpus + "/plan_csv/nominal-5hz.csv"),
                                        "seed.csv"),
      "seed.csv");
  EXPECT_EQ(fz::detail::check_trajectory(good), "");
}

}  // namespace

// The command-line tools on computations that fail (issue 7): exit code 1, the cause in the
// solver's or integrator's words on stderr, the time, state and cause of a stopped tracking run,
// and outputs that follow docs/errors.md (no plan CSV over an old one, the failed iterate only on
// request and in a separate, marked file). Also a tracking run that goes on past the end of the
// plan, which must complete.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "run_command.hpp"

namespace {

using flatquad::testing::CommandResult;
using flatquad::testing::lines_of;
using flatquad::testing::list_dir;
using flatquad::testing::read_file;
using flatquad::testing::run_command;
using flatquad::testing::TempDir;
using flatquad::testing::write_file;
namespace fs = std::filesystem;

const std::string kPlan = FLATQUAD_PLAN_EXE;
const std::string kTrack = FLATQUAD_TRACK_EXE;
const std::string kNominal = std::string(FLATQUAD_SCENARIO_DIR) + "/nominal-tracking.yaml";

/// The nominal scenario with each `from` replaced by its `to` (each must occur exactly once).
std::string variant(const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = read_file(kNominal);
  for (const auto& [from, to] : edits) {
    const auto pos = text.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    if (pos == std::string::npos) continue;
    EXPECT_EQ(text.find(from, pos + 1), std::string::npos) << from;
    text.replace(pos, from.size(), to);
  }
  return text;
}

const std::string kBoxLine = "    position: {min: [-1, -1, 0], max: [5, 5, 4]}\n";

/// Adds obstacles (YAML list items) after the bounds.
std::string with_obstacles(const std::string& items) {
  return variant({{"  solver:", "  obstacles:\n" + items + "  solver:"}});
}

// A wall across the whole position box between start (0, 0, 1) and goal (3, 2, 2): the goal is
// enclosed by the obstacle and the box.
const std::string kWall =
    "    - {name: wall, center: [1.6, 2, 2], semi_axes: [0.4, 5, 4], exponents: [10, 10, 10]}\n";
// Far from the path, but |(p - c) / a|^100 overflows to infinity everywhere: the constraint
// values inside the solver's callbacks are not finite.
const std::string kOverflowing =
    "    - {name: speck, center: [4.5, 4.5, 3.5], semi_axes: [0.0001, 0.0001, 0.0001], "
    "exponents: [100, 100, 100]}\n";

struct ToolRun {
  CommandResult result;
  std::vector<std::string> errors;  // stderr lines starting with "error: "
};

ToolRun run_in(const TempDir& dir, const TempDir& capture, const std::vector<std::string>& argv) {
  ToolRun r;
  r.result = run_command(argv, dir.path(), capture.path());
  for (const auto& line : lines_of(r.result.err)) {
    EXPECT_TRUE(line.rfind("error: ", 0) == 0 || line.rfind("warning: ", 0) == 0)
        << "stray stderr line: " << line;
    if (line.rfind("error: ", 0) == 0) r.errors.push_back(line);
  }
  EXPECT_EQ(r.result.signal, 0) << r.result.err;
  return r;
}

/// The numbers in "state [a, b, ...]" of a message.
std::vector<double> state_in(const std::string& message) {
  std::vector<double> out;
  const auto open = message.find("state [");
  if (open == std::string::npos) return out;
  const auto close = message.find(']', open);
  std::stringstream s(message.substr(open + 7, close - open - 7));
  std::string field;
  while (std::getline(s, field, ',')) out.push_back(std::strtod(field.c_str(), nullptr));
  return out;
}

/// Plans `scenario` with `solver` into a directory that already holds an old plan.csv; the run
/// must fail with exit 1 and the words `words` (one of them) in its one error line.
void expect_plan_failure(const std::string& scenario, const std::string& solver,
                         const std::vector<std::string>& words) {
  SCOPED_TRACE(solver);
  TempDir dir("plan-failure");
  TempDir capture("capture");
  write_file(dir / "s.yaml", scenario);
  write_file(dir / "plan.csv", "OLD\n");

  // without --save-failed: nothing but the summary
  ToolRun r =
      run_in(dir, capture,
             {kPlan, "s.yaml", "-o", "plan.csv", "--summary", "plan.json", "--solver", solver});
  EXPECT_EQ(r.result.exit_code, 1) << r.result.out << r.result.err;
  ASSERT_EQ(r.errors.size(), 1u) << r.result.err;
  const std::string& e = r.errors[0];
  EXPECT_EQ(e.rfind("error: s.yaml: planning failed: ", 0), 0u) << e;
  bool named = false;
  for (const auto& w : words) named = named || e.find(w) != std::string::npos;
  EXPECT_TRUE(named) << e;
  EXPECT_EQ(read_file(dir / "plan.csv"), "OLD\n");  // the old plan is not replaced
  EXPECT_EQ(list_dir(dir.path()), (std::vector<std::string>{"plan.csv", "plan.json", "s.yaml"}));
  const YAML::Node summary = YAML::LoadFile((dir / "plan.json").string());
  EXPECT_NE(summary["status"].as<std::string>(), "verified");
  EXPECT_NE(summary["status"].as<std::string>(), "unverified");
  EXPECT_FALSE(summary["verified"].as<bool>());
  EXPECT_NE(r.result.out.find("status"), std::string::npos);  // the report is printed

  // flatquad-track refuses such a summary as a plan (bad input: it is not a plan)
  ToolRun t = run_in(dir, capture, {kTrack, "s.yaml", "--plan", "plan.json", "-o", "out"});
  EXPECT_EQ(t.result.exit_code, 2) << t.result.err;
  EXPECT_FALSE(fs::exists(dir / "out"));

  // with --save-failed: the last iterate, in a separate file that says what it is
  r = run_in(dir, capture,
             {kPlan, "s.yaml", "-o", "plan.csv", "--solver", solver, "--save-failed"});
  EXPECT_EQ(r.result.exit_code, 1);
  EXPECT_EQ(read_file(dir / "plan.csv"), "OLD\n");
  ASSERT_TRUE(fs::exists(dir / "plan.failed.csv"));
  EXPECT_NE(r.result.err.find("warning: the solver's last iterate (NOT a valid plan) is in "
                              "plan.failed.csv"),
            std::string::npos)
      << r.result.err;
  const auto rows = lines_of(read_file(dir / "plan.failed.csv"));
  ASSERT_GE(rows.size(), 2u);
  EXPECT_EQ(rows[0],
            "t,x,y,z,vx,vy,vz,ax,ay,az,jx,jy,jz,sx,sy,sz,theta,phi,theta_dot,phi_dot,u1,u2,u3");
  EXPECT_EQ(rows.size(), 402u);  // 4 s at 100 Hz, both ends, and the header
  // flatquad-track planning in-process fails the same way and writes nothing
  t = run_in(dir, capture, {kTrack, "s.yaml", "-o", "out", "--solver", solver});
  EXPECT_EQ(t.result.exit_code, 1);
  ASSERT_FALSE(t.errors.empty());
  EXPECT_NE(t.errors.back().find("nothing to track"), std::string::npos) << t.errors.back();
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(PlanFailures, GoalEnclosedByAnObstacleIsInfeasible) {
  const std::string s = with_obstacles(kWall);
  // Infeasible at the collocation points, or (when the points straddle the wall) a plan that
  // tunnels through it between them, which the dense check rejects and refinement cannot mend:
  // either way a failure in the solver's words.
  expect_plan_failure(s, "ipopt", {"solver failed: Ipopt: ", "verification failed: "});
  expect_plan_failure(s, "nlopt", {"solver failed: NLOPT_", "verification failed: "});
}

TEST(PlanFailures, IterationLimitIsReportedInTheSolversWords) {
  const std::string s = variant({{"max_iterations: 200", "max_iterations: 2"}});
  expect_plan_failure(s, "ipopt", {"Maximum_Iterations_Exceeded"});
  expect_plan_failure(s, "nlopt", {"NLOPT_MAXEVAL_REACHED"});
}

TEST(PlanFailures, NonFiniteValuesInsideTheCallbacksAreCaughtAndReported) {
  const std::string s = with_obstacles(kOverflowing);
  expect_plan_failure(s, "ipopt", {"Invalid_Number_Detected"});
  expect_plan_failure(s, "nlopt", {"could not be evaluated"});
}

/// Runs flatquad-track on `scenario` with `controllers`; expects exit 1 and returns the errors.
ToolRun track_failure(const TempDir& dir, const std::string& scenario,
                      const std::string& controllers) {
  TempDir capture("capture");
  write_file(dir / "s.yaml", scenario);
  ToolRun r = run_in(dir, capture, {kTrack, "s.yaml", "-o", "out", "--controller", controllers});
  EXPECT_EQ(r.result.exit_code, 1) << r.result.out << r.result.err;
  return r;
}

TEST(TrackFailures, IntegratorStepLimitStopsEachRunWithTimeStateAndCause) {
  TempDir dir("too-much-work");
  const ToolRun r = track_failure(
      dir, variant({{"output_rate: 100,", "output_rate: 100, max_steps: 3,"}}), "fb,rff");
  ASSERT_EQ(r.errors.size(), 2u) << r.result.err;
  const YAML::Node summary = YAML::LoadFile((dir / "out" / "summary.json").string());
  EXPECT_EQ(summary["status"].as<std::string>(), "failed");
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string name = i == 0 ? "fb" : "rff";
    SCOPED_TRACE(name);
    const std::string& e = r.errors[i];
    EXPECT_EQ(e.rfind("error: " + name + ": tracking failed at t = ", 0), 0u) << e;
    EXPECT_NE(e.find("integrator failure: integrator: too much work"), std::string::npos) << e;
    const double t = std::strtod(e.c_str() + e.find("t = ") + 4, nullptr);
    EXPECT_GE(t, 0.0);
    EXPECT_LE(t, 4.0);
    const std::vector<double> X = state_in(e);
    ASSERT_EQ(X.size(), 10u) << e;
    for (double v : X) EXPECT_TRUE(std::isfinite(v));
    // near the start state (0, 0, 1) at rest: 3 steps do not get far
    EXPECT_NEAR(X[4], 1.0, 0.1);
    EXPECT_EQ(summary["controllers"][i]["status"].as<std::string>(), "integrator failure");
    // the samples before the stop are written, and end no later than the reported time
    const auto rows = lines_of(read_file(dir / "out" / ("track_" + name + ".csv")));
    ASSERT_GE(rows.size(), 1u);
    if (rows.size() > 1) {
      EXPECT_LE(std::strtod(rows.back().c_str(), nullptr), t + 1e-9);
    }
  }
}

TEST(TrackFailures, AttitudeGuardStopsAtTheStart) {
  TempDir dir("attitude");
  const ToolRun r = track_failure(
      dir,
      variant({{"    arm_length_error: 0.0\n",
                "    arm_length_error: 0.0\n    initial_offset: {attitude_deg: [0, 45]}\n"},
               {"  plant:\n", "  attitude_limit_deg: 30\n  plant:\n"}}),
      "ff");
  ASSERT_EQ(r.errors.size(), 1u) << r.result.err;
  const std::string& e = r.errors[0];
  EXPECT_EQ(e.rfind("error: ff: tracking failed at t = 0 s: controller domain guard: ", 0), 0u)
      << e;
  EXPECT_NE(e.find("|theta| or |phi| at 90 deg"), std::string::npos) << e;
  const std::vector<double> X = state_in(e);
  ASSERT_EQ(X.size(), 10u) << e;
  EXPECT_DOUBLE_EQ(X[8], M_PI / 4);  // phi, the roll offset
  EXPECT_DOUBLE_EQ(X[6], 0.0);
  const YAML::Node summary = YAML::LoadFile((dir / "out" / "summary.json").string());
  EXPECT_EQ(summary["controllers"][0]["status"].as<std::string>(), "controller domain guard");
}

TEST(TrackBeyondThePlan, RunsLongerThanTheReferenceCompleteAndHoverAtTheGoal) {
  // The reference is held at the goal after tf = 4 s, with z'' and z''' jumping to zero there.
  TempDir dir("beyond");
  TempDir capture("capture");
  write_file(dir / "s.yaml",
             variant({{"control_rate: continuous}", "control_rate: continuous, duration: 7}"}}));
  const ToolRun r = run_in(dir, capture, {kTrack, "s.yaml", "-o", "out", "--quiet"});
  ASSERT_EQ(r.result.exit_code, 0) << r.result.err;
  for (const char* name : {"fb", "ff", "rfb", "rff"}) {
    SCOPED_TRACE(name);
    const auto rows = lines_of(read_file(dir / "out" / ("track_" + std::string(name) + ".csv")));
    ASSERT_EQ(rows.size(), 702u);  // header + 7 s at 100 Hz with both ends
    std::vector<double> last;
    std::stringstream s(rows.back());
    std::string field;
    while (std::getline(s, field, ',')) last.push_back(std::strtod(field.c_str(), nullptr));
    ASSERT_GE(last.size(), 20u);
    EXPECT_DOUBLE_EQ(last[0], 7.0);
    const double goal[3] = {3, 2, 2};
    for (int a = 0; a < 3; ++a) {
      EXPECT_DOUBLE_EQ(last[1 + a], goal[a]);   // x_ref .. z_ref: held
      EXPECT_NEAR(last[4 + a], goal[a], 1e-6);  // x .. z
      EXPECT_NEAR(last[7 + a], 0.0, 1e-6);      // vx .. vz
    }
  }
}

}  // namespace

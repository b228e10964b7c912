// Determinism and reentrancy (issue 7): the same scenario gives byte-identical outputs on
// repeated runs of the commands, and planners and closed-loop simulations running concurrently
// in threads give bit-for-bit the results they give alone (no hidden shared state in the
// planner, Ipopt, NLopt, CVODE, muParser or the noise generator).
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "backends.hpp"
#include "run_command.hpp"
#include "scenario.hpp"

namespace {

using flatquad::testing::list_dir;
using flatquad::testing::read_file;
using flatquad::testing::run_command;
using flatquad::testing::TempDir;
using flatquad::testing::without_timings;
using flatquad::testing::write_file;
namespace cli = flatquad::cli;
namespace fs = std::filesystem;

const std::string kScenarios = FLATQUAD_SCENARIO_DIR;

// Everything that can vary between runs of a stochastic-looking experiment: noise, disturbance
// expressions, an arm-length error, an initial offset, a sampled controller.
const std::string kNoisy = R"yaml(name: noisy
vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}
plan:
  horizon: 4.0
  cost: min_snap
  spline: {intervals: 4, order: 8, smoothness: 5}
  collocation: {points: 30, nodes: chebyshev_gauss_lobatto}
  start: {position: [0, 0, 1], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  goal:  {position: [3, 2, 2], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  bounds:
    position: {min: [-1, -1, 0], max: [5, 5, 4]}
    attitude_deg: {min: [-30, -30], max: [30, 30]}
  solver: {name: ipopt, tolerance: 1.0e-9, max_iterations: 200}
track:
  controllers: [fb, ff, rfb, rff]
  gains: {x: [625, 500, 150, 20], y: [625, 500, 150, 20], z: [25, 10]}
  robust: {alpha: 0.4, beta: 1.0, epsilon: 0.1, Q: identity}
  plant:
    arm_length_error: 0.3
    disturbances: {x: "0.2*cos(2*t)+0.1", y: "0.1*sin(3*t)", z: "0.05", theta: "0", phi: "0"}
    noise: {position: 0.001, velocity: 0.002, attitude_deg: 0.05, rates_deg: 0.1, seed: 7}
    initial_offset: {position: [0.05, -0.05, 0.02]}
  integrator: {rtol: 1.0e-8, atol: 1.0e-10, output_rate: 100, control_rate: 500}
)yaml";

/// Runs `argv` in two fresh directories and expects every file they create to be identical
/// (JSON up to the timings). Returns the number of files compared.
int expect_identical_reruns(const std::vector<std::string>& argv, const std::string& scenario) {
  TempDir a("rerun-a"), b("rerun-b"), capture("capture");
  for (const TempDir* d : {&a, &b}) {
    write_file(*d / "s.yaml", scenario);
    const auto r = run_command(argv, d->path(), capture.path());
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  int compared = 0;
  std::function<void(const fs::path&)> walk = [&](const fs::path& rel) {
    EXPECT_EQ(list_dir(a / rel.string()), list_dir(b / rel.string())) << rel;
    for (const auto& name : list_dir(a / rel.string())) {
      const fs::path p = rel / name;
      if (fs::is_directory(a / p.string())) {
        walk(p);
        continue;
      }
      const std::string x = read_file(a / p.string()), y = read_file(b / p.string());
      if (p.extension() == ".json") {
        EXPECT_EQ(without_timings(x), without_timings(y)) << p;
      } else {
        EXPECT_TRUE(x == y) << p << " differs between two runs";
      }
      ++compared;
    }
  };
  walk(".");
  return compared;
}

TEST(Determinism, PlanningTwiceGivesByteIdenticalOutputs) {
  // obstacles, refinement re-solves and the dense check (Ipopt), and the NLopt backend
  const std::string sim1 = read_file(kScenarios + "/paper-sim1.yaml");
  EXPECT_EQ(expect_identical_reruns({FLATQUAD_PLAN_EXE, "s.yaml", "-o", "plan.csv", "--summary",
                                     "plan.json", "--quiet"},
                                    sim1),
            3);  // s.yaml, plan.csv, plan.json
  EXPECT_EQ(expect_identical_reruns({FLATQUAD_PLAN_EXE, "s.yaml", "-o", "plan.csv", "--summary",
                                     "plan.json", "--solver", "nlopt", "--quiet"},
                                    kNoisy),
            3);
}

TEST(Determinism, TrackingTwiceGivesByteIdenticalOutputs) {
  EXPECT_EQ(expect_identical_reruns({FLATQUAD_TRACK_EXE, "s.yaml", "-o", "out", "--quiet"}, kNoisy),
            6);  // s.yaml, summary.json, 4 CSVs
}

// ---- threads ------------------------------------------------------------------------------------

void expect_same_plan(const flatquad::PlanResult& a, const flatquad::PlanResult& b) {
  ASSERT_EQ(a.status, b.status) << a.message << " / " << b.message;
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.objective, b.objective);
  EXPECT_EQ(a.horizon, b.horizon);
  EXPECT_EQ(a.total_iterations, b.total_iterations);
  EXPECT_EQ(a.solves, b.solves);
  EXPECT_EQ(a.collocation_times, b.collocation_times);
  ASSERT_EQ(a.has_trajectory(), b.has_trajectory());
  ASSERT_TRUE(a.has_trajectory());
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_TRUE(a.trajectory.bspline().control_points(axis) ==
                b.trajectory.bspline().control_points(axis))
        << "axis " << axis;
  }
}

void expect_same_run(const flatquad::SimulationResult& a, const flatquad::SimulationResult& b) {
  ASSERT_EQ(a.status, b.status) << a.message << " / " << b.message;
  EXPECT_EQ(a.controller_calls, b.controller_calls);
  EXPECT_EQ(a.statistics.steps, b.statistics.steps);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    if (!(a.samples[i].state == b.samples[i].state) ||
        !(a.samples[i].input == b.samples[i].input)) {
      ADD_FAILURE() << "sample " << i << " (t = " << a.samples[i].t << ") differs";
      return;
    }
  }
  EXPECT_TRUE(a.metrics.control_effort == b.metrics.control_effort);
}

/// Runs f(0) and f(1) at the same time, `rounds` times.
template <class F>
void concurrently(int rounds, F f) {
  for (int r = 0; r < rounds; ++r) {
    std::thread first([&] { f(0); });
    std::thread second([&] { f(1); });
    first.join();
    second.join();
  }
}

TEST(Reentrancy, TwoPlannersInThreadsGiveTheResultsTheyGiveAlone) {
  const cli::Scenario sim1 = cli::load_scenario_file(kScenarios + "/paper-sim1.yaml");
  cli::Scenario other = cli::load_scenario_text(kNoisy, "noisy.yaml");
  other.problem.solver.name = "nlopt";
  const std::vector<const cli::Scenario*> scenarios{&sim1, &other};
  std::vector<flatquad::PlanResult> alone;
  for (const auto* s : scenarios) {
    alone.push_back(cli::run_planner(s->problem, s->planner));
    ASSERT_EQ(alone.back().status, flatquad::PlanStatus::kVerified) << alone.back().message;
  }
  // different problems and backends side by side, then the same problem twice
  for (const bool same : {false, true}) {
    SCOPED_TRACE(same ? "the same problem in both threads" : "Ipopt and NLopt side by side");
    std::vector<flatquad::PlanResult> together(2);
    concurrently(3, [&](int i) {
      const cli::Scenario& s = *scenarios[same ? 0 : static_cast<std::size_t>(i)];
      together[static_cast<std::size_t>(i)] = cli::run_planner(s.problem, s.planner);
    });
    for (std::size_t i = 0; i < 2; ++i) expect_same_plan(together[i], alone[same ? 0 : i]);
  }
}

TEST(Reentrancy, TwoSimulationsInThreadsGiveTheResultsTheyGiveAlone) {
  const cli::Scenario s = cli::load_scenario_text(kNoisy, "noisy.yaml", {true, true});
  const flatquad::PlanResult planned = cli::run_planner(s.problem, s.planner);
  ASSERT_EQ(planned.status, flatquad::PlanStatus::kVerified) << planned.message;
  const std::vector<flatquad::ControllerKind> kinds{flatquad::ControllerKind::kFeedback,
                                                    flatquad::ControllerKind::kRobustFeedforward};
  // 1.5 s of the 4 s plan: long enough for thousands of steps and noise draws, short enough for
  // the continuous loop (CVODE restarted at every 1 kHz noise sample) under the sanitizers.
  cli::TrackSpec sampled = s.track;
  sampled.simulation.duration = 1.5;
  cli::TrackSpec continuous = sampled;
  continuous.simulation.control_rate = 0.0;  // the controller inside CVODE's right-hand side
  for (const cli::TrackSpec* track : std::vector<const cli::TrackSpec*>{&sampled, &continuous}) {
    SCOPED_TRACE(track->simulation.control_rate > 0 ? "sampled" : "continuous");
    std::vector<flatquad::SimulationResult> alone;
    for (const auto kind : kinds) {
      alone.push_back(
          cli::run_tracking(*track, kind, s.problem.vehicle, planned.trajectory.bspline()));
      ASSERT_TRUE(alone.back().ok()) << alone.back().message;
    }
    for (const bool same : {false, true}) {
      std::vector<flatquad::SimulationResult> together(2);
      concurrently(2, [&](int i) {
        const auto kind = kinds[same ? 1 : static_cast<std::size_t>(i)];
        together[static_cast<std::size_t>(i)] =
            cli::run_tracking(*track, kind, s.problem.vehicle, planned.trajectory.bspline());
      });
      for (std::size_t i = 0; i < 2; ++i) expect_same_run(together[i], alone[same ? 1 : i]);
    }
  }
}

TEST(Reentrancy, APlannerAndASimulationSideBySide) {
  const cli::Scenario s = cli::load_scenario_text(kNoisy, "noisy.yaml", {true, true});
  const cli::Scenario sim1 = cli::load_scenario_file(kScenarios + "/paper-sim1.yaml");
  const flatquad::PlanResult planned = cli::run_planner(s.problem, s.planner);
  ASSERT_EQ(planned.status, flatquad::PlanStatus::kVerified);
  const flatquad::PlanResult plan_alone = cli::run_planner(sim1.problem, sim1.planner);
  const flatquad::SimulationResult run_alone =
      cli::run_tracking(s.track, flatquad::ControllerKind::kRobustFeedback, s.problem.vehicle,
                        planned.trajectory.bspline());
  flatquad::PlanResult plan_together;
  flatquad::SimulationResult run_together;
  concurrently(1, [&](int i) {
    if (i == 0) {
      plan_together = cli::run_planner(sim1.problem, sim1.planner);
    } else {
      run_together = cli::run_tracking(s.track, flatquad::ControllerKind::kRobustFeedback,
                                       s.problem.vehicle, planned.trajectory.bspline());
    }
  });
  expect_same_plan(plan_together, plan_alone);
  expect_same_run(run_together, run_alone);
}

}  // namespace

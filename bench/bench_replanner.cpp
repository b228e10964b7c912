// Replanning latency (docs/performance.md, "Replanning"; docs/replanning.md).
//
//   latency/<solver>   the Replanner of planning/replanner.hpp along the flight of
//                      scenarios/moving-obstacle.yaml (Simulation-1 size: one B-spline interval of
//                      order 12, 25 collocation points, one obstacle): a replan every 50 ms from
//                      the reference's jet there, the obstacle predicted at constant velocity
//                      from its true position and velocity (its curving path makes every
//                      prediction different, so every update solves: keep_valid_plan off),
//                      warm-started from the reference and the last plan's rows, with the rows
//                      the warm start violates predicted (ReplannerOptions::predict_rows).
//                      Eleven flights, the walker crossing 0.5 s earlier to 0.5 s later in steps
//                      of 0.1 s, give more than 1000 different replans (FLATQUAD_BENCH_SMOKE: the
//                      scenario's flight only). Rows screened (PlannerOptions defaults; the
//                      scenario's plan.screening); nlopt_every_row: every row at every collocation
//                      point. Each replan's solves are limited to one period (50 ms), as in
//                      flatquad-track.
//   nlopt              NLopt only: a failed replan is rejected (the target's figure)
//   nlopt_no_prediction  NLopt without ReplannerOptions::predict_rows (the baseline of the
//                      prediction, measured in the same run)
//   nlopt_fallback     NLopt, a rejected replan retried with Ipopt in the same update, as
//                      flatquad-track does with track.replan.solver nlopt
//
// Counters: the wall time of Replanner::update() (mapping the warm start, planning with its
// dense check and clearance report) over every replan: median (p50_ms), p95_ms, p99_ms, max_ms,
// the solver's share (solve_p50_ms), the replans timed, accepted and rejected. The BLAS is pinned
// to one thread, as in the CLI executables.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "flatquad/planning/replanner.hpp"
#include "flatquad/solvers/blas_threads.hpp"

namespace {

using namespace flatquad;

const Eigen::Vector3d kMid(2.5, 5.5, 1.0), kAcross(0.7283, -0.3311, 0.0),
    kAlong(0.04139, 0.09104, 0.0);

// c(t) = mid + across (u - 2.5) + along (u - 2.5)^2 with u = t - shift:
// scenarios/moving-obstacle.yaml with the crossing `shift` seconds later
Superellipsoid walker_truth(double shift) {
  Superellipsoid ob;
  ob.name = "walker";
  ob.center = kMid;
  ob.semi_axes = {0.5, 0.5, 3.0};
  ob.exponents = {2, 2, 10};
  ob.motion = ObstacleMotion::along([shift](double t) {
    ObstaclePathSample s;
    const double u = t - shift - 2.5;
    s.displacement = kAcross * u + kAlong * (u * u);
    s.velocity = kAcross + 2.0 * u * kAlong;
    s.acceleration = 2.0 * kAlong;
    return s;
  });
  return ob;
}

Superellipsoid predicted(const Superellipsoid& truth, double t) {
  Superellipsoid p = truth;
  p.center = truth.center_at(t);
  p.motion = ObstacleMotion::constant_velocity(truth.motion.offset_at(t).velocity, t);
  return p;
}

PlanningProblem flight(const std::string& solver, const Superellipsoid& truth) {
  PlanningProblem p;
  p.name = "moving-obstacle";
  p.horizon.duration = 5.0;
  p.start.position = {0, 0, 1};
  p.goal.position = {5, 11, 1};
  p.bounds.position_min = {-2, -2, 0};
  p.bounds.position_max = {10, 15, 5};
  p.obstacles = {predicted(truth, 0.0)};
  p.safety_margin = SafetyMargin{0.2, SafetyMarginKind::kDistance};
  p.solver.name = solver;
  p.solver.tolerance = 1e-8;
  p.solver.max_iterations = 500;
  return p;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
}

void latency(benchmark::State& state, const std::string& solver, bool every_row, bool fallback,
             bool predict = true) {
  set_blas_threads(1);
  const bool smoke = std::getenv("FLATQUAD_BENCH_SMOKE") != nullptr;
  const std::size_t wanted = smoke ? 1 : 1000;
  std::vector<double> wall, solve;
  int accepted = 0, rejected = 0, fallbacks = 0, solves = 0, max_rows = 0;
  for (auto _ : state) {
    wall.clear();
    solve.clear();
    accepted = rejected = fallbacks = solves = max_rows = 0;
    for (int flight_index = 0; wall.size() < wanted; ++flight_index) {
      // 0, -0.1, 0.1, -0.2, 0.2, ... -0.5, 0.5 s, then again
      const int k = flight_index % 11;
      const double shift = 0.1 * ((k + 1) / 2) * (k % 2 == 1 ? -1.0 : 1.0);
      const Superellipsoid truth = walker_truth(shift);
      ReplannerOptions o;
      o.keep_valid_plan = false;
      o.predict_rows = predict;
      // the first plan with Ipopt, the replans with `solver` (a rejected NLopt replan tries
      // Ipopt), as flatquad-track with track.replan.solver
      o.fallback_solver = fallback ? "ipopt" : "";
      // screened rows (PlannerOptions defaults) unless every_row, one replan period (50 ms) per
      // solve at most, as flatquad-track does
      o.planner = every_row ? PlannerOptions::every_row() : PlannerOptions{};
      o.customize = [solver](int index, PlanningProblem& q, PlannerOptions&) {
        if (index == 0) return;
        q.solver.name = solver;
        q.solver.max_seconds = 0.05;
      };
      Replanner r(flight("ipopt", truth), o);
      if (!r.initialize().accepted) {
        state.SkipWithError("the first plan failed");
        return;
      }
      for (int k = 1; 0.05 * k + 0.005 + o.min_horizon < 5.0; ++k) {
        const double t = 0.05 * k;
        const ReplanResult u = r.update(t + 0.005, {predicted(truth, t)});
        if (!u.attempted) continue;
        if (std::getenv("FLATQUAD_BENCH_VERBOSE") != nullptr) {
          std::printf(
              "t %.3f wall %.2f ms solve %.2f ms setup %.2f ms it %d solves %d rows %d predicted "
              "%d %s\n",
              t, 1e3 * u.wall_seconds, 1e3 * u.solve_seconds, 1e3 * u.setup_seconds, u.iterations,
              u.solves, u.rows, u.predicted_rows, u.accepted ? "ok" : u.message.c_str());
        }
        wall.push_back(u.wall_seconds);
        solve.push_back(u.solve_seconds);
        (u.accepted ? accepted : rejected) += 1;
        fallbacks += u.fallback ? 1 : 0;
        solves += u.solves;
        max_rows = std::max(max_rows, u.rows);
      }
      if (smoke) break;
    }
  }
  state.counters["p50_ms"] = 1e3 * percentile(wall, 0.50);
  state.counters["p95_ms"] = 1e3 * percentile(wall, 0.95);
  state.counters["p99_ms"] = 1e3 * percentile(wall, 0.99);
  state.counters["max_ms"] = 1e3 * percentile(wall, 1.0);
  state.counters["solve_p50_ms"] = 1e3 * percentile(solve, 0.50);
  state.counters["replans"] = static_cast<double>(wall.size());
  state.counters["accepted"] = accepted;
  state.counters["rejected"] = rejected;
  state.counters["fallbacks"] = fallbacks;
  state.counters["solves"] = solves;
  state.counters["max_rows"] = max_rows;
}

}  // namespace

BENCHMARK_CAPTURE(latency, nlopt, std::string("nlopt"), false, false)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(latency, nlopt_no_prediction, std::string("nlopt"), false, false, false)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(latency, nlopt_fallback, std::string("nlopt"), false, true)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(latency, ipopt, std::string("ipopt"), false, false)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(latency, nlopt_every_row, std::string("nlopt"), true, false)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

// Planner benchmarks (issue 6, planning part; results and commands in docs/performance.md).
//
//   sim1/<method>/<start>   the paper's Simulation 1 end to end (validation, NLP set-up, solves,
//                           dense-grid verification, refinement, clearance report): flat planner
//                           with Ipopt (`ipopt`: the default linear solver "auto", here the dense
//                           KKT solver; `ipopt_mumps`: MUMPS; `ipopt_probing`: dense, with
//                           Mehrotra's probing for the barrier parameter) and with NLopt SLSQP,
//                           and the full-collocation baseline, from the straight-line start;
//                           the flat planner also warm-started from
//                           a previous plan of the same problem (replanning), and started
//                           from the obstacle-free optimum (`obstacle_free`).
//   obstacles/N             a random forest of N trunks (1..100) crossed diagonally
//   collocation/N           Simulation 1 with N collocation points (25..400)
//   intervals/N             Simulation 1 with an N-interval spline (1..32), order 8, smoothness 5
//                           (N = 1: order 12, smoothness 11, the paper's spline)
//   intervals_dense/N,      the same with the dense KKT solver and with MUMPS, N up to 64:
//   intervals_mumps/N       where the dense KKT solver stops paying
//   (SolverOptions::ipopt_linear_solver = "auto" switches at
//                           kAutoDenseKktOrder)
//
// Every iteration must return a verified plan, or the benchmark stops with an error: a fast
// wrong answer is not a result. Counters: objective, iterations, solves, variables and
// constraints of the final NLP. Times are medians over repetitions (--benchmark_repetitions,
// default 5 here), process CPU time and wall time. At the end a table gives each median as a
// ratio to sim1/ipopt_mumps/straight measured in the same run, and the complexity fits
// (Google Benchmark's Complexity(), least squares over the N of a family).
//
// The BLAS is pinned to one thread first (solvers/blas_threads.hpp), as in the CLI executables.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flatquad/planning/planner.hpp"
#include "flatquad/solvers/blas_threads.hpp"
#include "paper_scenarios.hpp"

namespace {

using flatquad::PlannerOptions;
using flatquad::PlanningProblem;
using flatquad::PlanResult;
using flatquad::PlanStatus;

constexpr const char* kBaseline = "sim1/ipopt_mumps/straight";

// ---- scenarios ---------------------------------------------------------------------------------

PlanningProblem sim1(const std::string& method) {
  PlanningProblem p = flatquad::testing::paper_simulation_1();
  if (method == "nlopt") p.solver.name = "nlopt";
  if (method == "ipopt_mumps") p.solver.ipopt_linear_solver = "mumps";
  if (method == "ipopt_probing") p.solver.ipopt_mu_oracle = "probing";
  if (method == "full_collocation") p.method = flatquad::PlanningMethod::kFullCollocation;
  return p;
}

// A deterministic 64-bit LCG (Knuth's MMIX constants): the same forest on every platform.
class Lcg {
 public:
  explicit Lcg(std::uint64_t seed) : state_(seed) {}
  double uniform(double lo, double hi) {
    state_ = state_ * 6364136223846793005ULL + 1442695040888963407ULL;
    const double u = static_cast<double>(state_ >> 11) * (1.0 / 9007199254740992.0);
    return lo + (hi - lo) * u;
  }

 private:
  std::uint64_t state_;
};

// n vertical trunks (radius 0.2-0.35 m, exponents 2, 2, 10, 10 m tall) in a 20 m x 20 m area,
// at least 1.2 m apart (surface to surface) and 2 m clear of start and goal; the first n of one
// fixed sequence, so a larger forest contains the smaller ones. Flown at 1.5 m, min snap, 16 s,
// spline N = 10, r = 8, s = 5, 80 uniform points (the shape of scenarios/random-forest.yaml).
PlanningProblem forest(int n) {
  PlanningProblem p = flatquad::testing::paper_simulation_1();
  p.name = "forest-" + std::to_string(n);
  p.horizon.duration = 16.0;
  p.cost.derivative_order = 4;
  p.spline = flatquad::SplineSpec{10, 8, 5};
  p.collocation = flatquad::CollocationSpec{80, flatquad::NodeDistribution::kUniform};
  p.start.position = Eigen::Vector3d(0.5, 0.5, 1.5);
  p.goal.position = Eigen::Vector3d(19.5, 19.5, 1.5);
  p.bounds.position_min = Eigen::Vector3d(0.0, 0.0, 0.5);
  p.bounds.position_max = Eigen::Vector3d(20.0, 20.0, 4.0);
  p.safety_margin = flatquad::SafetyMargin{0.1, flatquad::SafetyMarginKind::kDistance};
  p.obstacles.clear();
  Lcg rng(20260101);
  int attempts = 0;
  while (static_cast<int>(p.obstacles.size()) < n && attempts < 100000) {
    ++attempts;
    const Eigen::Vector3d c(rng.uniform(0.0, 20.0), rng.uniform(0.0, 20.0), 5.0);
    const double radius = rng.uniform(0.2, 0.35);
    if ((c.head<2>() - p.start.position.head<2>()).norm() < radius + 2.0) continue;
    if ((c.head<2>() - p.goal.position.head<2>()).norm() < radius + 2.0) continue;
    bool clear = true;
    for (const flatquad::Superellipsoid& o : p.obstacles) {
      clear = clear && (c.head<2>() - o.center.head<2>()).norm() > radius + o.semi_axes[0] + 1.2;
    }
    if (!clear) continue;
    p.obstacles.push_back(flatquad::testing::make_obstacle(
        "tree " + std::to_string(p.obstacles.size() + 1), c, Eigen::Vector3d(radius, radius, 5.0),
        Eigen::Vector3d(2.0, 2.0, 10.0)));
  }
  return p;
}

PlanningProblem with_collocation(int points) {
  PlanningProblem p = flatquad::testing::paper_simulation_1();
  p.collocation.points = points;
  return p;
}

PlanningProblem with_intervals(int intervals) {
  PlanningProblem p = flatquad::testing::paper_simulation_1();
  p.spline =
      intervals == 1 ? flatquad::SplineSpec{1, 12, 11} : flatquad::SplineSpec{intervals, 8, 5};
  return p;
}

PlanningProblem with_intervals_dense(int intervals) {
  PlanningProblem p = with_intervals(intervals);
  p.solver.ipopt_linear_solver = "dense";
  return p;
}

PlanningProblem with_intervals_mumps(int intervals) {
  PlanningProblem p = with_intervals(intervals);
  p.solver.ipopt_linear_solver = "mumps";
  return p;
}

// ---- the measured call -------------------------------------------------------------------------

void report(benchmark::State& state, const PlanResult& r) {
  state.counters["objective"] = r.objective;
  state.counters["iterations"] = r.total_iterations;
  state.counters["solves"] = r.solves;
  state.counters["variables"] = r.num_variables;
  state.counters["constraints"] = r.num_constraints;
  // CPU time per solver iteration (Ipopt iterations, NLopt evaluations)
  state.counters["s_per_iteration"] =
      benchmark::Counter(r.total_iterations, benchmark::Counter::kIsIterationInvariantRate |
                                                 benchmark::Counter::kInvert);
}

bool verified_or_skip(benchmark::State& state, const PlanResult& r) {
  if (r.status == PlanStatus::kVerified) return true;
  state.SkipWithError(
      ("not verified: " + std::string(flatquad::to_string(r.status)) + ": " + r.message).c_str());
  return false;
}

void run_plan(benchmark::State& state, const PlanningProblem& problem,
              const PlannerOptions& options) {
  PlanResult last;
  for (auto _ : state) {
    last = flatquad::plan(problem, options);
    // the const overload: DoNotOptimize(T&) of Google Benchmark 1.7 with GCC can clobber a
    // double held in a register ("+m,r")
    const double objective = last.objective;
    benchmark::DoNotOptimize(objective);
    if (!verified_or_skip(state, last)) break;
  }
  report(state, last);
}

// From a previous verified plan of the same problem (replanning with an unchanged world): its
// trajectory and its rows (PlannerOptions::initial_trajectory, initial_rows).
void run_warm(benchmark::State& state, const PlanningProblem& problem,
              PlannerOptions options = {}) {
  const PlanResult cold = flatquad::plan(problem, options);
  if (!verified_or_skip(state, cold)) {
    for (auto _ : state) {
    }
    return;
  }
  options.initial_trajectory = cold.trajectory.bspline();
  options.initial_rows = cold.row_sites;
  run_plan(state, problem, options);
}

// ---- ratios to the baseline, in the same run ---------------------------------------------------

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      // the median of the repetitions, or the only run (one repetition, e.g. the smoke run)
      const bool median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
      const bool single = run.run_type == Run::RT_Iteration && run.repetitions <= 1;
      if ((median || single) && !run.error_occurred) {
        std::string name = run.run_name.function_name;
        if (!run.run_name.args.empty()) name += "/" + run.run_name.args;
        medians_[name] = {run.GetAdjustedCPUTime(), run.GetAdjustedRealTime()};
        order_.push_back(name);
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const auto base = medians_.find(kBaseline);
    std::printf("\nMedians (ms) and ratios to %s in this run:\n", kBaseline);
    std::printf("%-36s %10s %10s %8s\n", "benchmark", "cpu ms", "wall ms", "ratio");
    for (const std::string& name : order_) {
      const auto [cpu, wall] = medians_[name];
      const double ratio = base != medians_.end() ? cpu / base->second.first : std::nan("");
      std::printf("%-36s %10.3f %10.3f %8.3f\n", name.c_str(), cpu, wall, ratio);
    }
  }

 private:
  std::map<std::string, std::pair<double, double>> medians_;
  std::vector<std::string> order_;
};

void configure(benchmark::internal::Benchmark* b, int repetitions) {
  b->Unit(benchmark::kMillisecond)
      ->MeasureProcessCPUTime()
      ->Repetitions(repetitions)
      ->ReportAggregatesOnly(true);
}

}  // namespace

int main(int argc, char** argv) {
  flatquad::set_blas_threads(1);
  // CTest's smoke run (bench/CMakeLists.txt): one repetition, the small sizes only
  const bool smoke = std::getenv("FLATQUAD_BENCH_SMOKE") != nullptr;
  const int repetitions = smoke ? 1 : 5;
  const int scaled_repetitions = smoke ? 1 : 3;

  for (const std::string method :
       {"ipopt", "ipopt_mumps", "ipopt_probing", "nlopt", "full_collocation"}) {
    configure(benchmark::RegisterBenchmark(
                  ("sim1/" + method + "/straight").c_str(),
                  [method](benchmark::State& s) { run_plan(s, sim1(method), PlannerOptions{}); }),
              repetitions);
  }
  for (const std::string method : {"ipopt", "ipopt_mumps", "ipopt_probing", "nlopt"}) {
    configure(
        benchmark::RegisterBenchmark(("sim1/" + method + "/warm").c_str(),
                                     [method](benchmark::State& s) { run_warm(s, sim1(method)); }),
        repetitions);
  }
  for (const std::string method : {"ipopt", "ipopt_mumps", "nlopt"}) {
    // from the obstacle-free optimum instead of the straight line (initial_guess.kind)
    configure(benchmark::RegisterBenchmark(("sim1/" + method + "/obstacle_free").c_str(),
                                           [method](benchmark::State& s) {
                                             PlanningProblem p = sim1(method);
                                             p.initial_guess.kind =
                                                 flatquad::InitialGuessKind::kObstacleFree;
                                             run_plan(s, p, PlannerOptions{});
                                           }),
              repetitions);
  }
  {
    // without the exact clearance report (the dense-grid verification is unchanged)
    PlannerOptions fast;
    fast.report_clearance = false;
    configure(benchmark::RegisterBenchmark(
                  "sim1/nlopt/straight_no_clearance",
                  [fast](benchmark::State& s) { run_plan(s, sim1("nlopt"), fast); }),
              repetitions);
    configure(benchmark::RegisterBenchmark(
                  "sim1/nlopt/warm_no_clearance",
                  [fast](benchmark::State& s) { run_warm(s, sim1("nlopt"), fast); }),
              repetitions);
  }

  auto scaled = [&](const char* name, PlanningProblem (*make)(int), std::vector<int> ns) {
    benchmark::internal::Benchmark* b =
        benchmark::RegisterBenchmark(name, [make](benchmark::State& s) {
          const int n = static_cast<int>(s.range(0));
          run_plan(s, make(n), PlannerOptions{});
          s.SetComplexityN(n);
        });
    for (int n : ns) {
      if (!smoke || n <= 50) b->Arg(n);
    }
    configure(b, scaled_repetitions);
    b->Complexity(benchmark::oAuto);
  };
  scaled("obstacles", forest, {1, 2, 5, 10, 20, 50, 100});
  scaled("collocation", with_collocation, {25, 50, 100, 200, 400});
  scaled("intervals", with_intervals, {1, 2, 4, 8, 16, 32});
  scaled("intervals_dense", with_intervals_dense, {8, 16, 32, 64});
  scaled("intervals_mumps", with_intervals_mumps, {8, 16, 32, 64});

  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}

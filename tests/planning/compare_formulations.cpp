// compare_formulations: the side-by-side numbers of docs/full-collocation.md ("Measured").
// Not a test (no timing in tests): a small program that solves the paper's Simulation 1 with the
// flat formulation and the full-collocation baseline, repeatedly, and prints sizes, objectives
// (each trajectory's jerk integral evaluated the same way) and median times.
//
//   compare_formulations [repetitions=21]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "comparison_helpers.hpp"
#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/planning/flat/flat_planning_nlp.hpp"
#include "flatquad/planning/full_collocation/full_collocation_nlp.hpp"
#include "flatquad/planning/initial_guess.hpp"
#include "flatquad/planning/planner.hpp"
#include "flatquad/solvers/ipopt_solver.hpp"
#include "flatquad/solvers/nlopt_solver.hpp"
#include "flatquad/spline/collocation.hpp"
#include "paper_scenarios.hpp"

using namespace flatquad;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Timed {
  double median_ms = 0.0;
  nlp::SolveResult last;
};

// Builds the NLP and solves it, `repetitions` times; the median of the whole (set-up + solve).
template <class Make>
Timed time_solve(int repetitions, const Make& make, const nlp::SolverOptions& options) {
  Timed out;
  std::vector<double> ms;
  for (int i = 0; i < repetitions; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    auto nlp = make();
    out.last =
        options.name == "nlopt" ? solve_with_nlopt(*nlp, options) : solve_with_ipopt(*nlp, options);
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  out.median_ms = median(ms);
  return out;
}

Timed time_plan(int repetitions, const PlanningProblem& problem, PlanResult* last) {
  Timed out;
  std::vector<double> ms;
  for (int i = 0; i < repetitions; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    *last = plan(problem);
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  out.median_ms = median(ms);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 21;
  const PlanningProblem problem = testing::paper_simulation_1();
  nlp::SolverOptions ipopt;
  ipopt.name = "ipopt";
  nlp::SolverOptions nlopt;
  nlopt.name = "nlopt";
  nlopt.nlopt_algorithm = "slsqp";
  nlopt.tolerance = 1e-10;
  nlopt.max_iterations = 5000;

  // The paper's formulations literally: every constraint at the 25 CGL points, straight-line start.
  const Eigen::VectorXd tau = collocation_points(25, problem.collocation.nodes);
  const std::vector<double> taus(tau.data(), tau.data() + tau.size());
  auto make_flat = [&] {
    auto nlp =
        std::make_unique<FlatPlanningNlp>(problem, all_sites(constraint_families(problem), taus));
    nlp->set_initial_point(nlp->pack(
        fit_control_points(problem, nlp->knots(), straight_line_path(problem), 5.0), 5.0));
    return nlp;
  };
  auto make_full = [&] {
    auto nlp = std::make_unique<FullCollocationNlp>(problem);
    const KnotVector knots = KnotVector::clamped_uniform(1, 12, 11);
    const FlatTrajectory guess(
        knots, fit_control_points(problem, knots, straight_line_path(problem), 5.0), 0.0, 5.0);
    nlp->set_start_point(nlp->point_from_jet([&](double t) { return guess.jet<4>(t); }, 5.0));
    return nlp;
  };
  auto flat_nlp = make_flat();
  auto full_nlp = make_full();
  std::printf("paper Simulation 1, every constraint at the 25 CGL points, straight-line start\n");
  std::printf("%-30s %10s %12s %10s %10s %12s %12s\n", "formulation/backend", "variables",
              "constraints", "jac nnz", "hess nnz", "objective", "median [ms]");
  const Timed flat_ipopt = time_solve(repetitions, make_flat, ipopt);
  const Timed flat_nlopt = time_solve(repetitions, make_flat, nlopt);
  const Timed full_ipopt = time_solve(repetitions, make_full, ipopt);
  auto row = [](const char* name, const nlp::Problem& p, const Timed& t) {
    std::printf("%-30s %10d %12d %10d %10d %12.6f %12.2f   %s, %d iterations\n", name,
                p.num_variables(), p.num_constraints(), p.jacobian_sparsity().nonzeros(),
                p.hessian_sparsity().nonzeros(), t.last.objective, t.median_ms,
                nlp::to_string(t.last.status), t.last.iterations);
  };
  row("flat / Ipopt", *flat_nlp, flat_ipopt);
  row("flat / NLopt SLSQP", *flat_nlp, flat_nlopt);
  row("full collocation / Ipopt", *full_nlp, full_ipopt);
  const FlatTrajectory flat_traj = flat_nlp->trajectory(flat_ipopt.last.x);
  const FullCollocationTrajectory full_traj = full_nlp->trajectory(full_ipopt.last.x);
  std::printf("jerk integral (Gauss-Legendre 200): flat %.6f, full collocation %.6f\n",
              testing::derivative_cost([&](double t) { return flat_traj.jet<4>(t); }, 0.0, 5.0),
              testing::derivative_cost([&](double t) { return full_traj.jet(t); }, 0.0, 5.0));
  std::printf(
      "|NLopt - Ipopt| / Ipopt on the flat problem: %.3g\n",
      std::abs(flat_nlopt.last.objective - flat_ipopt.last.objective) / flat_ipopt.last.objective);
  // The same from the planner's first detour start (the straight line runs through block 1,
  // and from it SLSQP and Ipopt end in different local minima of the same route).
  const auto detour = detour_waypoint_sets(problem, 1);
  if (!detour.empty()) {
    auto make_flat_detour = [&] {
      auto nlp = make_flat();
      nlp->set_initial_point(nlp->pack(
          fit_control_points(problem, nlp->knots(), polyline_path(problem, detour[0]), 5.0), 5.0));
      return nlp;
    };
    const Timed a = time_solve(repetitions, make_flat_detour, ipopt);
    const Timed b = time_solve(repetitions, make_flat_detour, nlopt);
    row("flat / Ipopt (detour start)", *flat_nlp, a);
    row("flat / NLopt (detour start)", *flat_nlp, b);
    std::printf("|NLopt - Ipopt| / Ipopt from the detour start: %.3g\n",
                std::abs(b.last.objective - a.last.objective) / a.last.objective);
  }

  // End to end with verification and refinement (the planners).
  std::printf("\nverified plans (dense grid, refinement), end to end\n");
  PlanResult flat_plan, full_plan;
  const Timed flat_planned = time_plan(repetitions, problem, &flat_plan);
  PlanningProblem nlopt_problem = problem;
  nlopt_problem.solver = nlopt;
  PlanResult nlopt_plan;
  const Timed nlopt_planned = time_plan(repetitions, nlopt_problem, &nlopt_plan);
  PlanningProblem full_problem = problem;
  full_problem.method = PlanningMethod::kFullCollocation;
  std::vector<double> ms;
  const int full_repetitions = std::max(1, repetitions / 4);
  for (int i = 0; i < full_repetitions; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    full_plan = plan_full_collocation(full_problem);
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  auto plan_row = [](const char* name, const PlanResult& r, double median_ms) {
    std::printf(
        "%-30s %-10s vars %4d rows %4d solves %2d objective %.6f jerk %.6f  %10.2f ms\n", name,
        to_string(r.status), r.num_variables, r.num_constraints, r.solves, r.objective,
        r.has_trajectory() ? testing::derivative_cost(testing::sampler(r.trajectory), 0.0, 5.0)
                           : -1.0,
        median_ms);
  };
  plan_row("flat / Ipopt", flat_plan, flat_planned.median_ms);
  plan_row("flat / NLopt SLSQP", nlopt_plan, nlopt_planned.median_ms);
  plan_row("full collocation / Ipopt", full_plan, median(ms));
  for (const auto& spec : std::vector<SplineSpec>{{1, 16, 15}, {8, 8, 6}, {12, 8, 7}}) {
    PlanningProblem rich = problem;
    rich.spline = spec;
    PlanResult r;
    const Timed t = time_plan(std::max(1, repetitions / 4), rich, &r);
    const std::string name = "flat N=" + std::to_string(spec.intervals) +
                             " r=" + std::to_string(spec.order) +
                             " s=" + std::to_string(spec.smoothness);
    plan_row(name.c_str(), r, t.median_ms);
  }
  return 0;
}

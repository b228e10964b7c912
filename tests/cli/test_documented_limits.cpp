// docs/scenario.md states the defaults and limits of the planning keys; the library defines them
// (planning/planning_problem.hpp, planning/limits.hpp, nlp/problem.hpp, planning/
// planner_options.hpp) and the loader reads them from there. This test builds the text each
// table row must contain from the library's values and finds it in the page, so a default or a
// limit changed in the library without the page (or the other way round) fails here.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "flatquad/nlp/problem.hpp"
#include "flatquad/planning/limits.hpp"
#include "flatquad/planning/planner_options.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "scenario.hpp"

namespace {

using namespace flatquad;
namespace lim = flatquad::limits;

std::string page() {
  std::ifstream in(std::string(FLATQUAD_SOURCE_DIR) + "/docs/scenario.md");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The table row of `key` in the section whose heading line is `heading`.
std::string row(const std::string& heading, const std::string& key) {
  static const std::string text = page();
  const std::size_t h = text.find("\n" + heading + "\n");
  if (h == std::string::npos) return "(no section " + heading + ")";
  const std::size_t r = text.find("\n| `" + key + "`", h);
  if (r == std::string::npos) return "(no row " + key + ")";
  return text.substr(r + 1, text.find('\n', r + 1) - r - 1);
}

// Numbers as the page writes them: 1e-8, 1e5, 0.5, 60, 9.81.
std::string number(double v) {
  char buffer[32];
  if (v != 0.0 && std::abs(v) >= 1e5 && std::pow(10.0, std::round(std::log10(v))) == v) {
    std::snprintf(buffer, sizeof buffer, "1e%d", static_cast<int>(std::round(std::log10(v))));
  } else if (v != 0.0 && std::abs(v) < 1e-3) {
    std::snprintf(buffer, sizeof buffer, "%.0e", v);
    std::string s = buffer;
    const std::size_t e = s.find("e-0");
    if (e != std::string::npos) s.erase(e + 2, 1);
    return s;
  } else {
    std::snprintf(buffer, sizeof buffer, "%g", v);
  }
  return buffer;
}
std::string range(const lim::IntegerRange& r) {
  return "[" + number(static_cast<double>(r.min)) + ", " + number(static_cast<double>(r.max)) + "]";
}

void expect_in(const std::string& heading, const std::string& key, const std::string& text) {
  const std::string line = row(heading, key);
  EXPECT_NE(line.find(text), std::string::npos)
      << "docs/scenario.md, " << heading << ", row `" << key << "`: expected to contain '" << text
      << "' (the library's value), got: " << line;
}

TEST(DocumentedLimits, PlanKeys) {
  const PlanningProblem p;
  const std::string plan = "## `plan`";
  expect_in(plan, "horizon", "<= " + number(lim::kMaxHorizon));
  expect_in(plan, "horizon", "clamp(" + number(p.horizon.duration) + ", min, max)");
  const Eigen::Vector3d w = p.cost.effort_weights;
  expect_in(plan, "effort_weights",
            "[" + number(w[0]) + ", " + number(w[1]) + ", " + number(w[2]) + "]");
  expect_in(plan, "effort_quadrature_points",
            "| " + std::to_string(p.cost.effort_quadrature_points));
  expect_in(plan, "effort_quadrature_points", range(lim::kEffortQuadraturePoints));
  expect_in(plan, "spline",
            "`{" + std::to_string(p.spline.intervals) + ", " + std::to_string(p.spline.order) +
                ", " + std::to_string(p.spline.smoothness) + "}`");
  expect_in(plan, "spline", "N in " + range(lim::kSplineIntervals));
  expect_in(plan, "spline", "in " + range(lim::kSplineOrder));
  expect_in(plan, "spline",
            "smoothness s in [" + std::to_string(lim::kMinSplineSmoothness) + ", r - 1]");
  expect_in(plan, "spline", range(lim::kControlPoints));
  expect_in(plan, "collocation",
            "`{" + std::to_string(p.collocation.points) + ", chebyshev_gauss_lobatto}`");
  expect_in(plan, "collocation",
            "[max(3, N + 1), " + number(static_cast<double>(lim::kMaxCollocationPoints)) + "]");
  expect_in(plan, "obstacles", "at most " + std::to_string(lim::kMaxObstacles));
  expect_in(plan, "method", std::string("`") + to_string(p.method) + "`");
  // a scenario plans every row unless it asks for screening (PlannerOptions::every_row())
  const PlannerOptions every = cli::Scenario().planner;
  EXPECT_FALSE(std::isfinite(every.obstacle_screening_distance));
  EXPECT_FALSE(every.screen_lift);
  expect_in(plan, "screening", "| none |");

  expect_in("### `bounds`", "min_lift_acceleration",
            "| " + number(p.bounds.min_lift_acceleration) + " |");
  expect_in(
      "### `obstacles`", "exponents",
      "[" + number(lim::kMinObstacleExponent) + ", " + number(lim::kMaxObstacleExponent) + "]");
  const Superellipsoid ob;
  expect_in("### `obstacles`", "exponents",
            "| [" + number(ob.exponents[0]) + ", " + number(ob.exponents[1]) + ", " +
                number(ob.exponents[2]) + "] |");
  const std::string guess = "### `initial_guess`";
  expect_in(guess, "waypoints", "1 to " + std::to_string(lim::kMaxWaypoints));
  expect_in(guess, "multi_start", "| " + std::to_string(p.initial_guess.multi_start) + " |");
  expect_in(guess, "multi_start", range(lim::kMultiStart));
  expect_in(guess, "seed", "| " + std::to_string(p.initial_guess.seed) + " |");
  const PlannerOptions o;
  expect_in(guess, "abandon_margin", "| " + number(o.abandon_start_margin) + " |");
  expect_in("### `verify`", "warm_start_multipliers",
            std::string("| ") + (o.warm_start_multipliers ? "true" : "false") + " |");
  expect_in("### `verify`", "obstacle_window", "| " + number(o.obstacle_refinement_window) + " |");
}

TEST(DocumentedLimits, SolverAndVerifyKeys) {
  const nlp::SolverOptions s;
  const std::string solver = "### `solver`";
  expect_in(solver, "name", "`" + s.name + "`");
  for (const char* name : nlp::kSolverNames)
    expect_in(solver, "name", std::string("`") + name + "`");
  expect_in(solver, "tolerance", "| " + number(s.tolerance) + " |");
  expect_in(solver, "constraint_tolerance", "| " + number(s.constraint_tolerance) + " |");
  expect_in(solver, "max_iterations", "integer in " + range(lim::kSolverIterations));
  expect_in(solver, "max_iterations", "| " + std::to_string(s.max_iterations) + " |");
  expect_in(solver, "max_seconds", "| " + number(s.max_seconds) + " |");
  expect_in(solver, "print_level", "integer in " + range(lim::kPrintLevel));
  expect_in(solver, "print_level", "| " + std::to_string(s.print_level) + " |");
  expect_in(solver, "nlopt_algorithm", "| `" + s.nlopt_algorithm + "` |");
  for (const char* a : nlp::kNloptAlgorithms) {
    expect_in(solver, "nlopt_algorithm", std::string("`") + a + "`");
  }
  expect_in(solver, "mu_strategy", "| `" + s.ipopt_mu_strategy + "` |");
  for (const char* m : nlp::kIpoptMuStrategies)
    expect_in(solver, "mu_strategy", std::string("`") + m + "`");
  expect_in(solver, "mu_oracle", "| `" + s.ipopt_mu_oracle + "` |");
  for (const char* m : nlp::kIpoptMuOracles)
    expect_in(solver, "mu_oracle", std::string("`") + m + "`");
  expect_in(solver, "linear_solver", "| `" + s.ipopt_linear_solver + "` |");
  for (const char* l : nlp::kIpoptLinearSolvers) {
    expect_in(solver, "linear_solver", std::string("`") + l + "`");
  }

  const VerifySpec v;
  const std::string verify = "### `verify`";
  expect_in(verify, "points_per_interval", "integer in " + range(lim::kPointsPerInterval));
  expect_in(verify, "points_per_interval", "| " + std::to_string(v.points_per_interval) + " |");
  expect_in(verify, "refine", std::string("| ") + (v.refine ? "true" : "false") + " |");
  expect_in(verify, "max_refinements", "integer in " + range(lim::kMaxRefinements));
  expect_in(verify, "max_refinements", "| " + std::to_string(v.max_refinements) + " |");
  expect_in(verify, "tolerance", "| " + number(v.tolerance) + " |");
  expect_in(verify, "on_violation",
            std::string("| `") + (v.on_violation == OnViolation::kFail ? "fail" : "warn") + "` |");
}

TEST(DocumentedLimits, TheNumberFormatIsThePages) {
  EXPECT_EQ(number(1e-8), "1e-8");
  EXPECT_EQ(number(1e6), "1e6");
  EXPECT_EQ(number(1e5), "1e5");
  EXPECT_EQ(number(0.5), "0.5");
  EXPECT_EQ(number(60.0), "60");
  EXPECT_EQ(number(4000.0), "4000");
  EXPECT_EQ(row("### `verify`", "nope"), "(no row nope)");  // a missing row is reported, not passed
}

}  // namespace

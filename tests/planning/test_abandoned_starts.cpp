// Multi-start without waste (PlannerOptions::abandon_start_margin): a start that ends a solve
// unverified above the best verified plan is not refined further, and the plan is the one
// refining every start returns. Speed itself is measured by bench/plan_levers.py only.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "flatquad/planning/planner.hpp"
#include "paper_scenarios.hpp"

namespace {

using namespace flatquad;
namespace fqt = flatquad::testing;

// bench/scenarios/five-columns.yaml: six intervals, minimum snap, five columns across the line.
PlanningProblem five_columns() {
  PlanningProblem p = fqt::paper_simulation_1();
  p.name = "five-columns";
  p.horizon.duration = 10.0;
  p.cost.derivative_order = 4;
  p.spline = SplineSpec{6, 8, 5};
  p.collocation = CollocationSpec{60, NodeDistribution::kUniform};
  p.start.position = Eigen::Vector3d(0.5, 3.0, 1.5);
  p.goal.position = Eigen::Vector3d(13.5, 3.2, 1.5);
  p.bounds.position_min = Eigen::Vector3d(0.0, 0.0, 0.5);
  p.bounds.position_max = Eigen::Vector3d(14.0, 6.0, 4.0);
  const double deg = std::acos(-1.0) / 180.0;
  p.bounds.pitch = Interval{-35 * deg, 35 * deg};
  p.bounds.roll = Interval{-35 * deg, 35 * deg};
  p.bounds.thrust = Interval{0.5, 10.0};
  const Eigen::Vector3d e(2.0, 2.0, 10.0);
  p.obstacles = {
      fqt::make_obstacle("column 1", {2.5, 3.1, 5}, {0.4, 0.4, 5}, e),
      fqt::make_obstacle("column 2", {5.0, 2.8, 5}, {0.5, 0.5, 5}, e),
      fqt::make_obstacle("column 3", {7.2, 3.3, 5}, {0.45, 0.45, 5}, e),
      fqt::make_obstacle("column 4", {9.4, 2.9, 5}, {0.5, 0.5, 5}, e),
      fqt::make_obstacle("column 5", {11.6, 3.2, 5}, {0.4, 0.4, 5}, e),
  };
  p.safety_margin = SafetyMargin{0.2, SafetyMarginKind::kDistance};
  p.initial_guess.multi_start = 4;
  p.solver.max_iterations = 1000;
  return p;
}

TEST(AbandonedStarts, KeepTheBestVerifiedPlanInFewerSolves) {
  const PlanningProblem p = five_columns();
  PlannerOptions every;  // screening at its defaults, as the scenario's 1 m
  every.abandon_start_margin = nlp::kInfinity;
  const PlanResult all = plan(p, every);
  PlannerOptions o;
  ASSERT_EQ(o.abandon_start_margin, 0.01);  // the default
  const PlanResult some = plan(p, o);
  ASSERT_EQ(all.status, PlanStatus::kVerified) << all.message;
  ASSERT_EQ(some.status, PlanStatus::kVerified) << some.message;
  EXPECT_EQ(all.starts_abandoned, 0);
  ASSERT_GT(some.starts_abandoned, 0) << some.message;
  EXPECT_NEAR(some.objective, all.objective, 1e-9 * all.objective);
  EXPECT_LT(some.solves, all.solves);
  EXPECT_LT(some.total_iterations, all.total_iterations);
  EXPECT_NE(some.message.find(std::to_string(some.starts_abandoned) + " abandoned"),
            std::string::npos)
      << some.message;
  PlannerOptions bad;
  bad.abandon_start_margin = -1.0;
  EXPECT_THROW(validate_planner_options(bad), Error);
}

}  // namespace

// Tests for planning by doing less (issue 15): the obstacle-free first guess, warm-started
// refinement re-solves. What they make faster must still compute the same thing; speed itself is
// measured by bench/bench_planner.cpp only.
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "flatquad/planning/flat/flat_method.hpp"
#include "flatquad/planning/flat/flat_planning_nlp.hpp"
#include "flatquad/planning/initial_guess.hpp"
#include "flatquad/planning/planner.hpp"
#include "flatquad/solvers/solve.hpp"
#include "paper_scenarios.hpp"

namespace {

using namespace flatquad;
namespace fqt = flatquad::testing;

// Problems with different costs and boundary conditions: the paper's Simulation 1 (minimum jerk,
// rest to rest, level), minimum snap and minimum acceleration from a moving start, a
// 4-interval spline and a 10-interval one over 16 s.
std::vector<PlanningProblem> guess_problems() {
  std::vector<PlanningProblem> out;
  out.push_back(fqt::paper_simulation_1());
  PlanningProblem snap = fqt::paper_simulation_1();
  snap.cost.derivative_order = 4;
  snap.start.velocity = Eigen::Vector3d(1.0, -0.5, 0.3);
  out.push_back(snap);
  PlanningProblem acc = fqt::paper_simulation_1();
  acc.cost.derivative_order = 2;
  acc.goal.velocity = Eigen::Vector3d(0.0, 1.0, 0.0);
  out.push_back(acc);
  PlanningProblem intervals = fqt::paper_simulation_1();
  intervals.spline = {4, 8, 5};
  out.push_back(intervals);
  // many intervals, snap, a long horizon: Q and the boundary rows far apart in scale
  PlanningProblem forest = fqt::paper_simulation_1();
  forest.spline = {10, 8, 5};
  forest.cost.derivative_order = 4;
  forest.horizon.duration = 16.0;
  out.push_back(forest);
  return out;
}

// The obstacle-free guess meets the boundary conditions exactly, and it is the minimizer of the
// cost under them: checked on the NLP, whose cost is built another way (the boundary conditions
// eliminated into free variables y, the quadratic form G^T Q G): its gradient in y vanishes
// there, and random steps in y (every one keeps the boundary conditions) only raise the cost.
TEST(ObstacleFreeGuess, MeetsTheBoundaryConditionsAndMinimizesTheCost) {
  for (const PlanningProblem& p : guess_problems()) {
    const KnotVector kv =
        KnotVector::clamped_uniform(p.spline.intervals, p.spline.order, p.spline.smoothness);
    const double T = p.horizon.duration;
    const std::array<Eigen::VectorXd, 3> alpha =
        obstacle_free_control_points(p, kv, T, p.cost.derivative_order);
    const FlatTrajectory guess(kv, alpha, p.t0, p.t0 + T);
    // boundary conditions: position, velocity, acceleration and jerk at both ends
    const FlatJet a = guess.jet<4>(p.t0), b = guess.jet<4>(p.t0 + T);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(a(i, 0), p.start.position[i], 1e-9);
      EXPECT_NEAR(b(i, 0), p.goal.position[i], 1e-9);
      EXPECT_NEAR(a(i, 1), p.start.velocity[i], 1e-9);
      EXPECT_NEAR(b(i, 1), p.goal.velocity[i], 1e-9);
    }
    // level and at rest in rate at both ends: zero horizontal acceleration and jerk
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(a(i, 2), 0.0, 1e-8);
      EXPECT_NEAR(b(i, 2), 0.0, 1e-8);
      EXPECT_NEAR(a(i, 3), 0.0, 1e-7);
      EXPECT_NEAR(b(i, 3), 0.0, 1e-7);
    }
    FlatPlanningNlp nlp(p, {});
    ASSERT_TRUE(nlp.boundary_conditions_eliminated());
    const Eigen::VectorXd x = nlp.pack(alpha, T);
    // the eliminated control points the NLP computes from y are the guess's own
    const std::array<Eigen::VectorXd, 3> back = nlp.control_points(x);
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT((back[i] - alpha[i]).lpNorm<Eigen::Infinity>(), 1e-8);
    }
    const int n = nlp.num_variables();
    Eigen::VectorXd grad(n);
    double f = 0.0;
    ASSERT_TRUE(nlp.objective(x.data(), true, &f));
    ASSERT_TRUE(nlp.gradient(x.data(), false, grad.data()));
    // the straight-line fit as the scale of a gradient that is not zero
    const Eigen::VectorXd x_line = nlp.pack(fit_control_points(p, kv, straight_line_path(p), T), T);
    Eigen::VectorXd grad_line(n);
    ASSERT_TRUE(nlp.gradient(x_line.data(), true, grad_line.data()));
    EXPECT_LT(grad.norm(), 1e-7 * std::max(1.0, grad_line.norm()))
        << "order " << p.cost.derivative_order;
    std::mt19937 rng(3);
    std::normal_distribution<double> u(0.0, 0.05);
    for (int trial = 0; trial < 20; ++trial) {
      Eigen::VectorXd y = x;
      for (int j = 0; j < n; ++j) y[j] += u(rng);
      double fy = 0.0;
      ASSERT_TRUE(nlp.objective(y.data(), true, &fy));
      EXPECT_GT(fy, f);
    }
  }
}

// The obstacle-free guess is a public initial guess: plan() starts from it and verifies the plan.
TEST(ObstacleFreeGuess, PlansThePaperScenario) {
  PlanningProblem p = fqt::paper_simulation_1();
  p.initial_guess.kind = InitialGuessKind::kObstacleFree;
  const PlanResult r = plan(p);
  ASSERT_EQ(r.status, PlanStatus::kVerified) << r.message;
  EXPECT_NE(r.message.find("verified"), std::string::npos);
}

// Rows predicted before the first solve: the first NLP of a start imposes a row at every
// violation peak of its guess and at every violated grid point of an obstacle (stride 1), i.e.
// a superset of what the dense check of the guess flags there; without the option it does not.
TEST(PredictedRows, FirstNlpImposesTheRowsTheGuessViolates) {
  PlanningProblem p = fqt::paper_simulation_1();
  PlannerOptions o = PlannerOptions::every_row();
  o.predict_rows = true;
  const detail::FlatMethod method(p, o);
  const std::vector<detail::PlanStart> starts = detail::plan_starts(method, p, o);
  ASSERT_FALSE(starts.empty());
  const std::unique_ptr<FlatPlanningNlp> nlp = method.first_nlp(starts[0]);
  Eigen::VectorXd x0(nlp->num_variables());
  nlp->initial_point(x0.data());
  const std::vector<ConstraintFamily> families = constraint_families(p);
  // the check of the guess, evaluated here on its own
  const DenseCheck check =
      check_dense_grid(p, families, nlp->trajectory(x0), method.grid(), p.verify.tolerance, false);
  ASSERT_FALSE(check.report.passed);  // the straight line crosses block 1
  const std::vector<ConstraintSite>& sites = nlp->sites();
  const auto has = [&sites](int f, double tau) {
    return std::find(sites.begin(), sites.end(), ConstraintSite{f, tau}) != sites.end();
  };
  int flagged = 0;
  for (std::size_t f = 0; f < families.size(); ++f) {
    for (double tau : check.violation_peaks[f]) {
      EXPECT_TRUE(has(static_cast<int>(f), tau)) << "peak of family " << f << " at " << tau;
      ++flagged;
    }
    if (families[f].kind != ConstraintFamilyKind::kObstacle) continue;
    for (double tau : check.violated[f]) {
      EXPECT_TRUE(has(static_cast<int>(f), tau)) << "obstacle family " << f << " at " << tau;
      ++flagged;
    }
  }
  EXPECT_GT(flagged, 0);
  // without prediction the first NLP has only the collocation rows
  const PlannerOptions plain_options = PlannerOptions::every_row();
  const detail::FlatMethod plain(p, plain_options);
  const std::unique_ptr<FlatPlanningNlp> first = plain.first_nlp(starts[0]);
  EXPECT_LT(first->num_constraints() + flagged / 2, nlp->num_constraints());
  // and the plan is verified either way
  const PlanResult r = plan(p, o);
  EXPECT_EQ(r.status, PlanStatus::kVerified) << r.message;
}

// The primal-dual warm start of the adapter: a re-solve of the same NLP from its own optimum,
// multipliers included, ends at the same optimum in fewer iterations than the cold solve.
TEST(WarmStart, PrimalDualReSolveOfTheSameNlpIsShort) {
  PlanningProblem p = fqt::paper_simulation_1();
  const PlannerOptions o = PlannerOptions::every_row();
  const detail::FlatMethod method(p, o);
  const std::vector<detail::PlanStart> starts = detail::plan_starts(method, p, o);
  std::unique_ptr<FlatPlanningNlp> nlp = method.first_nlp(starts[0]);
  const nlp::SolveResult cold = solve(*nlp, p.solver);
  ASSERT_TRUE(nlp::succeeded(cold.status)) << cold.message;
  const nlp::WarmStart warm = detail::warm_start(method, *nlp, cold, *nlp);
  ASSERT_EQ(warm.constraint_multipliers.size(), nlp->num_constraints());
  const nlp::SolveResult again = solve(*nlp, p.solver, &warm);
  ASSERT_TRUE(nlp::succeeded(again.status)) << again.message;
  EXPECT_NEAR(again.objective, cold.objective, 1e-7 * cold.objective);
  EXPECT_LT(again.iterations, cold.iterations);
}

}  // namespace

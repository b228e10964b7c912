// The flat planning NLP without a solver: quadrature, fast jets and distances, boundary
// conditions and their elimination, exact derivatives against finite differences, the cost as a
// quadratic form against brute-force integration, caching and allocation-free callbacks.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "derivative_check.hpp"
#include "flat_nlp_fixture.hpp"
#include "flatquad/flatness/flatness_map.hpp"
#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/planning/detail/gauss_legendre.hpp"
#include "flatquad/planning/flat/flat_planning_nlp.hpp"
#include "flatquad/planning/initial_guess.hpp"
#include "flatquad/planning/verification.hpp"
#include "paper_scenarios.hpp"
#include "planning_test_helpers.hpp"

namespace {

using namespace flatquad;
namespace fqt = flatquad::testing;

using fqt::cgl;

// An NLP of `p` with every family at every collocation point, at the straight-line guess.
using Built = fqt::BuiltFlatNlp;
Built build(const PlanningProblem& p, const FlatNlpOptions& options = {}) {
  return fqt::build_flat_nlp(p, options);
}

State boundary_as_state(const BoundaryState& s) {
  State X;
  X << s.position[0], s.velocity[0], s.position[1], s.velocity[1], s.position[2], s.velocity[2],
      s.pitch, s.pitch_rate, s.roll, s.roll_rate;
  return X;
}

TEST(GaussLegendre, IntegratesPolynomialsUpToDegree2nMinus1Exactly) {
  for (int n = 1; n <= 20; ++n) {
    const QuadratureRule q = gauss_legendre(n);
    for (int k = 0; k <= 2 * n - 1; ++k) {
      double s = 0.0;
      for (int i = 0; i < n; ++i)
        s += q.weights[static_cast<std::size_t>(i)] *
             std::pow(q.nodes[static_cast<std::size_t>(i)], k);
      const double exact = (k % 2 == 1) ? 0.0 : 2.0 / (k + 1);
      EXPECT_NEAR(s, exact, 1e-14) << "n = " << n << ", k = " << k;
    }
  }
}

TEST(BoundaryConditions, FittedGuessRealizesTheBoundaryStatesExactly) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const PlanningProblem p = fqt::random_planning_problem(seed);
    const KnotVector kv =
        KnotVector::clamped_uniform(p.spline.intervals, p.spline.order, p.spline.smoothness);
    const auto alpha = fit_control_points(p, kv, straight_line_path(p), p.horizon.duration);
    const FlatTrajectory traj(kv, alpha, p.t0, p.t0 + p.horizon.duration);
    const FlatnessMap map(p.vehicle);
    const auto start = map(traj.jet<4>(traj.t0())), goal = map(traj.jet<4>(traj.tf()));
    ASSERT_EQ(start.status, FlatnessStatus::kOk);
    ASSERT_EQ(goal.status, FlatnessStatus::kOk);
    EXPECT_LT((start.state - boundary_as_state(p.start)).cwiseAbs().maxCoeff(), 1e-9) << seed;
    EXPECT_LT((goal.state - boundary_as_state(p.goal)).cwiseAbs().maxCoeff(), 1e-9) << seed;
  }
}

TEST(BoundaryConditions, EliminationKeepsEveryPointOnTheBoundaryStates) {
  // Fixed horizon with tilted, rotating, moving ends: eliminated control points are affine in
  // the free ones, so any x gives a trajectory with the exact boundary states.
  PlanningProblem p = fqt::random_planning_problem(11);
  p.horizon.free = false;
  p.spline = SplineSpec{3, 8, 6};
  const Built b = build(p);
  ASSERT_TRUE(b.nlp->boundary_conditions_eliminated());
  EXPECT_EQ(b.nlp->num_boundary_rows(), 0);
  EXPECT_EQ(b.nlp->num_free_control_points(), 3 * b.nlp->num_control_points() - 20);
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  const FlatnessMap map(p.vehicle);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd x = b.x0;
    for (int j = 0; j < x.size(); ++j) x[j] += 0.3 * n01(rng);
    const FlatTrajectory traj = b.nlp->trajectory(x);
    const auto start = map(traj.jet<4>(traj.t0())), goal = map(traj.jet<4>(traj.tf()));
    ASSERT_EQ(start.status, FlatnessStatus::kOk);
    EXPECT_LT((start.state - boundary_as_state(p.start)).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((goal.state - boundary_as_state(p.goal)).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(FlatNlp, MinimumDerivativeCostEqualsBruteForceIntegral) {
  // (P4): s(T) y^T Q y (+ linear and constant terms from the elimination) against a 4000-point
  // composite Simpson rule of |F^(k)(t)|^2 on the physical time axis.
  for (int order : {2, 3, 4}) {
    for (bool eliminate : {true, false}) {
      PlanningProblem p = fqt::paper_simulation_1();
      p.cost.derivative_order = order;
      p.spline = SplineSpec{3, 9, 7};
      FlatNlpOptions o;
      o.eliminate_boundary_conditions = eliminate;
      const Built b = build(p, o);
      std::mt19937 rng(order);
      std::normal_distribution<double> n01;
      Eigen::VectorXd x = b.x0;
      for (int j = 0; j < x.size(); ++j) x[j] += n01(rng);
      double f = 0.0;
      ASSERT_TRUE(b.nlp->objective(x.data(), true, &f));
      const FlatTrajectory traj = b.nlp->trajectory(x);
      const int M = 4000;
      double integral = 0.0;
      for (int k = 0; k <= M; ++k) {
        const double t = traj.t0() + traj.duration() * k / M;
        const double w = (k == 0 || k == M) ? 1.0 : (k % 2 ? 4.0 : 2.0);
        integral += w * traj.jet<4>(t).col(order).squaredNorm();
      }
      integral *= traj.duration() / M / 3.0;
      EXPECT_NEAR(f, integral, 1e-7 * integral) << "order " << order << " eliminate " << eliminate;
    }
  }
}

class FlatNlpDerivatives : public ::testing::TestWithParam<int> {};

TEST_P(FlatNlpDerivatives, MatchCentralFiniteDifferences) {
  // 0: paper Sim 1 (log form, eliminated); 1: Sim 1 level-set form, rows; 2: random problem
  // (free horizon, effort, every bound); 3: random with min time; 4: random with min snap and
  // a free horizon; 5: Sim 1 with multi-interval splines
  const int which = GetParam();
  PlanningProblem p = which <= 1 || which == 5 ? fqt::paper_simulation_1()
                                               : fqt::random_planning_problem(20 + which);
  FlatNlpOptions o;
  if (which == 1) {
    o.obstacle_form = ObstacleForm::kLevelSet;
    o.eliminate_boundary_conditions = false;
  }
  if (which == 3) p.cost.kind = CostKind::kMinTime;
  if (which == 4) p.cost = CostSpec{CostKind::kMinDerivative, 4, {4, 1, 1}, 8};
  if (which == 5) p.spline = SplineSpec{4, 8, 5};
  fqt::expect_derivatives_match_finite_differences(build(p, o), static_cast<unsigned>(100 + which));
}

INSTANTIATE_TEST_SUITE_P(Problems, FlatNlpDerivatives, ::testing::Range(0, 6));

TEST(FlatNlp, CacheIsKeyedOnXEvenWhenNewXIsFalse) {
  const PlanningProblem p = fqt::random_planning_problem(4);
  Built b = build(p);
  const int m = b.nlp->num_constraints();
  Eigen::VectorXd x1 = b.x0, x2 = b.x0;
  x2[0] += 0.1;
  Eigen::VectorXd g1(m), g2(m), g2_again(m);
  ASSERT_TRUE(b.nlp->constraints(x2.data(), true, g2.data()));
  ASSERT_TRUE(b.nlp->constraints(x1.data(), true, g1.data()));
  ASSERT_TRUE(b.nlp->constraints(x2.data(), false, g2_again.data()));  // a wrong promise
  EXPECT_EQ((g2 - g2_again).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT((g1 - g2).cwiseAbs().maxCoeff(), 0.0);
}

TEST(FlatNlp, CallbacksDoNotAllocate) {
  const PlanningProblem p = fqt::random_planning_problem(5);
  Built b = build(p);
  const int n = b.nlp->num_variables(), m = b.nlp->num_constraints();
  std::vector<double> grad(static_cast<std::size_t>(n)), g(static_cast<std::size_t>(m)),
      jac(static_cast<std::size_t>(b.nlp->jacobian_sparsity().nonzeros())),
      hes(static_cast<std::size_t>(b.nlp->hessian_sparsity().nonzeros())),
      lambda(static_cast<std::size_t>(m), 0.3);
  Eigen::VectorXd x = b.x0;
  double f = 0.0;
  const long before = fqt::heap_allocations();
  for (int it = 0; it < 3; ++it) {
    x[1] += 0.01;
    ASSERT_TRUE(b.nlp->objective(x.data(), true, &f));
    ASSERT_TRUE(b.nlp->gradient(x.data(), false, grad.data()));
    ASSERT_TRUE(b.nlp->constraints(x.data(), false, g.data()));
    ASSERT_TRUE(b.nlp->jacobian(x.data(), false, jac.data()));
    ASSERT_TRUE(b.nlp->hessian(x.data(), false, 1.0, lambda.data(), hes.data()));
  }
  EXPECT_EQ(fqt::heap_allocations() - before, 0);
}

TEST(FlatNlp, NonFiniteInputIsReportedNotThrown) {
  const PlanningProblem p = fqt::paper_simulation_1();
  Built b = build(p);
  Eigen::VectorXd x = b.x0;
  x[2] = std::numeric_limits<double>::quiet_NaN();
  double f = 0.0;
  EXPECT_FALSE(b.nlp->objective(x.data(), true, &f));
  std::vector<double> g(static_cast<std::size_t>(b.nlp->num_constraints()));
  EXPECT_FALSE(b.nlp->constraints(x.data(), false, g.data()));
}

TEST(FlatNlp, InconsistentProblemsThrowWithTheReason) {
  PlanningProblem p = fqt::paper_simulation_1();
  p.cost.kind = CostKind::kMinTime;  // needs a free horizon
  try {
    FlatPlanningNlp nlp(p, {});
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("free horizon"), std::string::npos) << e.what();
  }
}

TEST(InitialGuess, DetoursGoAroundTheFirstBlockOfSimulation1) {
  const PlanningProblem p = fqt::paper_simulation_1();
  const std::vector<DetourCandidate> c = detour_candidates(p);
  ASSERT_EQ(c.size(), 1u);  // the straight line (0,0) -> (5,11) at z = 0 crosses block 1 only
  EXPECT_EQ(p.obstacles[static_cast<std::size_t>(c[0].obstacle)].name, "block 1 (105)");
  const ConstraintSurface s = constraint_surface(p.obstacles[0], p.safety_margin);
  for (const Eigen::Vector3d& w : {c[0].left, c[0].right}) {
    EXPECT_GT(level_set<PowerMethod::kStdPow>(s, w[0], w[1], w[2]), 0.0) << w.transpose();
  }
  EXPECT_LT(c[0].left[0], 0.5 * (c[0].left[0] + c[0].right[0]) + 1e-12);  // left = towards -x
  EXPECT_EQ(detour_waypoint_sets(p, 5).size(), 2u);
}

}  // namespace

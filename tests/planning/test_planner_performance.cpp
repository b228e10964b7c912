// Tests for the planner's performance paths (issue 6): what is made faster still computes the
// same thing. Speed itself is measured by bench/bench_planner.cpp only.
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "flatquad/detail/autodiff/dual1.hpp"
#include "flatquad/detail/autodiff/dual2.hpp"
#include "flatquad/planning/detail/point_functions.hpp"
#include "flatquad/planning/flat/flat_planning_nlp.hpp"
#include "flatquad/planning/initial_guess.hpp"
#include "flatquad/planning/planner.hpp"
#include "flatquad/planning/verification.hpp"
#include "flatquad/solvers/blas_threads.hpp"
#include "paper_scenarios.hpp"
#include "planning_test_helpers.hpp"

namespace {

using namespace flatquad;
namespace fqt = flatquad::testing;

// The NLP's first-order passes (no Hessian structure asked for yet: Dual1) give the gradient
// and Jacobian of the second-order passes (Dual2), and a Hessian asked for afterwards at the
// same x is the Hessian of an NLP that always had it.
TEST(Dual1, FirstOrderNlpPassesEqualSecondOrderOnes) {
  std::vector<PlanningProblem> problems = {fqt::paper_simulation_1(),
                                           fqt::random_planning_problem(4)};
  problems[0].cost.kind = CostKind::kMinEffort;  // effort terms too
  for (const PlanningProblem& p : problems) {
    const std::vector<ConstraintFamily> families = constraint_families(p);
    const Eigen::VectorXd nodes = collocation_points(p.collocation.points, p.collocation.nodes);
    const std::vector<ConstraintSite> sites =
        all_sites(families, std::vector<double>(nodes.data(), nodes.data() + nodes.size()));
    FlatPlanningNlp first(p, sites), second(p, sites);
    (void)second.hessian_sparsity();  // second order from the start, as under Ipopt
    const int n = first.num_variables(), m = first.num_constraints();
    const int nj = first.jacobian_sparsity().nonzeros();
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-0.3, 0.3);
    Eigen::VectorXd x(n);
    first.initial_point(x.data());
    const KnotVector kv =
        KnotVector::clamped_uniform(p.spline.intervals, p.spline.order, p.spline.smoothness);
    x = first.pack(fit_control_points(p, kv, straight_line_path(p), p.horizon.duration),
                   p.horizon.duration);
    for (int j = 0; j < n; ++j) x[j] += u(rng);
    Eigen::VectorXd g1(n), g2(n), j1(nj), j2(nj);
    ASSERT_TRUE(first.gradient(x.data(), true, g1.data()));
    ASSERT_TRUE(first.jacobian(x.data(), false, j1.data()));
    ASSERT_TRUE(second.gradient(x.data(), true, g2.data()));
    ASSERT_TRUE(second.jacobian(x.data(), false, j2.data()));
    for (int k = 0; k < n; ++k) EXPECT_NEAR(g1[k], g2[k], 1e-13 * std::max(1.0, std::abs(g2[k])));
    for (int k = 0; k < nj; ++k) EXPECT_NEAR(j1[k], j2[k], 1e-13 * std::max(1.0, std::abs(j2[k])));
    // the Hessian after first-order passes at the same x (cached derivatives are upgraded)
    Eigen::VectorXd lambda = Eigen::VectorXd::LinSpaced(m, 0.5, 1.5);
    const int nh = second.hessian_sparsity().nonzeros();
    ASSERT_EQ(first.hessian_sparsity().nonzeros(), nh);
    Eigen::VectorXd h1(nh), h2(nh);
    ASSERT_TRUE(first.hessian(x.data(), false, 0.7, lambda.data(), h1.data()));
    ASSERT_TRUE(second.hessian(x.data(), false, 0.7, lambda.data(), h2.data()));
    for (int k = 0; k < nh; ++k) EXPECT_EQ(h1[k], h2[k]) << p.name << " Hessian entry " << k;
    for (int k = 0; k < nh; ++k) {
      EXPECT_EQ(first.hessian_sparsity().rows[static_cast<std::size_t>(k)],
                second.hessian_sparsity().rows[static_cast<std::size_t>(k)]);
      EXPECT_EQ(first.hessian_sparsity().cols[static_cast<std::size_t>(k)],
                second.hessian_sparsity().cols[static_cast<std::size_t>(k)]);
    }
  }
}

// The dense check's obstacle evaluator is bit for bit evaluate_point_function() of kObstacle,
// in both forms, for integer and non-integer exponents.
TEST(DenseCheck, ObstacleEvaluatorEqualsThePointFunctionBitForBit) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  for (const Eigen::Vector3d& exponents :
       {Eigen::Vector3d(2, 2, 10), Eigen::Vector3d(10, 10, 10), Eigen::Vector3d(3, 4.5, 64),
        Eigen::Vector3d(2.25, 6, 9)}) {
    Superellipsoid ob = fqt::make_obstacle("o", {1.0, -0.5, 2.0}, {0.9, 1.7, 3.0}, exponents);
    for (bool logarithmic : {false, true}) {
      PointFunction f = PointFunction::obstacle(
          constraint_surface(ob, SafetyMargin{0.1, SafetyMarginKind::kLevelSet}));
      f.logarithmic = logarithmic;
      const detail::DenseObstacle fast(f);
      for (int k = 0; k < 3000; ++k) {
        FlatJet J = FlatJet::Zero();
        for (int a = 0; a < 3; ++a) J(a, 0) = k == 0 ? ob.center[a] : u(rng);
        EXPECT_EQ(fast.value(J), evaluate_point_function_on_jet(f, J, VehicleParameters{}));
      }
    }
  }
}

// The dense check's per-family worst values against an independent evaluation: the B-spline's
// own jets (FlatTrajectory::jet) and the obstacle functions of obstacle.hpp (std::pow), both
// obstacle forms, on a problem with every bound.
TEST(DenseCheck, WorstValuesMatchAnIndependentEvaluation) {
  for (unsigned seed : {3u, 11u}) {
    PlanningProblem p = fqt::random_planning_problem(seed);
    p.obstacles = fqt::paper_obstacles();
    for (Superellipsoid& o : p.obstacles) o.exponents[2] = seed == 3u ? 10.0 : 3.5;
    p.start.position = Eigen::Vector3d(0.0, 0.0, 0.0);
    p.goal.position = Eigen::Vector3d(5.0, 11.0, 0.0);
    p.bounds.position_min = Eigen::Vector3d(-1.0, -1.0, -1.0);
    p.bounds.position_max = Eigen::Vector3d(12.0, 16.0, 10.0);
    const KnotVector kv =
        KnotVector::clamped_uniform(p.spline.intervals, p.spline.order, p.spline.smoothness);
    const std::array<Eigen::VectorXd, 3> alpha =
        fit_control_points(p, kv, straight_line_path(p), p.horizon.duration);
    const FlatTrajectory traj(kv, alpha, p.t0, p.t0 + p.horizon.duration);
    const std::vector<ConstraintFamily> families = constraint_families(p);
    const Eigen::VectorXd nodes = collocation_points(25, NodeDistribution::kChebyshevGaussLobatto);
    const std::vector<double> taus(nodes.data(), nodes.data() + nodes.size());
    const std::vector<double> grid = dense_grid(taus, 40);
    for (bool logarithmic : {false, true}) {
      std::vector<ConstraintFamily> fams = families;
      for (ConstraintFamily& f : fams) {
        if (f.kind == ConstraintFamilyKind::kObstacle) f.function.logarithmic = logarithmic;
      }
      const DenseCheck check = check_dense_grid(p, fams, traj, grid, 1e-6, false);
      ASSERT_EQ(check.report.per_constraint.size(), fams.size());
      for (std::size_t f = 0; f < fams.size(); ++f) {
        const ConstraintFamily& fam = fams[f];
        double worst = -kUnbounded;
        for (double tau : grid) {
          const FlatJet J = traj.jet<4>(p.t0 + 0.5 * (tau + 1.0) * p.horizon.duration);
          double value;
          if (fam.kind == ConstraintFamilyKind::kObstacle) {
            const ConstraintSurface& s = fam.function.surface;
            value = level_set<PowerMethod::kStdPow>(s, J(0, 0), J(1, 0), J(2, 0));
            if (logarithmic) value = std::log(value + s.level) - std::log(s.level);
          } else {
            value = evaluate_point_function_on_jet(fam.function, J, p.vehicle);
          }
          double lower = fam.lower, upper = fam.upper;
          if (fam.squared) value = std::sqrt(std::max(0.0, value)), upper = std::sqrt(upper);
          worst = std::max(worst, std::max(lower - value, value - upper));
        }
        const double got = check.report.per_constraint[f].violation;
        EXPECT_NEAR(got, worst, 1e-8 * std::max(1.0, std::abs(worst)))
            << fam.name << ", seed " << seed << (logarithmic ? ", log form" : "");
      }
    }
  }
}

// The rows of a plan come back in PlanResult::row_sites: valid families, times in the horizon,
// one per inequality row of the final NLP.
TEST(Replanning, RowSitesDescribeTheFinalNlp) {
  const PlanningProblem p = fqt::paper_simulation_1();
  const PlanResult r = plan(p);
  ASSERT_EQ(r.status, PlanStatus::kVerified) << r.message;
  const std::vector<ConstraintFamily> families = constraint_families(p);
  ASSERT_FALSE(r.row_sites.empty());
  EXPECT_LE(static_cast<int>(r.row_sites.size()), r.num_constraints);
  for (const PlanRowSite& s : r.row_sites) {
    ASSERT_GE(s.family, 0);
    ASSERT_LT(s.family, static_cast<int>(families.size()));
    EXPECT_GE(s.time, p.t0);
    EXPECT_LE(s.time, p.t0 + r.horizon);
  }
}

// A replan from a previous plan with its rows is verified by its first solve, reaches the same
// optimum (NLopt: the same NLP from its optimum), and meets every constraint on an independent
// 20000-sample check.
TEST(Replanning, PreviousRowsMakeTheFirstSolveVerified) {
  for (const std::string solver : {"nlopt", "ipopt"}) {
    PlanningProblem p = fqt::paper_simulation_1();
    p.solver.name = solver;
    const PlanResult cold = plan(p);
    ASSERT_EQ(cold.status, PlanStatus::kVerified) << solver << ": " << cold.message;
    ASSERT_GT(cold.solves, 1) << solver
                              << ": the cold plan needs refinement (else the test is moot)";
    PlannerOptions o;
    o.initial_trajectory = cold.trajectory.bspline();
    o.initial_rows = cold.row_sites;
    const PlanResult warm = plan(p, o);
    ASSERT_EQ(warm.status, PlanStatus::kVerified) << solver << ": " << warm.message;
    EXPECT_EQ(warm.solves, 1) << solver;
    EXPECT_LT(warm.total_iterations, cold.total_iterations) << solver;
    // Ipopt's barrier pushes the start into the interior and may end in a neighbouring local
    // minimum of the slightly larger NLP (the rows at the collocation points are re-screened)
    const double tolerance = solver == "nlopt" ? 1e-6 : 2e-3;
    EXPECT_NEAR(warm.objective, cold.objective, tolerance * cold.objective) << solver;
    double depth = 0.0;
    EXPECT_LT(fqt::worst_obstacle_violation(p, warm.trajectory.bspline(), 20000, &depth), 1e-3)
        << solver;
    EXPECT_LT(depth, 1e-4) << solver;
  }
}

// Rows that do not fit the problem (unknown family, time outside the horizon) are ignored.
TEST(Replanning, RowsThatDoNotFitAreIgnored) {
  PlanningProblem p = fqt::paper_simulation_1();
  p.solver.name = "nlopt";
  const PlanResult cold = plan(p);
  ASSERT_EQ(cold.status, PlanStatus::kVerified) << cold.message;
  PlannerOptions o;
  o.initial_trajectory = cold.trajectory.bspline();
  o.initial_rows = {{-1, 1.0}, {1000, 1.0}, {0, -3.0}, {0, 99.0}, {0, std::nan("")}};
  const PlanResult warm = plan(p, o);
  ASSERT_EQ(warm.status, PlanStatus::kVerified) << warm.message;
  EXPECT_NEAR(warm.objective, cold.objective, 1e-6 * cold.objective);
}

// set_blas_threads finds the BLAS the solvers load (OpenBLAS on Debian by default) or reports
// that there is none; either way a plan afterwards is the same.
TEST(BlasThreads, PinningToOneThreadKeepsThePlan) {
  PlanningProblem p = fqt::paper_simulation_1();
  const PlanResult before = plan(p);
  const BlasThreadControl c = set_blas_threads(1);
  if (c == BlasThreadControl::kOpenBlas) {
    EXPECT_EQ(blas_threads(), 1);
  }
  const PlanResult after = plan(p);
  ASSERT_EQ(after.status, PlanStatus::kVerified) << after.message;
  EXPECT_NEAR(after.objective, before.objective, 1e-6 * before.objective) << to_string(c);
}

}  // namespace

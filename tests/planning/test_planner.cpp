// plan() on the paper's Simulation 1: Ipopt success, exact boundary states, every constraint on
// an independent dense sampling after refinement, the between-node violations of the paper's
// literal formulation, equivalent formulations, multi-interval splines, multi-start, failures.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "flatquad/flatness/flatness_map.hpp"
#include "flatquad/planning/flat/flat_method.hpp"
#include "flatquad/planning/full_collocation/full_collocation_method.hpp"
#include "flatquad/planning/planner.hpp"
#include "paper_scenarios.hpp"
#include "planning_test_helpers.hpp"

namespace {

using namespace flatquad;
namespace fqt = flatquad::testing;

State boundary_as_state(const BoundaryState& s) {
  State X;
  X << s.position[0], s.velocity[0], s.position[1], s.velocity[1], s.position[2], s.velocity[2],
      s.pitch, s.pitch_rate, s.roll, s.roll_rate;
  return X;
}

void expect_boundary_states(const PlanningProblem& p, const FlatTrajectory& traj, double tol) {
  const FlatnessMap map(p.vehicle);
  const FlatStateInput a = map(traj.jet<4>(traj.t0())), b = map(traj.jet<4>(traj.tf()));
  ASSERT_EQ(a.status, FlatnessStatus::kOk);
  ASSERT_EQ(b.status, FlatnessStatus::kOk);
  EXPECT_LT((a.state - boundary_as_state(p.start)).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((b.state - boundary_as_state(p.goal)).cwiseAbs().maxCoeff(), tol);
}

// Every bound of Simulation 1 on `samples` uniform times, directly from the trajectory. The
// dense grid (100 points per collocation interval) holds every constraint to 1e-6; between its
// points the path may dip slightly further into an active obstacle's margin (we measure up to
// about 1e-4 in level-set units, 2e-5 m), hence the separate bound in metres.
void expect_feasible_everywhere(const PlanningProblem& p, const FlatTrajectory& traj, int samples,
                                double tol) {
  double depth = 0.0;
  EXPECT_LT(fqt::worst_obstacle_violation(p, traj, samples, &depth), 1e-3);
  EXPECT_LT(depth, 1e-4);  // metres into the margin surface, never into the obstacle
  for (int k = 0; k <= samples; ++k) {
    const double t = traj.t0() + traj.duration() * k / samples;
    const FlatJet J = traj.jet<4>(t);
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(J(a, 0), p.bounds.position_min[a] - tol) << "t = " << t;
      EXPECT_LE(J(a, 0), p.bounds.position_max[a] + tol) << "t = " << t;
    }
    EXPECT_GE(J(2, 2) + p.vehicle.gravity, p.bounds.min_lift_acceleration - tol) << "t = " << t;
  }
}

PlannerOptions paper_literal_options() {
  PlannerOptions o;
  o.obstacle_screening_distance = kUnbounded;
  o.screen_lift = false;
  o.nlp.obstacle_form = ObstacleForm::kLevelSet;
  return o;
}

TEST(PaperSimulation1, SolvesVerifiesAndMeetsTheBoundaryStates) {
  const PlanningProblem p = fqt::paper_simulation_1();
  const PlanResult r = plan(p);
  ASSERT_EQ(r.status, PlanStatus::kVerified) << r.message;
  ASSERT_TRUE(r.has_trajectory());
  EXPECT_EQ(r.solve.status, nlp::SolveStatus::kSuccess);
  EXPECT_NE(r.solve.message.find("Solve_Succeeded"), std::string::npos);
  EXPECT_EQ(r.method, PlanningMethod::kFlat);
  EXPECT_DOUBLE_EQ(r.horizon, 5.0);
  EXPECT_TRUE(r.verification.passed);
  EXPECT_EQ(r.verification.grid_points, 24 * 100 + 1);
  expect_boundary_states(p, r.trajectory.bspline(), 1e-8);
  // the same dense grid evaluated independently (B-spline jets, level_set<kStdPow>): every
  // constraint of Simulation 1 within the tolerance at each of its points
  const Eigen::VectorXd cgl = chebyshev_gauss_lobatto_points(25);
  std::vector<double> grid;
  for (int i = 0; i + 1 < cgl.size(); ++i) {
    for (int k = 0; k < 100; ++k) grid.push_back(cgl[i] + (cgl[i + 1] - cgl[i]) * k / 100.0);
  }
  grid.push_back(1.0);
  ASSERT_EQ(static_cast<int>(grid.size()), r.verification.grid_points);
  for (double tau : grid) {
    const FlatJet J = r.trajectory.bspline().jet<4>(2.5 * (tau + 1.0));
    for (const Superellipsoid& ob : p.obstacles) {
      const ConstraintSurface s = constraint_surface(ob, p.safety_margin);
      EXPECT_GT(level_set<PowerMethod::kStdPow>(s, J(0, 0), J(1, 0), J(2, 0)), -1e-6)
          << ob.name << " " << tau;
    }
    EXPECT_GT(J(2, 2) + p.vehicle.gravity, p.bounds.min_lift_acceleration);
    for (int a = 0; a < 3; ++a) {
      EXPECT_GT(J(a, 0), p.bounds.position_min[a] - 1e-6);
      EXPECT_LT(J(a, 0), p.bounds.position_max[a] + 1e-6);
    }
  }
  // independent of verification.hpp: 20000 samples of the B-spline itself
  expect_feasible_everywhere(p, r.trajectory.bspline(), 20000, 1e-6);
  // the reported clearance is the smallest distance to a nominal surface along the path
  double clearance = kUnbounded;
  for (int k = 0; k <= 500; ++k) {
    const Eigen::Vector3d q = r.trajectory.bspline().jet<0>(5.0 * k / 500).col(0);
    for (const Superellipsoid& ob : p.obstacles) {
      clearance = std::min(clearance, signed_distance(nominal_surface(ob), q));
    }
  }
  EXPECT_GT(r.verification.min_obstacle_clearance, 0.0);
  EXPECT_LE(r.verification.min_obstacle_clearance, clearance + 1e-9);
  EXPECT_NEAR(r.verification.min_obstacle_clearance, clearance, 2e-3);
  // the one trajectory interface gives the B-spline's jets
  ASSERT_TRUE(r.trajectory.is_bspline());
  EXPECT_TRUE(r.trajectory.jet(2.5) == r.trajectory.bspline().jet<4>(2.5));
  EXPECT_GE(r.collocation_times.size(), 25u);
  EXPECT_GT(r.solves, 1);  // the 25 points alone are not enough: at least one refinement
}

TEST(PaperSimulation1, LiteralFormulationViolatesTheObstaclesBetweenNodes) {
  // The paper's NLP as printed: every constraint at the 25 CGL points only, level-set form,
  // no refinement. It converges and meets every constraint at the nodes, yet the dense grid
  // finds the path inside block 1's constraint surface between nodes.
  PlanningProblem p = fqt::paper_simulation_1();
  p.verify.refine = false;
  p.verify.on_violation = OnViolation::kWarn;
  const PlanResult r = plan(p, paper_literal_options());
  ASSERT_EQ(r.solve.status, nlp::SolveStatus::kSuccess) << r.message;
  EXPECT_EQ(r.status, PlanStatus::kUnverified);
  EXPECT_TRUE(r.has_trajectory());  // warn: written, flagged
  EXPECT_NE(r.message.find("UNVERIFIED"), std::string::npos) << r.message;
  expect_boundary_states(p, r.trajectory.bspline(), 1e-8);
  // at the nodes every obstacle constraint holds (to the solver's tolerance)
  const Eigen::VectorXd tau = chebyshev_gauss_lobatto_points(25);
  for (const Superellipsoid& ob : p.obstacles) {
    const ConstraintSurface s = constraint_surface(ob, p.safety_margin);
    for (int k = 0; k < tau.size(); ++k) {
      const Eigen::Vector3d q = r.trajectory.bspline().jet<0>(2.5 * (tau[k] + 1.0)).col(0);
      EXPECT_GT(level_set<PowerMethod::kStdPow>(s, q[0], q[1], q[2]), -1e-7)
          << ob.name << " node " << k;
    }
  }
  // between them it does not: reported, and confirmed by independent sampling
  EXPECT_FALSE(r.verification.passed);
  EXPECT_EQ(r.verification.worst.constraint, "obstacle block 1 (105)");
  EXPECT_GT(r.verification.worst.violation, 0.01);
  EXPECT_GT(r.verification.worst.depth, 0.01);  // metres into the constraint surface
  EXPECT_GT(r.verification.worst.time, 0.0);
  EXPECT_LT(r.verification.worst.time, 5.0);
  double depth = 0.0;
  const double sampled = fqt::worst_obstacle_violation(p, r.trajectory.bspline(), 20000, &depth);
  EXPECT_NEAR(sampled, r.verification.worst.violation, 0.05 * r.verification.worst.violation);
  EXPECT_NEAR(depth, r.verification.worst.depth, 0.05 * r.verification.worst.depth);
  // cylinder 1 is cut as well
  bool cylinder = false;
  for (const ConstraintViolation& v : r.verification.per_constraint) {
    if (v.constraint == "obstacle cylinder 1 (108)") cylinder = v.violation > 0.0 && v.depth > 0.0;
  }
  EXPECT_TRUE(cylinder);
}

TEST(PaperSimulation1, FailOnViolationReturnsNoValidLookingTrajectory) {
  PlanningProblem p = fqt::paper_simulation_1();
  p.verify.refine = false;
  p.verify.on_violation = OnViolation::kFail;
  const PlanResult r = plan(p, paper_literal_options());
  EXPECT_EQ(r.status, PlanStatus::kVerificationFailed);
  EXPECT_FALSE(r.has_trajectory());
  EXPECT_FALSE(static_cast<bool>(r.trajectory));
  EXPECT_NE(r.message.find("obstacle block 1 (105)"), std::string::npos) << r.message;
}

TEST(PaperSimulation1, EquivalentFormulationsReachTheSameOptimum) {
  // Same rows (all families at the 25 nodes, no refinement): eliminating the boundary
  // conditions or writing the obstacles in log form changes the NLP, not its solution.
  PlanningProblem p = fqt::paper_simulation_1();
  p.verify.refine = false;
  p.verify.on_violation = OnViolation::kWarn;
  PlannerOptions base = paper_literal_options();
  const PlanResult reference = plan(p, base);
  ASSERT_EQ(reference.solve.status, nlp::SolveStatus::kSuccess);
  for (int variant = 0; variant < 3; ++variant) {
    PlannerOptions o = base;
    if (variant == 0) o.nlp.eliminate_boundary_conditions = false;
    if (variant == 1) o.nlp.obstacle_form = ObstacleForm::kLogarithmic;
    if (variant == 2) {
      o.nlp.obstacle_form = ObstacleForm::kLogarithmic;
      o.nlp.eliminate_boundary_conditions = false;
    }
    const PlanResult r = plan(p, o);
    ASSERT_EQ(r.solve.status, nlp::SolveStatus::kSuccess) << variant;
    EXPECT_NEAR(r.objective, reference.objective, 1e-6 * reference.objective) << variant;
    double worst = 0.0;
    for (int k = 0; k <= 500; ++k) {
      const double t = 5.0 * k / 500;
      worst = std::max(
          worst,
          (r.trajectory.bspline().jet<0>(t) - reference.trajectory.bspline().jet<0>(t)).norm());
    }
    EXPECT_LT(worst, 1e-4) << variant;
  }
}

TEST(PaperSimulation1, MultiIntervalSplinesSolveIt) {
  PlanningProblem p = fqt::paper_simulation_1();
  p.spline = SplineSpec{4, 8, 5};  // Nc = 17 per axis
  const PlanResult r = plan(p);
  ASSERT_EQ(r.status, PlanStatus::kVerified) << r.message;
  expect_boundary_states(p, r.trajectory.bspline(), 1e-8);
  expect_feasible_everywhere(p, r.trajectory.bspline(), 20000, 1e-6);
  EXPECT_EQ(r.trajectory.bspline().knots().intervals(), 4);
}

TEST(PaperSimulation1, MultiStartKeepsTheBestVerifiedPlan) {
  PlanningProblem p = fqt::paper_simulation_1();
  const PlanResult single = plan(p);
  p.initial_guess.multi_start = 2;  // left and right of block 1
  const PlanResult multi = plan(p);
  ASSERT_EQ(multi.status, PlanStatus::kVerified) << multi.message;
  EXPECT_GT(multi.solves, single.solves);
  EXPECT_NE(multi.message.find("best of 3 starts"), std::string::npos) << multi.message;
  EXPECT_LE(multi.objective, single.objective + 1e-9);
}

TEST(PaperSimulation1, WarmStartFromAPreviousPlanReachesItAgainFaster) {
  const PlanningProblem p = fqt::paper_simulation_1();
  const PlanResult first = plan(p);
  ASSERT_EQ(first.status, PlanStatus::kVerified) << first.message;
  PlannerOptions o;
  o.initial_trajectory = first.trajectory.bspline();
  const PlanResult again = plan(p, o);
  ASSERT_EQ(again.status, PlanStatus::kVerified) << again.message;
  EXPECT_LT(again.total_iterations, first.total_iterations);
  EXPECT_NEAR(again.objective, first.objective, 1e-3 * first.objective);
  // a trajectory of another spline is ignored, not misread
  PlanningProblem other = p;
  other.spline = SplineSpec{4, 8, 5};
  const PlanResult ignored = plan(other, o);
  EXPECT_EQ(ignored.status, PlanStatus::kVerified) << ignored.message;
}

// The rows of b that `rows` pairs with rows of a, each checked to impose the same constraint.
int paired_rows(const nlp::Problem& a, const nlp::Problem& b, const std::vector<int>& rows) {
  EXPECT_EQ(static_cast<int>(rows.size()), b.num_constraints());
  int paired = 0;
  for (int i = 0; i < b.num_constraints(); ++i) {
    if (rows[static_cast<std::size_t>(i)] < 0) continue;
    ++paired;
    EXPECT_EQ(a.constraint_name(rows[static_cast<std::size_t>(i)]), b.constraint_name(i));
  }
  return paired;
}

// The warm start of a refined NLP carries the multipliers of the rows it shares with the last
// one: the rows paired impose the same constraint (same name), for both methods.
TEST(Refinement, MatchingRowsPairRowsThatImposeTheSame) {
  PlanningProblem p = fqt::paper_simulation_1();
  const PlannerOptions o;
  {
    const detail::FlatMethod method(p, o);
    const std::vector<ConstraintFamily> families = constraint_families(p);
    std::vector<ConstraintSite> first, more;
    for (int f = 0; f < static_cast<int>(families.size()); ++f) {
      first.push_back({f, -0.5});
      more.push_back({f, -0.5});
      more.push_back({f, 0.25});
    }
    const FlatPlanningNlp a(p, first), b(p, more);
    EXPECT_EQ(paired_rows(a, b, method.matching_rows(a, b)), a.num_constraints());
  }
  {
    p.method = PlanningMethod::kFullCollocation;
    const detail::FullCollocationMethod method(p, o);
    const FullCollocationNlp a(p), b(p, 0, {FullCollocationSite{0, -1, 0.1}});
    EXPECT_EQ(paired_rows(a, b, method.matching_rows(a, b)), a.num_constraints());
    EXPECT_EQ(b.num_constraints(), a.num_constraints() + 1);
  }
}

// With multipliers in the warm start both methods reach the optimum of the primal warm start.
TEST(Refinement, MultiplierWarmStartsReachTheSameVerifiedPlan) {
  for (PlanningMethod m : {PlanningMethod::kFlat, PlanningMethod::kFullCollocation}) {
    PlanningProblem p = fqt::paper_simulation_1();
    p.method = m;
    PlannerOptions o = PlannerOptions::every_row();
    const PlanResult primal = plan(p, o);
    o.warm_start_multipliers = true;
    const PlanResult dual = plan(p, o);
    ASSERT_EQ(primal.status, PlanStatus::kVerified) << primal.message;
    ASSERT_EQ(dual.status, PlanStatus::kVerified) << dual.message;
    EXPECT_GT(dual.solves, 1) << to_string(m);  // a refinement re-solve took the multipliers
    EXPECT_NEAR(dual.objective, primal.objective, 1e-3 * primal.objective) << to_string(m);
  }
}

TEST(PlannerFailures, IterationLimitIsASolverFailureInIpoptsWords) {
  PlanningProblem p = fqt::paper_simulation_1();
  p.solver.max_iterations = 2;
  const PlanResult r = plan(p);
  EXPECT_EQ(r.status, PlanStatus::kSolverFailed);
  EXPECT_FALSE(r.has_trajectory());
  EXPECT_FALSE(static_cast<bool>(r.trajectory));
  EXPECT_EQ(r.solve.status, nlp::SolveStatus::kMaxIterations);
  EXPECT_NE(r.message.find("Maximum_Iterations_Exceeded"), std::string::npos) << r.message;
}

TEST(PlannerFailures, GoalSealedOffByAWallIsInfeasible) {
  // A 3 m thick wall across the whole position box between start and goal.
  PlanningProblem p = fqt::paper_simulation_1();
  Superellipsoid wall;
  wall.name = "wall";
  wall.center = {5, 5, 5};
  wall.semi_axes = {7, 1.5, 7};
  wall.exponents = {10, 10, 10};
  p.obstacles = {wall};
  const PlanResult r = plan(p);
  EXPECT_TRUE(r.status == PlanStatus::kSolverFailed || r.status == PlanStatus::kVerificationFailed)
      << to_string(r.status) << ": " << r.message;
  EXPECT_FALSE(r.has_trajectory());
  EXPECT_FALSE(static_cast<bool>(r.trajectory));
  if (r.status == PlanStatus::kSolverFailed) {
    EXPECT_NE(r.message.find("Ipopt"), std::string::npos) << r.message;
  }
}

TEST(PlannerFailures, InvalidProblemsAreReportedNotThrown) {
  PlanningProblem p = fqt::paper_simulation_1();
  p.goal.position = {2.0, 7.0, 0.0};  // inside block 1
  PlanResult r = plan(p);
  EXPECT_EQ(r.status, PlanStatus::kInvalidProblem);
  EXPECT_NE(r.message.find("goal position: inside obstacle block 1 (105)"), std::string::npos)
      << r.message;
  EXPECT_FALSE(r.has_trajectory());

  p = fqt::paper_simulation_1();
  p.spline.order = 4;
  r = plan(p);
  EXPECT_EQ(r.status, PlanStatus::kInvalidProblem);
  EXPECT_NE(r.message.find("snap must exist"), std::string::npos) << r.message;

  p = fqt::paper_simulation_1();
  p.solver.name = "snopt";
  r = plan(p);
  EXPECT_EQ(r.status, PlanStatus::kInvalidProblem);
  EXPECT_NE(r.message.find("'ipopt' or 'nlopt'"), std::string::npos) << r.message;
}

}  // namespace

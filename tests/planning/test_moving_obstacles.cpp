// Moving obstacles in the planner (geometry/obstacle_motion.hpp): the NLP's rows against finite
// differences with a fixed and a free horizon, their values against the obstacle placed by hand
// at each row's time, plans verified against an independent evaluation of the obstacle's path,
// and a standing "moving" obstacle planning bit for bit as a static one.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "derivative_check.hpp"
#include "flat_nlp_fixture.hpp"
#include "flatquad/geometry/distance.hpp"
#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/planning/flat/flat_planning_nlp.hpp"
#include "flatquad/planning/initial_guess.hpp"
#include "flatquad/planning/planner.hpp"
#include "flatquad/planning/verification.hpp"
#include "planning_test_helpers.hpp"

namespace {

using namespace flatquad;
namespace fqt = flatquad::testing;

using fqt::cgl;

// A sinusoidal path with its exact derivatives: d(t) = A sin(w t + phase) per axis.
ObstaclePath sine_path(const Eigen::Vector3d& A, double w, double phase) {
  return [A, w, phase](double t) {
    ObstaclePathSample s;
    s.displacement = A * std::sin(w * t + phase);
    s.velocity = A * (w * std::cos(w * t + phase));
    s.acceleration = A * (-w * w * std::sin(w * t + phase));
    return s;
  };
}

// The random problem of planning_test_helpers.hpp (free horizon, every family) with its first
// obstacle at constant velocity and its second on a sine path.
PlanningProblem moving_problem(unsigned seed) {
  PlanningProblem p = fqt::random_planning_problem(seed);
  p.obstacles[0].motion = ObstacleMotion::constant_velocity({0.3, -0.2, 0.1}, p.t0 + 0.7);
  p.obstacles[1].motion = ObstacleMotion::along(sine_path({0.4, 0.3, -0.2}, 1.3, 0.4));
  return p;
}

using Built = fqt::BuiltFlatNlp;
Built build(const PlanningProblem& p, const FlatNlpOptions& options = {}) {
  return fqt::build_flat_nlp(p, options);
}

class MovingObstacleDerivatives : public ::testing::TestWithParam<int> {};

TEST_P(MovingObstacleDerivatives, MatchCentralFiniteDifferences) {
  // 0: free horizon, log form; 1: free horizon, level-set form; 2: fixed horizon
  const int which = GetParam();
  PlanningProblem p = moving_problem(40 + static_cast<unsigned>(which));
  FlatNlpOptions o;
  if (which == 1) o.obstacle_form = ObstacleForm::kLevelSet;
  if (which == 2) p.horizon.free = false;
  fqt::expect_derivatives_match_finite_differences(build(p, o), static_cast<unsigned>(200 + which));
}

INSTANTIATE_TEST_SUITE_P(Cases, MovingObstacleDerivatives, ::testing::Range(0, 3));

TEST(MovingObstacles, RowsDependOnTheHorizonWhenItIsFree) {
  // the T column of a moving obstacle's rows is nonzero (its centre moves with t(T)); a static
  // obstacle's is structurally absent (positions at fixed tau do not depend on T)
  PlanningProblem p = moving_problem(47);
  const Built b = build(p, {});
  const Eigen::MatrixXd J = fqt::dense_jacobian(*b.nlp, b.x0);
  const int T = b.nlp->num_variables() - 1;
  double moving = 0.0, still = 0.0;
  for (std::size_t k = 0; k < b.nlp->sites().size(); ++k) {
    const ConstraintFamily& f =
        b.nlp->families()[static_cast<std::size_t>(b.nlp->sites()[k].family)];
    if (f.kind != ConstraintFamilyKind::kObstacle) continue;
    const double d = std::abs(J(b.nlp->row_of_site(static_cast<int>(k)), T));
    (f.index == 2 ? still : moving) = std::max(f.index == 2 ? still : moving, d);
  }
  EXPECT_GT(moving, 1e-3);
  EXPECT_EQ(still, 0.0);
}

TEST(MovingObstacles, RowValuesAreTheLevelSetAtTheObstaclesPositionAtEachRowTime) {
  // independent: the obstacle's centre computed here from its motion parameters, the level set
  // from level_set<kStdPow> on the trajectory's position at the row's time
  for (const bool free : {false, true}) {
    PlanningProblem p = moving_problem(50);
    p.horizon.free = free;
    FlatNlpOptions o;
    o.obstacle_form = ObstacleForm::kLevelSet;
    const Built b = build(p, o);
    const double T = free ? 6.1 : p.horizon.duration;
    Eigen::VectorXd x = b.x0;
    if (free) x[x.size() - 1] = T;
    Eigen::VectorXd g(b.nlp->num_constraints());
    ASSERT_TRUE(b.nlp->constraints(x.data(), true, g.data()));
    const FlatTrajectory traj = b.nlp->trajectory(x);
    int checked = 0;
    for (std::size_t k = 0; k < b.nlp->sites().size(); ++k) {
      const ConstraintSite& s = b.nlp->sites()[k];
      const ConstraintFamily& f = b.nlp->families()[static_cast<std::size_t>(s.family)];
      if (f.kind != ConstraintFamilyKind::kObstacle || f.index > 1) continue;
      const double t = p.t0 + 0.5 * (s.tau + 1.0) * T;
      Eigen::Vector3d c = p.obstacles[static_cast<std::size_t>(f.index)].center;
      if (f.index == 0) c += Eigen::Vector3d(0.3, -0.2, 0.1) * (t - (p.t0 + 0.7));
      if (f.index == 1) c += Eigen::Vector3d(0.4, 0.3, -0.2) * std::sin(1.3 * t + 0.4);
      Superellipsoid there = p.obstacles[static_cast<std::size_t>(f.index)];
      there.motion = ObstacleMotion{};
      there.center = c;
      const Eigen::Vector3d q = traj.jet<0>(t).col(0);
      const double expected = level_set<PowerMethod::kStdPow>(
          constraint_surface(there, p.safety_margin), q[0], q[1], q[2]);
      EXPECT_NEAR(g[b.nlp->row_of_site(static_cast<int>(k))], expected,
                  1e-9 * (1.0 + std::abs(expected)))
          << f.name << " at t = " << t << (free ? " (free horizon)" : "");
      ++checked;
    }
    EXPECT_EQ(checked, 2 * p.collocation.points);
  }
}

// The smallest Euclidean distance from the plan to the obstacle's nominal surface at its true
// position, on a fine uniform grid, with the centre computed here (not by the library).
double true_clearance(const FlatTrajectory& traj, const Superellipsoid& ob,
                      const Eigen::Vector3d& velocity, int samples) {
  double best = kUnbounded;
  for (int k = 0; k <= samples; ++k) {
    const double t = traj.t0() + traj.duration() * k / samples;
    Superellipsoid there = ob;
    there.motion = ObstacleMotion{};
    there.center = ob.center + velocity * t;
    best = std::min(best, signed_distance(nominal_surface(there), traj.jet<0>(t).col(0)));
  }
  return best;
}

TEST(MovingObstacles, OfflinePlanIsVerifiedAtTheObstaclesTruePositions) {
  const PlanningProblem p = fqt::crossing_problem(true);
  const PlanResult r = plan(p, PlannerOptions::every_row());
  ASSERT_EQ(r.status, PlanStatus::kVerified) << r.message;
  const Eigen::Vector3d v = fqt::crossing_velocity();
  const double clearance = true_clearance(r.trajectory.bspline(), p.obstacles[0], v, 20000);
  // the constraint (margin included) holds on the planner's dense grid with the obstacle where
  // it truly is at each grid time (centre computed here)
  const std::vector<double> grid =
      dense_grid(cgl(p.collocation.points), p.verify.points_per_interval);
  double worst = kUnbounded;
  for (const double tau : grid) {
    const double t = 0.5 * (tau + 1.0) * p.horizon.duration;
    Superellipsoid there = p.obstacles[0];
    there.motion = ObstacleMotion{};
    there.center = p.obstacles[0].center + v * t;
    const Eigen::Vector3d q = r.trajectory.bspline().jet<0>(t).col(0);
    worst = std::min(worst, level_set<PowerMethod::kStdPow>(
                                constraint_surface(there, p.safety_margin), q[0], q[1], q[2]));
  }
  EXPECT_GT(worst, -p.verify.tolerance);
  // the clearance report is the Euclidean distance at the true positions: the fine grid's up
  // to its spacing. Between the dense points the path may cut a chord of the inflated surface
  // (here 5e-5 m of the 0.1 m margin), so the nominal surface stays well clear.
  EXPECT_NEAR(r.verification.min_obstacle_clearance, clearance, 1e-6);
  EXPECT_GT(clearance, 0.09);
  // the plan made for the obstacle standing where it starts crosses the moving one
  const PlanResult frozen = plan(fqt::crossing_problem(false), PlannerOptions::every_row());
  ASSERT_EQ(frozen.status, PlanStatus::kVerified) << frozen.message;
  EXPECT_LT(true_clearance(frozen.trajectory.bspline(), p.obstacles[0], v, 20000), 0.0);
}

TEST(MovingObstacles, PathAndConstantVelocityPlanTheSame) {
  PlanningProblem a = fqt::crossing_problem(true), b = fqt::crossing_problem(true);
  const Eigen::Vector3d v = fqt::crossing_velocity();
  b.obstacles[0].motion = ObstacleMotion::along([v](double t) {
    ObstaclePathSample s;
    s.displacement = v * t;
    s.velocity = v;
    return s;
  });
  const PlanResult ra = plan(a), rb = plan(b);
  ASSERT_EQ(ra.status, PlanStatus::kVerified) << ra.message;
  ASSERT_EQ(rb.status, PlanStatus::kVerified) << rb.message;
  EXPECT_NEAR(ra.objective, rb.objective, 1e-9 * std::abs(ra.objective));
}

TEST(MovingObstacles, AStandingMotionPlansBitForBitAsAStaticObstacle) {
  // zero velocity: the same NLP, rows and report as the static obstacle (the moving code paths
  // change nothing for an obstacle that does not move), with a fixed and a free horizon
  for (const bool free : {false, true}) {
    PlanningProblem still = fqt::random_planning_problem(61), standing = still;
    still.horizon.free = standing.horizon.free = free;
    for (Superellipsoid& ob : standing.obstacles) {
      ob.motion = ObstacleMotion::constant_velocity(Eigen::Vector3d::Zero(), 0.0);
    }
    const PlanResult a = plan(still), b = plan(standing);
    ASSERT_EQ(a.status, b.status) << a.message << " / " << b.message;
    ASSERT_TRUE(a.has_trajectory()) << a.message;
    EXPECT_EQ(a.objective, b.objective);
    EXPECT_EQ(a.total_iterations, b.total_iterations);
    EXPECT_EQ(a.verification.min_obstacle_clearance, b.verification.min_obstacle_clearance);
    for (int ax = 0; ax < 3; ++ax) {
      EXPECT_EQ(a.trajectory.bspline().control_points(ax),
                b.trajectory.bspline().control_points(ax));
    }
  }
}

TEST(MovingObstacles, FullCollocationRefusesThemInWords) {
  PlanningProblem p = fqt::crossing_problem(true);
  p.method = PlanningMethod::kFullCollocation;
  const PlanResult r = plan(p);
  EXPECT_EQ(r.status, PlanStatus::kInvalidProblem);
  EXPECT_NE(r.message.find("moves: expected method flat"), std::string::npos) << r.message;
}

}  // namespace

// A first guess that passes through an obstacle's centre at a collocation time (a pillar on the
// straight line at its midpoint, a walker crossing it there): the logarithmic obstacle row is
// log(0) = -inf at the centre, so the row has a floor there (planning/detail/point_functions.hpp,
// kLogFloor). The row stays finite with zero derivatives at the centre and equals the plain
// log form everywhere above the floor; Ipopt plans and verifies around the obstacle, static or
// moving; NLopt's SLSQP may stay on the line (the row's gradient vanishes there) and then says so
// with a finite violation instead of an invalid number.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "flatquad/geometry/distance.hpp"
#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/planning/detail/point_functions.hpp"
#include "flatquad/planning/planner.hpp"

namespace {

using namespace flatquad;

// (0, 0, 1) -> (5, 11, 1) in 5 s, 25 CGL points (the middle one at t = 2.5 s), a cylinder whose
// centre is at the line's midpoint (2.5, 5.5, 1) at t = 2.5 s.
PlanningProblem through_the_centre(bool moving, const std::string& solver) {
  PlanningProblem p;
  p.name = "through-the-centre";
  p.horizon.duration = 5.0;
  p.start.position = {0, 0, 1};
  p.goal.position = {5, 11, 1};
  p.collocation.points = 25;
  Superellipsoid ob;
  ob.name = "walker";
  ob.center = {2.5, 5.5, 1.0};
  ob.semi_axes = {0.5, 0.5, 3.0};
  ob.exponents = {2, 2, 10};
  if (moving) ob.motion = ObstacleMotion::constant_velocity({0.7283, -0.3311, 0.0}, 2.5);
  p.obstacles = {ob};
  p.safety_margin = SafetyMargin{0.2, SafetyMarginKind::kDistance};
  p.solver.name = solver;
  return p;
}

TEST(GuessThroughTheCentre, TheLogRowIsFiniteWithZeroDerivativesAtTheCentre) {
  const PlanningProblem p = through_the_centre(false, "ipopt");
  PointFunction f;
  for (const ConstraintFamily& fam : constraint_families(p)) {
    if (fam.kind == ConstraintFamilyKind::kObstacle) f = fam.function;
  }
  ASSERT_EQ(f.kind, PointFunctionKind::kObstacle);
  f.logarithmic = true;
  using D = autodiff::Dual2<3>;
  const Eigen::Vector3d c = p.obstacles[0].center;
  const D at_centre[3] = {D::variable(c[0], 0), D::variable(c[1], 1), D::variable(c[2], 2)};
  const D v = evaluate_point_function(f, at_centre, p.vehicle);
  EXPECT_EQ(v.v, std::log(kLogFloor));
  for (double g : v.g) EXPECT_EQ(g, 0.0);
  for (double h : v.h) EXPECT_EQ(h, 0.0);
  // above the floor: the plain log form, log(L) - log(level) with L = level set + level
  for (const double offset : {1e-3, 0.1, 0.4, 2.0}) {
    const double e[3] = {c[0] + offset, c[1] - 0.5 * offset, c[2]};
    PointFunction plain = f;
    plain.logarithmic = false;
    const double h = evaluate_point_function(plain, e, p.vehicle);
    EXPECT_DOUBLE_EQ(evaluate_point_function(f, e, p.vehicle),
                     std::log(h + f.surface.level) - std::log(f.surface.level))
        << offset;
  }
}

TEST(GuessThroughTheCentre, ThePlannerGoesAroundAStaticOrMovingObstacle) {
  for (const bool moving : {false, true}) {
    for (const char* solver : {"ipopt", "nlopt"}) {
      const PlanningProblem p = through_the_centre(moving, solver);
      const PlanResult r = plan(p);
      if (std::string(solver) == "nlopt") {
        // the row's gradient vanishes at the centre and nearly so at its neighbours: SLSQP (no
        // perturbation of its own) may stay on the line; it says so, with a finite violation
        if (r.status != PlanStatus::kVerified) {
          EXPECT_EQ(r.status, PlanStatus::kSolverFailed);
          EXPECT_NE(r.message.find("violated"), std::string::npos) << r.message;
          continue;
        }
      }
      ASSERT_EQ(r.status, PlanStatus::kVerified)
          << (moving ? "moving, " : "static, ") << solver << ": " << r.message;
      // an independent check: the plan's distance to the walker where it is, on a fine grid
      const FlatTrajectory& traj = r.trajectory.bspline();
      double clearance = 1e9;
      for (int i = 0; i <= 5000; ++i) {
        const double t = 5.0 * i / 5000;
        clearance = std::min(clearance, signed_distance(nominal_surface(p.obstacles[0].at(t)),
                                                        traj.jet<0>(t).col(0)));
      }
      EXPECT_GT(clearance, 0.19) << (moving ? "moving, " : "static, ") << solver;
    }
  }
}

}  // namespace

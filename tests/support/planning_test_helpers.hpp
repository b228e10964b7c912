// Helpers shared by the planning and solver tests: a random planning problem that exercises every
// constraint family and a free horizon, a crossing with a moving obstacle, and independent dense
// checks of a trajectory. The finite-difference twin of an nlp::Problem's derivatives is
// derivative_check.hpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flatquad/geometry/distance.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"

namespace flatquad::testing {

/// A random problem: random boundary states (moving, tilted, rotating), random obstacles off the
/// straight line's ends, attitude/thrust/torque/rate/speed bounds, free horizon, effort cost.
inline PlanningProblem random_planning_problem(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PlanningProblem p;
  p.name = "random-" + std::to_string(seed);
  p.horizon.free = true;
  p.horizon.duration = 5.0;
  p.horizon.min = 2.0;
  p.horizon.max = 12.0;
  p.cost.kind = CostKind::kMinEffort;
  p.cost.effort_quadrature_points = 8;
  p.spline = SplineSpec{2, 7, 5};
  p.collocation.points = 9;
  p.start.position = Eigen::Vector3d(1.0 + 0.5 * u(rng), 1.0 + 0.5 * u(rng), 2.0 + 0.5 * u(rng));
  p.goal.position = Eigen::Vector3d(6.0 + 0.5 * u(rng), 8.0 + 0.5 * u(rng), 3.0 + 0.5 * u(rng));
  for (BoundaryState* s : {&p.start, &p.goal}) {
    s->velocity = 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    s->pitch = 0.2 * u(rng);
    s->roll = 0.2 * u(rng);
    s->pitch_rate = 0.3 * u(rng);
    s->roll_rate = 0.3 * u(rng);
  }
  p.bounds.position_min = Eigen::Vector3d(-5, -5, -5);
  p.bounds.position_max = Eigen::Vector3d(15, 15, 15);
  p.bounds.pitch = Interval{-1.2, 1.2};
  p.bounds.roll = Interval{-1.2, 1.2};
  p.bounds.thrust = Interval{1.0, 15.0};
  p.bounds.pitch_torque = Interval{-0.5, 0.5};
  p.bounds.roll_torque = Interval{-0.5, 0.5};
  p.bounds.pitch_rate = Interval{-4.0, 4.0};
  p.bounds.roll_rate = Interval{-4.0, 4.0};
  p.bounds.max_speed = 8.0;
  for (int i = 0; i < 3; ++i) {
    Superellipsoid ob;
    ob.name = "random " + std::to_string(i + 1);
    const double s = 0.25 + 0.5 * i;  // along the line, away from its ends
    ob.center = p.start.position + s * (p.goal.position - p.start.position) +
                Eigen::Vector3d(u(rng), u(rng), 0.5 * u(rng));
    ob.semi_axes = Eigen::Vector3d(0.6 + 0.3 * u(rng), 0.6 + 0.3 * u(rng), 1.0 + 0.5 * u(rng));
    ob.exponents = Eigen::Vector3d(2.0 + 2.0 * std::floor(2.0 + 2.0 * u(rng)), 2.0,
                                   4.0 + 2.0 * std::floor(1.5 + 1.5 * u(rng)));
    p.obstacles.push_back(ob);
  }
  p.safety_margin = SafetyMargin{0.1, SafetyMarginKind::kDistance};
  return p;
}

/// The crossing obstacle's velocity [m/s] (crossing_problem).
inline Eigen::Vector3d crossing_velocity() { return {0.7283, -0.3310, 0.0}; }

/// A crossing: the vehicle flies (0, 0, 1) -> (5, 11, 1) in 5 s; a cylinder (radius 0.5 m, margin
/// 0.1 m) crosses the straight line at its midpoint at t = 2.5 s when `moving`, and stands at its
/// t = 0 position otherwise.
inline PlanningProblem crossing_problem(bool moving, const std::string& solver = "ipopt") {
  PlanningProblem p;
  p.name = "crossing";
  p.horizon.duration = 5.0;
  p.start.position = {0, 0, 1};
  p.goal.position = {5, 11, 1};
  Superellipsoid ob;
  ob.name = "crosser";
  ob.center = {0.6793, 6.3276, 1.0};
  ob.semi_axes = {0.5, 0.5, 3.0};
  ob.exponents = {2, 2, 10};
  if (moving) ob.motion = ObstacleMotion::constant_velocity(crossing_velocity(), 0.0);
  p.obstacles.push_back(ob);
  p.safety_margin = SafetyMargin{0.1, SafetyMarginKind::kDistance};
  p.solver.name = solver;
  return p;
}

/// Largest violation of every obstacle's constraint (20) (margin included, level-set units)
/// over `samples` uniform times, computed directly from FlatTrajectory::jet and
/// level_set<PowerMethod::kStdPow> (independent of verification.hpp).
inline double worst_obstacle_violation(const PlanningProblem& p, const FlatTrajectory& traj,
                                       int samples, double* depth_m = nullptr) {
  double worst = -std::numeric_limits<double>::infinity();
  if (depth_m) *depth_m = 0.0;
  for (const Superellipsoid& ob : p.obstacles) {
    const ConstraintSurface s = constraint_surface(ob, p.safety_margin);
    for (int k = 0; k <= samples; ++k) {
      const double t = traj.t0() + traj.duration() * k / samples;
      const Eigen::Vector3d q = traj.jet<0>(t).col(0);
      const double v = -level_set<PowerMethod::kStdPow>(s, q[0], q[1], q[2]);
      if (v > worst) worst = v;
      if (depth_m && v > 0.0) *depth_m = std::max(*depth_m, -signed_distance(s, q));
    }
  }
  return worst;
}

}  // namespace flatquad::testing

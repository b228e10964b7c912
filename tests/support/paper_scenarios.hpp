// The paper's planning scenarios (Abadi et al. 2019, Sec. 7) as PlanningProblem builders, shared
// by the planning, baseline, control, CLI and benchmark tests.
//
// paper_simulation_1() is the paper's Simulation 1 exactly: AR-Drone parameters, X(0) = 0,
// X(5) = [5, 0, 11, 0, 0, ...] (position (5, 11, 0) at rest, level), boxes (100)-(104), the six
// obstacles (105)-(110) with the level-set margin R_s = 0.1 of (111)-(116), one B-spline interval
// of order 12 with smoothness 11 (36 variables), 25 Chebyshev-Gauss-Lobatto points, minimum jerk
// (21) read as the third derivative (ERRATA item 26).
//
// The paper's Simulation 2 keeps everything and changes the cost. Minimum time (117) needs bounds
// on what the vehicle can do, or the optimal horizon shrinks towards zero; the paper does not give
// them, so paper_simulation_2_min_time() states the ones used here (thrust, torques, body rates).
// Minimum effort (118) is well posed on the fixed 5 s horizon as it stands.
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/planning/planning_problem.hpp"

namespace flatquad::testing {

inline Superellipsoid make_obstacle(const std::string& name, const Eigen::Vector3d& center,
                                    const Eigen::Vector3d& semi_axes,
                                    const Eigen::Vector3d& exponents) {
  Superellipsoid ob;
  ob.name = name;
  ob.center = center;
  ob.semi_axes = semi_axes;
  ob.exponents = exponents;
  return ob;
}

/// The three blocks (105)-(107) and three cylinders (108)-(110), in that order.
inline std::vector<Superellipsoid> paper_obstacles() {
  const Eigen::Vector3d block_axes(2.0, 1.0, 5.0), block_exp(10.0, 10.0, 10.0);
  const Eigen::Vector3d cyl_axes(0.9, 0.9, 5.0), cyl_exp(2.0, 2.0, 10.0);
  return {
      make_obstacle("block 1 (105)", {2.0, 7.0, 5.0}, block_axes, block_exp),
      make_obstacle("block 2 (106)", {8.0, 7.0, 5.0}, block_axes, block_exp),
      make_obstacle("block 3 (107)", {7.0, 3.0, 5.0}, block_axes, block_exp),
      make_obstacle("cylinder 1 (108)", {2.0, 3.0, 5.0}, cyl_axes, cyl_exp),
      make_obstacle("cylinder 2 (109)", {5.0, 9.0, 5.0}, cyl_axes, cyl_exp),
      make_obstacle("cylinder 3 (110)", {3.0, 10.0, 5.0}, cyl_axes, cyl_exp),
  };
}

/// Paper Simulation 1 (Sec. 7.1), minimum jerk, fixed horizon 5 s.
inline PlanningProblem paper_simulation_1() {
  PlanningProblem p;
  p.name = "paper-simulation-1";
  p.vehicle = VehicleParameters{};  // M = 0.5 kg, Ix = Iy = 0.002 kg m^2, l = 0.2 m, g = 9.81
  p.t0 = 0.0;
  p.horizon.free = false;
  p.horizon.duration = 5.0;
  p.cost.kind = CostKind::kMinDerivative;
  p.cost.derivative_order = 3;  // jerk, (21) with ERRATA item 26
  p.spline = SplineSpec{1, 12, 11};
  p.collocation = CollocationSpec{25, NodeDistribution::kChebyshevGaussLobatto};
  p.start = BoundaryState{};  // X(0) = 0
  p.goal = BoundaryState{};
  p.goal.position = Eigen::Vector3d(5.0, 11.0, 0.0);       // X(5) = [5, 0, 11, 0, 0, 0, 0, 0, 0, 0]
  p.bounds.position_min = Eigen::Vector3d(0.0, 0.0, 0.0);  // (100)-(102)
  p.bounds.position_max = Eigen::Vector3d(10.0, 15.0, 10.0);
  const double half_pi = 0.5 * std::acos(-1.0);
  p.bounds.pitch = Interval{-half_pi, half_pi};  // (103)
  p.bounds.roll = Interval{-half_pi, half_pi};   // (104)
  p.obstacles = paper_obstacles();
  p.safety_margin = SafetyMargin{0.1, SafetyMarginKind::kLevelSet};  // (111)-(116)
  p.method = PlanningMethod::kFlat;
  p.solver.name = "ipopt";
  p.solver.tolerance = 1e-8;
  p.solver.max_iterations = 500;
  return p;
}

/// Paper Simulation 2, minimum time (117): the horizon is free in [1, 20] s (initial guess 5 s).
/// Bounds that make it well posed (not in the paper, which reports tf = 4.5 s): thrust
/// u1 in [0, 10] N (thrust-to-weight about 2), torques |u2|, |u3| <= 0.1 N m (angular
/// accelerations up to 10 rad/s^2) and body rates |theta'|, |phi'| <= 3 rad/s.
inline PlanningProblem paper_simulation_2_min_time() {
  PlanningProblem p = paper_simulation_1();
  p.name = "paper-simulation-2-min-time";
  p.cost.kind = CostKind::kMinTime;
  p.horizon.free = true;
  p.horizon.duration = 5.0;
  p.horizon.min = 1.0;
  p.horizon.max = 20.0;
  p.bounds.thrust = Interval{0.0, 10.0};
  p.bounds.pitch_torque = Interval{-0.1, 0.1};
  p.bounds.roll_torque = Interval{-0.1, 0.1};
  p.bounds.pitch_rate = Interval{-3.0, 3.0};
  p.bounds.roll_rate = Interval{-3.0, 3.0};
  return p;
}

/// Paper Simulation 2, minimum control effort (118) with weights (4, 1, 1), fixed horizon 5 s.
inline PlanningProblem paper_simulation_2_min_effort() {
  PlanningProblem p = paper_simulation_1();
  p.name = "paper-simulation-2-min-effort";
  p.cost.kind = CostKind::kMinEffort;
  p.cost.effort_weights = Eigen::Vector3d(4.0, 1.0, 1.0);
  return p;
}

}  // namespace flatquad::testing

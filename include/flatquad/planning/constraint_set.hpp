// The constraints a PlanningProblem implies, as point functions with bounds: the boundary
// conditions (12)-(13) mapped to the flat outputs (docs/planner.md (B1)-(B6)) and the inequality
// families (14)-(20) plus the lift and optional vehicle bounds.
//
// The NLP imposes the families at constraint sites (a family at a normalized time tau);
// verification evaluates the same families on the dense grid. Both read them from here.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flatquad/core/error.hpp"
#include "flatquad/planning/detail/point_functions.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/spline/bspline.hpp"
#include "flatquad/spline/knot_vector.hpp"

namespace flatquad {

enum class ConstraintFamilyKind {
  kObstacle,     ///< eq. (20), one family per obstacle
  kLift,         ///< g + z'' >= min_lift_acceleration, always
  kPitch,        ///< (17), only when tighter than +-90 deg
  kRoll,         ///< (18), only when tighter than +-90 deg
  kThrust,       ///< u1 in [min, max]
  kPitchTorque,  ///< u2 in [min, max]
  kRollTorque,   ///< u3 in [min, max]
  kPitchRate,    ///< theta' in [min, max]
  kRollRate,     ///< phi' in [min, max]
  kSpeed,        ///< |v| <= max_speed (imposed on the square)
  kPosition,     ///< (14)-(16), one family per bounded axis
};

/// One inequality family: lower <= function(jet(t)) <= upper at every instant.
struct ConstraintFamily {
  ConstraintFamilyKind kind = ConstraintFamilyKind::kLift;
  int index = 0;     ///< obstacle number (kObstacle) or axis (kPosition)
  std::string name;  ///< for reports: "obstacle block 1 (105)", "thrust", "position z", ...
  PointFunction function;
  double lower = -kUnbounded;
  double upper = kUnbounded;
  /// kSpeed: the function is |v|^2 and reports take the square root, so violations are in m/s.
  bool squared = false;
  /// kPosition with PositionBoundMode::kControlPoints: imposed as bounds on the control points
  /// (convex hull), so no rows by default.
  bool on_control_points = false;
};

/// One equality at an end: function(jet(tau)) == value, tau = -1 (start) or +1 (goal).
struct BoundaryCondition {
  std::string name;
  double tau = -1.0;
  PointFunction function;
  double value = 0.0;
};

/// Every inequality family the problem implies (docs/planner.md, "Constraints").
inline std::vector<ConstraintFamily> constraint_families(const PlanningProblem& p) {
  std::vector<ConstraintFamily> out;
  const double half_pi = 0.5 * std::acos(-1.0);
  for (std::size_t i = 0; i < p.obstacles.size(); ++i) {
    ConstraintFamily f;
    f.kind = ConstraintFamilyKind::kObstacle;
    f.index = static_cast<int>(i);
    f.name =
        "obstacle " + (p.obstacles[i].name.empty() ? std::to_string(i + 1) : p.obstacles[i].name);
    f.function = PointFunction::obstacle(constraint_surface(p.obstacles[i], p.safety_margin));
    f.lower = 0.0;
    out.push_back(f);
  }
  {
    ConstraintFamily f;
    f.kind = ConstraintFamilyKind::kLift;
    f.name = "lift (g + z'')";
    f.function = PointFunction::of_kind(PointFunctionKind::kLift);
    f.lower = p.bounds.min_lift_acceleration;
    out.push_back(f);
  }
  auto add_interval = [&out](ConstraintFamilyKind kind, const char* name, PointFunctionKind fk,
                             double lower, double upper) {
    if (!(lower > -kUnbounded) && !(upper < kUnbounded)) return;
    ConstraintFamily f;
    f.kind = kind;
    f.name = name;
    f.function = PointFunction::of_kind(fk);
    f.lower = lower;
    f.upper = upper;
    out.push_back(f);
  };
  // Attitude: (F1)-(F2) give |theta|, |phi| < 90 deg whenever g + z'' > 0, so bounds at or
  // beyond +-90 deg can never bind and are not imposed.
  auto attitude = [half_pi](const Interval& in, double* lower, double* upper) {
    *lower = in.min > -half_pi ? in.min : -kUnbounded;
    *upper = in.max < half_pi ? in.max : kUnbounded;
  };
  double lo = 0.0, hi = 0.0;
  attitude(p.bounds.pitch, &lo, &hi);
  add_interval(ConstraintFamilyKind::kPitch, "pitch", PointFunctionKind::kPitch, lo, hi);
  attitude(p.bounds.roll, &lo, &hi);
  add_interval(ConstraintFamilyKind::kRoll, "roll", PointFunctionKind::kRoll, lo, hi);
  // u1 = M |(x'', y'', z'' + g)| > 0 always: a lower bound <= 0 is vacuous.
  add_interval(ConstraintFamilyKind::kThrust, "thrust", PointFunctionKind::kThrust,
               p.bounds.thrust.min > 0.0 ? p.bounds.thrust.min : -kUnbounded, p.bounds.thrust.max);
  add_interval(ConstraintFamilyKind::kPitchTorque, "pitch torque", PointFunctionKind::kPitchTorque,
               p.bounds.pitch_torque.min, p.bounds.pitch_torque.max);
  add_interval(ConstraintFamilyKind::kRollTorque, "roll torque", PointFunctionKind::kRollTorque,
               p.bounds.roll_torque.min, p.bounds.roll_torque.max);
  add_interval(ConstraintFamilyKind::kPitchRate, "pitch rate", PointFunctionKind::kPitchRate,
               p.bounds.pitch_rate.min, p.bounds.pitch_rate.max);
  add_interval(ConstraintFamilyKind::kRollRate, "roll rate", PointFunctionKind::kRollRate,
               p.bounds.roll_rate.min, p.bounds.roll_rate.max);
  if (p.bounds.max_speed < kUnbounded) {
    ConstraintFamily f;
    f.kind = ConstraintFamilyKind::kSpeed;
    f.name = "speed";
    f.function = PointFunction::of_kind(PointFunctionKind::kSpeedSquared);
    f.upper = p.bounds.max_speed * p.bounds.max_speed;
    f.squared = true;
    out.push_back(f);
  }
  // The position box (14)-(16) is always a family (verification checks it on the dense grid);
  // with PositionBoundMode::kControlPoints the planner imposes it through variable bounds on
  // the control points instead of rows, and adds rows only where refinement needs them.
  {
    static const char* const kNames[3] = {"position x", "position y", "position z"};
    for (int a = 0; a < 3; ++a) {
      const double lower = p.bounds.position_min[a], upper = p.bounds.position_max[a];
      if (!(lower > -kUnbounded) && !(upper < kUnbounded)) continue;
      ConstraintFamily f;
      f.kind = ConstraintFamilyKind::kPosition;
      f.index = a;
      f.name = kNames[a];
      f.function = PointFunction::linear({{JetEntry{a, 0}, 1.0}});
      f.lower = lower;
      f.upper = upper;
      f.on_control_points = p.bounds.position_mode == PositionBoundMode::kControlPoints;
      out.push_back(f);
    }
  }
  return out;
}

/// The boundary conditions (12)-(13) on the flat outputs, (B1)-(B6) of docs/planner.md, at one
/// end. With v3 = z'' and v3' = z''', the quasi-static map (Q1)-(Q4) makes the attitude and rate
/// conditions linear in the jet:
///   (B1) F = p                     (B2) F' = v
///   (B3) x'' - tan(th) z'' = g tan(th)
///   (B4) x''' - tan(th) z''' - (th'/cos^2 th) z'' = g th'/cos^2 th
///   (B5) y'' + (tan(ph)/cos th) z'' = -g tan(ph)/cos th
///   (B6) y''' + (tan(ph)/cos th) z''' + K z'' = -g K,
///        K = ph'/(cos^2 ph cos th) + tan(ph) sin(th) th'/cos^2 th
/// z'' and z''' stay free (the paper's Simulation 1 fixes F..F''' of x, y and F, F' of z).
inline std::vector<BoundaryCondition> boundary_conditions(const BoundaryState& s, double tau,
                                                          double gravity, const char* end) {
  const double half_pi = 0.5 * std::acos(-1.0);
  const std::string where(end);
  require(std::isfinite(s.pitch) && std::abs(s.pitch) < half_pi && std::isfinite(s.roll) &&
              std::abs(s.roll) < half_pi,
          where + " attitude: expected |pitch|, |roll| < 90 deg, got pitch = " +
              std::to_string(s.pitch) + " rad, roll = " + std::to_string(s.roll) + " rad");
  require(s.position.allFinite() && s.velocity.allFinite() && std::isfinite(s.pitch_rate) &&
              std::isfinite(s.roll_rate),
          where + " state: expected finite numbers");
  std::vector<BoundaryCondition> out;
  static const char* const kAxis[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    out.push_back({where + " position " + kAxis[a], tau,
                   PointFunction::linear({{JetEntry{a, 0}, 1.0}}), s.position[a]});
  }
  for (int a = 0; a < 3; ++a) {
    out.push_back({where + " velocity " + kAxis[a], tau,
                   PointFunction::linear({{JetEntry{a, 1}, 1.0}}), s.velocity[a]});
  }
  const double g = gravity;
  const double cth = std::cos(s.pitch), sth = std::sin(s.pitch), tth = std::tan(s.pitch);
  const double cph = std::cos(s.roll), tph = std::tan(s.roll);
  const double thd = s.pitch_rate, phd = s.roll_rate;
  const double a4 = thd / (cth * cth);
  out.push_back({where + " pitch (x'')", tau,
                 PointFunction::linear({{JetEntry{0, 2}, 1.0}, {JetEntry{2, 2}, -tth}}), g * tth});
  out.push_back({where + " pitch rate (x''')", tau,
                 PointFunction::linear(
                     {{JetEntry{0, 3}, 1.0}, {JetEntry{2, 3}, -tth}, {JetEntry{2, 2}, -a4}}),
                 g * a4});
  const double h = tph / cth;
  const double k = phd / (cph * cph * cth) + tph * sth * thd / (cth * cth);
  out.push_back({where + " roll (y'')", tau,
                 PointFunction::linear({{JetEntry{1, 2}, 1.0}, {JetEntry{2, 2}, h}}), -g * h});
  out.push_back(
      {where + " roll rate (y''')", tau,
       PointFunction::linear({{JetEntry{1, 3}, 1.0}, {JetEntry{2, 3}, h}, {JetEntry{2, 2}, k}}),
       -g * k});
  return out;
}

/// A whole flat-output jet at one end: F_a^(k) = J(a, k) for every axis and k = 0..4 (a replan's
/// splice, PlanningProblem::start_jet and goal_jet).
inline std::vector<BoundaryCondition> jet_conditions(const FlatJet& J, double tau,
                                                     const char* end) {
  const std::string where(end);
  require(J.allFinite(), where + " jet: expected finite numbers");
  static const char* const kAxis[3] = {"x", "y", "z"};
  std::vector<BoundaryCondition> out;
  for (int k = 0; k <= 4; ++k) {
    for (int a = 0; a < 3; ++a) {
      out.push_back({where + " jet " + kAxis[a] + " derivative " + std::to_string(k), tau,
                     PointFunction::linear({{JetEntry{a, k}, 1.0}}), J(a, k)});
    }
  }
  return out;
}

/// Both ends: X(t0) at tau = -1 and X(tf) at tau = +1 (or the whole jets when given).
inline std::vector<BoundaryCondition> boundary_conditions(const PlanningProblem& p) {
  std::vector<BoundaryCondition> out =
      p.start_jet ? jet_conditions(*p.start_jet, -1.0, "start")
                  : boundary_conditions(p.start, -1.0, p.vehicle.gravity, "start");
  const std::vector<BoundaryCondition> goal =
      p.goal_jet ? jet_conditions(*p.goal_jet, 1.0, "goal")
                 : boundary_conditions(p.goal, 1.0, p.vehicle.gravity, "goal");
  out.insert(out.end(), goal.begin(), goal.end());
  return out;
}

/// Boundary conditions as linear equations C alpha = d in the control points
/// alpha = [alpha_x, alpha_y, alpha_z] of `knots` on horizon `duration` (the k-th time
/// derivative is c^k d^k/dtau^k, c = 2 / duration, (34)).
struct BoundaryEquations {
  Eigen::MatrixXd C;
  Eigen::VectorXd d;
};

inline BoundaryEquations boundary_equations(const std::vector<BoundaryCondition>& bcs,
                                            const KnotVector& knots, double duration) {
  const int nc = knots.num_control_points(), r = knots.order();
  const int m = static_cast<int>(bcs.size());
  BoundaryEquations eq{Eigen::MatrixXd::Zero(m, 3 * nc), Eigen::VectorXd(m)};
  const double c = 2.0 / duration;
  std::array<double, 5 * kMaxSplineOrder> b{};
  for (int i = 0; i < m; ++i) {
    const BoundaryCondition& bc = bcs[static_cast<std::size_t>(i)];
    const int first = basis_derivatives(knots, bc.tau, 4, b.data());
    for (int t = 0; t < bc.function.linear_terms; ++t) {
      const JetEntry& e = bc.function.linear_entries[static_cast<std::size_t>(t)];
      const double coefficient =
          bc.function.linear_coefficients[static_cast<std::size_t>(t)] * std::pow(c, e.order);
      for (int j = 0; j < r; ++j) {
        eq.C(i, e.axis * nc + first + j) +=
            coefficient * b[static_cast<std::size_t>(e.order * r + j)];
      }
    }
    eq.d[i] = bc.value;
  }
  return eq;
}

}  // namespace flatquad

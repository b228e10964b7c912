// PlanningProblem: everything the planner needs to know, in SI units and radians.
//
// The scenario loader (src/cli) fills it from YAML (docs/scenario.md); C++ users fill it directly.
// Equation numbers refer to the paper; docs/planner.md states the NLP built from it.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flatquad/core/vehicle.hpp"
#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/nlp/problem.hpp"
#include "flatquad/spline/collocation.hpp"

namespace flatquad {

inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();

/// A closed interval [min, max]; an infinite end means no bound on that side.
struct Interval {
  double min = -kUnbounded;
  double max = kUnbounded;
  bool bounded() const { return min > -kUnbounded || max < kUnbounded; }
};

/// Full boundary state X(t0) or X(tf) of eqs. (12)-(13). Attitude in radians.
struct BoundaryState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< [m/s]
  double pitch = 0.0;                                  ///< theta [rad]
  double roll = 0.0;                                   ///< phi [rad]
  double pitch_rate = 0.0;                             ///< theta' [rad/s]
  double roll_rate = 0.0;                              ///< phi' [rad/s]
};

enum class CostKind {
  kMinDerivative,  ///< integral of |F^(k)|^2, k = derivative_order: 2 accel, 3 jerk (21), 4 snap
  kMinTime,        ///< tf - t0, eq. (117)
  kMinEffort,      ///< integral of w1 u1^2 + w2 u2^2 + w3 u3^2, eq. (118)
};

struct CostSpec {
  CostKind kind = CostKind::kMinDerivative;
  int derivative_order = 3;  ///< for kMinDerivative: 2, 3 (jerk, the paper's (21)) or 4
  Eigen::Vector3d effort_weights = Eigen::Vector3d(4.0, 1.0, 1.0);  ///< (w1, w2, w3) of (118)
  /// Gauss-Legendre points per knot interval for the effort integral (kMinEffort).
  int effort_quadrature_points = 24;
};

/// Fixed horizon, or a free one between bounds (minimum time).
struct HorizonSpec {
  bool free = false;
  double duration = 5.0;  ///< fixed tf - t0 [s], or the initial guess when free
  double min = 0.1;       ///< when free [s]
  double max = 100.0;     ///< when free [s]
};

struct SplineSpec {
  int intervals = 1;    ///< N
  int order = 12;       ///< r (degree r - 1)
  int smoothness = 11;  ///< s: C^(s-1) at interior breakpoints
};

struct CollocationSpec {
  int points = 25;
  NodeDistribution nodes = NodeDistribution::kChebyshevGaussLobatto;
};

/// How the position box (14)-(16) is imposed.
enum class PositionBoundMode {
  /// On the B-spline control points, as variable bounds: by the convex-hull property the box then
  /// holds at every instant, not only at collocation points (conservative).
  kControlPoints,
  /// On the positions at the collocation points, as the paper does (verified on the dense grid).
  kCollocationPoints,
};

struct BoundsSpec {
  Eigen::Vector3d position_min = Eigen::Vector3d::Constant(-kUnbounded);  ///< (14)-(16) [m]
  Eigen::Vector3d position_max = Eigen::Vector3d::Constant(kUnbounded);
  PositionBoundMode position_mode = PositionBoundMode::kControlPoints;
  Interval pitch;                 ///< theta (17) [rad]
  Interval roll;                  ///< phi (18) [rad]
  Interval thrust;                ///< u1 [N]
  Interval pitch_torque;          ///< u2 [N m]
  Interval roll_torque;           ///< u3 [N m]
  Interval pitch_rate;            ///< theta' [rad/s]
  Interval roll_rate;             ///< phi' [rad/s]
  double max_speed = kUnbounded;  ///< |(x', y', z')| [m/s]
  /// g + z'' >= this [m/s^2]: the thrust points up. The attitude bounds cannot express this
  /// (atan2 never reaches +-90 deg), so it is always imposed.
  double min_lift_acceleration = 0.5;
};

enum class PlanningMethod {
  kFlat,             ///< B-spline flat outputs + collocation (the paper's method)
  kFullCollocation,  ///< 10 states + 3 inputs per node, Chebyshev pseudospectral defects
};

/// "flat" | "full_collocation", as scenario files and plan summaries spell them.
inline const char* to_string(PlanningMethod m) {
  return m == PlanningMethod::kFlat ? "flat" : "full_collocation";
}

enum class InitialGuessKind {
  kStraightLine,  ///< straight line start -> goal with a rest-to-rest minimum-jerk profile
  kWaypoints,     ///< a polyline through user waypoints, fitted by least squares
  kObstacleFree,  ///< the cost's optimum under the boundary conditions alone (a linear solve)
};

struct InitialGuessSpec {
  InitialGuessKind kind = InitialGuessKind::kStraightLine;
  std::vector<Eigen::Vector3d> waypoints;  ///< interior waypoints for kWaypoints [m]
  /// Number of extra starts that detour around obstacles (0: none). The best verified plan wins.
  int multi_start = 0;
  unsigned seed = 1;
};

enum class OnViolation { kFail, kWarn };

/// Dense-grid verification after every solve (docs/planner.md, "Verification").
struct VerifySpec {
  int points_per_interval = 100;  ///< dense points per collocation interval
  bool refine = true;             ///< add collocation points where the dense grid is violated
  int max_refinements = 8;        ///< re-solves at most
  /// Violation accepted on the dense grid, in each constraint's own units (level-set value,
  /// radians, newtons, ...). Obstacle depths are also reported in metres.
  double tolerance = 1e-6;
  OnViolation on_violation = OnViolation::kFail;
};

struct PlanningProblem {
  std::string name = "unnamed";
  VehicleParameters vehicle;
  double t0 = 0.0;  ///< start time [s]
  HorizonSpec horizon;
  CostSpec cost;
  SplineSpec spline;
  CollocationSpec collocation;
  BoundaryState start;
  BoundaryState goal;
  /// Optional: the flat outputs' whole jet at t0 (column k = k-th derivative, position to snap),
  /// imposed instead of `start`'s (B1)-(B6): a replan continues the previous reference to snap
  /// (planning/replanner.hpp). `start.position` must equal its first column.
  std::optional<FlatJet> start_jet;
  /// The same at tf instead of `goal`'s conditions (a receding window that ends on the previous
  /// reference).
  std::optional<FlatJet> goal_jet;
  BoundsSpec bounds;
  std::vector<Superellipsoid> obstacles;
  SafetyMargin safety_margin;
  PlanningMethod method = PlanningMethod::kFlat;
  InitialGuessSpec initial_guess;
  nlp::SolverOptions solver;
  VerifySpec verify;
};

}  // namespace flatquad

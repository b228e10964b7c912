// The limits of a planning problem's sizes and options: one definition, read by
// validate_planning_problem() (planning/planner.hpp), by the scenario loader (src/cli), and
// checked against docs/scenario.md by a test (tests/cli/test_documented_limits.cpp). The defaults
// are the member initializers of PlanningProblem (planning/planning_problem.hpp),
// nlp::SolverOptions (nlp/problem.hpp) and PlannerOptions (planning/planner_options.hpp).
//
// The size limits keep a problem from exhausting memory; the others are where a value stops
// meaning anything (a smoothness below 4 leaves the body rates discontinuous, an exponent above
// 100 overflows |a|^p at a distance of a few semi-axes).
#pragma once

#include <algorithm>
#include <cstddef>

#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/spline/knot_vector.hpp"

namespace flatquad::limits {

/// An integer range [min, max].
struct IntegerRange {
  long long min;
  long long max;
  bool contains(long long v) const { return v >= min && v <= max; }
};

inline constexpr IntegerRange kSplineIntervals{1, 2000};
inline constexpr IntegerRange kSplineOrder{5, kMaxSplineOrder};  ///< snap must exist
/// Smoothness s in [kMinSplineSmoothness, order - 1]: C^(s-1) at breakpoints, so attitude and
/// body rates are continuous.
inline constexpr long long kMinSplineSmoothness = 4;
/// Control points per axis N (r - s) + s: x and y carry 8 boundary conditions.
inline constexpr IntegerRange kControlPoints{8, 4000};
/// Collocation points in [max(3, N + 1), kMaxCollocationPoints].
inline constexpr long long kMaxCollocationPoints = 4000;
inline long long min_collocation_points(int intervals) {
  return std::max<long long>(3, static_cast<long long>(intervals) + 1);
}
inline constexpr IntegerRange kEffortQuadraturePoints{2, 64};
inline constexpr double kMinObstacleExponent = 2.0;  ///< twice differentiable
inline constexpr double kMaxObstacleExponent = 100.0;
inline constexpr std::size_t kMaxObstacles = 1000;
inline constexpr std::size_t kMaxWaypoints = 1000;
inline constexpr IntegerRange kMultiStart{0, 64};
inline constexpr IntegerRange kPointsPerInterval{1, 1000000};
inline constexpr IntegerRange kMaxRefinements{0, 100};
inline constexpr double kMaxHorizon = 1e5;  ///< [s]
inline constexpr IntegerRange kSolverIterations{1, 1000000};
inline constexpr IntegerRange kPrintLevel{0, 12};
/// The flat NLP's Jacobian (about 0.3 GB of values and indices) and the dense verification grid.
inline constexpr double kMaxJacobianNonzeros = 2e7;
inline constexpr double kMaxVerificationPoints = 2e7;

/// An upper estimate of the Jacobian's nonzeros of the problem's NLP (the first solve's).
inline double jacobian_nonzeros(const PlanningProblem& p) {
  const double points = p.collocation.points;
  const double obstacles = static_cast<double>(p.obstacles.size());
  if (p.method == PlanningMethod::kFlat) {
    // per collocation point: obstacles + attitude, lift, inputs, rates, speed (at most 12 rows),
    // each row touching at most 3 r control points.
    return points * (obstacles + 12.0) * 3.0 * p.spline.order;
  }
  // pseudospectral defects: 10 rows per node, each touching a whole row of the dense
  // differentiation matrix, plus the obstacle and bound rows.
  return points * (10.0 * points + 13.0 + obstacles * 3.0);
}

/// The dense verification grid's size.
inline double verification_points(const PlanningProblem& p) {
  return static_cast<double>(p.verify.points_per_interval) * (p.collocation.points - 1.0);
}

}  // namespace flatquad::limits

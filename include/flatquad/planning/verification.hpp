// Verification between collocation points (docs/planner.md, "Verification").
//
// After every solve the planner evaluates every inequality family of constraint_set.hpp on a
// dense grid (points_per_interval points in every interval between consecutive collocation
// points, both ends of the horizon included) and reports, per family and overall, the worst
// violation with its time, and for obstacles the depth in metres into the constraint surface;
// plus the smallest Euclidean clearance from the path to any nominal obstacle surface
// (planning/clearance.hpp).
//
// Jets on the grid come from a piecewise-polynomial copy of the flat trajectory
// (trajectory/piecewise_polynomial_jet.hpp); obstacle values and distances from
// geometry/superellipsoid.hpp and geometry/distance.hpp.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "flatquad/core/error.hpp"
#include "flatquad/geometry/distance.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/planning/clearance.hpp"
#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/planning/detail/point_functions.hpp"
#include "flatquad/planning/plan_result.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"
#include "flatquad/trajectory/piecewise_polynomial_jet.hpp"

namespace flatquad {

namespace detail {

// An obstacle family's value on the dense grid: evaluate_point_function() of kObstacle, bit for
// bit, with the exponents classified once (geometry/superellipsoid.hpp's LevelSet).
// A moving obstacle (geometry/obstacle_motion.hpp) is evaluated where it is at each dense time:
// the path is taken relative to the centre's displacement.
struct DenseObstacle {
  LevelSet level_set;
  bool logarithmic = false;
  const Superellipsoid* moving = nullptr;  ///< the obstacle when it moves

  explicit DenseObstacle(const PointFunction& f, const Superellipsoid* moving_obstacle = nullptr)
      : level_set(f.surface), logarithmic(f.logarithmic), moving(moving_obstacle) {}
  /// The position relative to a static obstacle at the surface's centre: p - (c(t) - centre).
  Eigen::Vector3d relative(const Eigen::Vector3d& p, double t) const {
    if (moving == nullptr) return p;
    return p - (moving->center_at(t) - level_set.surface().center);
  }
  double value(const FlatJet& J, double t = 0.0) const {  // t [s]: only a moving one reads it
    double h = 0.0;
    if (moving == nullptr) {
      h = level_set(J(0, 0), J(1, 0), J(2, 0));
    } else {
      const Eigen::Vector3d p = relative(J.col(0), t);
      h = level_set(p[0], p[1], p[2]);
    }
    if (!logarithmic) return h;
    const double level = level_set.surface().level;
    const double sum = h + level;  // the NLP row's floor near the centre (point_functions.hpp)
    if (!(sum > kLogFloor * level)) return std::log(kLogFloor);
    return std::log(sum) - std::log(level);
  }
};

}  // namespace detail

/// The dense verification grid in normalized time: points_per_interval points per interval of
/// the (sorted) collocation points, both ends included.
inline std::vector<double> dense_grid(std::vector<double> collocation_tau,
                                      int points_per_interval) {
  require(points_per_interval >= 1,
          "verify points_per_interval: expected >= 1, got " + std::to_string(points_per_interval));
  collocation_tau.push_back(-1.0);
  collocation_tau.push_back(1.0);
  std::sort(collocation_tau.begin(), collocation_tau.end());
  collocation_tau.erase(std::unique(collocation_tau.begin(), collocation_tau.end()),
                        collocation_tau.end());
  std::vector<double> grid;
  grid.reserve(collocation_tau.size() * static_cast<std::size_t>(points_per_interval) + 1);
  for (std::size_t i = 0; i + 1 < collocation_tau.size(); ++i) {
    const double a = collocation_tau[i], b = collocation_tau[i + 1];
    for (int k = 0; k < points_per_interval; ++k)
      grid.push_back(a + (b - a) * k / points_per_interval);
  }
  grid.push_back(1.0);
  return grid;
}

/// Everything the dense check finds: the report, and for refinement the grid points where each
/// family's violation has a local maximum above the tolerance.
struct DenseCheck {
  VerificationReport report;
  std::vector<std::vector<double>> violation_peaks;  ///< per family, normalized times
  std::vector<std::vector<double>> violated;         ///< per family, every violated grid point
  std::vector<Eigen::Vector3d> positions;  ///< the path at every grid point (for the clearance)
};

/// Evaluates every family on `grid` (normalized times) for any trajectory: `jet_at(tau,
/// axis_order)` returns the flat outputs' jet at normalized time tau, each axis a at least to
/// derivative order axis_order[a] (std::array<int, 3>); `to_time(tau)` gives seconds. Fills
/// `position` (the path on the grid, for the clearance) when not null. The flat planner's
/// check_dense_grid() and the full-collocation planner's check both run on this.
template <class JetAt, class ToTime>
DenseCheck check_dense_grid_on(const PlanningProblem& problem,
                               const std::vector<ConstraintFamily>& families, const JetAt& jet_at,
                               const ToTime& to_time, const std::vector<double>& grid,
                               double tolerance, std::vector<Eigen::Vector3d>* position = nullptr) {
  DenseCheck out;
  VerificationReport& rep = out.report;
  rep.grid_points = static_cast<int>(grid.size());
  rep.tolerance = tolerance;
  out.violation_peaks.assign(families.size(), {});
  out.violated.assign(families.size(), {});
  const std::size_t nf = families.size(), ng = grid.size();
  std::vector<double> violation(nf * ng, 0.0);
  std::vector<Eigen::Vector3d> positions(ng);
  bool evaluation_failed = false;
  // the highest order each axis needs, and the obstacles' fast evaluators
  std::array<int, 3> axis_order{0, 0, 0};
  std::vector<EntryList> entries;
  std::vector<detail::DenseObstacle> obstacles;
  std::vector<int> obstacle_of(nf, -1);
  for (std::size_t f = 0; f < nf; ++f) {
    const ConstraintFamily& fam = families[f];
    entries.push_back(entries_of(fam.function));
    const EntryList& list = entries.back();
    for (int i = 0; i < list.count; ++i) {
      const JetEntry& e = list.entries[static_cast<std::size_t>(i)];
      int& k = axis_order[static_cast<std::size_t>(e.axis)];
      k = std::max(k, e.order);
    }
    if (fam.function.kind == PointFunctionKind::kObstacle) {
      obstacle_of[f] = static_cast<int>(obstacles.size());
      const Superellipsoid* ob =
          fam.index >= 0 && static_cast<std::size_t>(fam.index) < problem.obstacles.size()
              ? &problem.obstacles[static_cast<std::size_t>(fam.index)]
              : nullptr;
      obstacles.emplace_back(fam.function, ob != nullptr && ob->moving() ? ob : nullptr);
    }
  }
  bool moving_obstacles = false;
  for (const detail::DenseObstacle& o : obstacles) moving_obstacles |= o.moving != nullptr;
  for (std::size_t g = 0; g < ng; ++g) {
    const FlatJet J = jet_at(grid[g], axis_order);
    positions[g] = J.col(0);
    const double time = moving_obstacles ? to_time(grid[g]) : 0.0;
    for (std::size_t f = 0; f < nf; ++f) {
      const ConstraintFamily& fam = families[f];
      double value =
          obstacle_of[f] >= 0
              ? obstacles[static_cast<std::size_t>(obstacle_of[f])].value(J, time)
              : evaluate_point_function_on_jet(fam.function, entries[f], J, problem.vehicle);
      double lower = fam.lower, upper = fam.upper;
      if (fam.squared) value = std::sqrt(std::max(0.0, value)), upper = std::sqrt(upper);
      double v = std::max(lower - value, value - upper);
      if (!std::isfinite(v)) v = std::numeric_limits<double>::infinity(), evaluation_failed = true;
      violation[f * ng + g] = v;
    }
  }
  rep.worst = ConstraintViolation{};
  rep.per_constraint.clear();
  const std::array<int, 3> full_order{4, 4, 4};
  for (std::size_t f = 0; f < nf; ++f) {
    const ConstraintFamily& fam = families[f];
    const double* v = violation.data() + f * ng;
    std::size_t worst = 0;
    for (std::size_t g = 1; g < ng; ++g) {
      if (v[g] > v[worst]) worst = g;
    }
    ConstraintViolation cv;
    cv.time = to_time(grid[worst]);
    cv.violation = v[worst];
    cv.constraint = fam.name;
    if (fam.kind != ConstraintFamilyKind::kObstacle && fam.kind != ConstraintFamilyKind::kLift) {
      const FlatJet J = jet_at(grid[worst], full_order);
      double value = evaluate_point_function_on_jet(fam.function, J, problem.vehicle);
      if (fam.squared) value = std::sqrt(std::max(0.0, value));
      const double upper = fam.squared ? std::sqrt(fam.upper) : fam.upper;
      cv.constraint += (value - upper >= fam.lower - value) ? " max" : " min";
    }
    if (fam.kind == ConstraintFamilyKind::kObstacle && v[worst] > 0.0) {
      const detail::DenseObstacle& ob = obstacles[static_cast<std::size_t>(obstacle_of[f])];
      cv.depth = std::max(
          0.0, -signed_distance(fam.function.surface, ob.relative(positions[worst], cv.time)));
    }
    rep.per_constraint.push_back(cv);
    if (cv.violation > rep.worst.violation) rep.worst = cv;
    // violation peaks for refinement
    for (std::size_t g = 0; g < ng; ++g) {
      if (!(v[g] > tolerance)) continue;
      out.violated[f].push_back(grid[g]);
      const bool left_ok = g == 0 || v[g] >= v[g - 1];
      const bool right_ok = g + 1 == ng || v[g] > v[g + 1];
      if (left_ok && right_ok) out.violation_peaks[f].push_back(grid[g]);
    }
  }
  rep.passed = !evaluation_failed && !(rep.worst.violation > tolerance);
  if (position != nullptr) *position = positions;
  out.positions = std::move(positions);
  return out;
}

/// Every stride-th point of each run of consecutive grid points in `violated` (a family's
/// DenseCheck::violated, normalized times on `grid`): emit(tau) for each. The rows refinement
/// and the replanner's predicted rows add along a violated stretch.
template <class Emit>
void for_each_stride_point(const std::vector<double>& violated, const std::vector<double>& grid,
                           int stride, const Emit& emit) {
  int previous = -2, in_run = 0;
  for (double tau : violated) {
    const int g = static_cast<int>(std::lower_bound(grid.begin(), grid.end(), tau) - grid.begin());
    in_run = (g == previous + 1) ? in_run + 1 : 0;
    previous = g;
    if (in_run % stride == 0) emit(tau);
  }
}

/// Evaluates every family on `grid` (normalized times) for `trajectory`.
inline DenseCheck check_dense_grid(const PlanningProblem& problem,
                                   const std::vector<ConstraintFamily>& families,
                                   const FlatTrajectory& trajectory,
                                   const std::vector<double>& grid, double tolerance,
                                   bool report_clearance = true) {
  const PiecewisePolynomialJet poly(trajectory);
  DenseCheck out = check_dense_grid_on(
      problem, families,
      [&poly](double tau, const std::array<int, 3>& order) { return poly.jet_at_tau(tau, order); },
      [&poly](double tau) { return poly.to_time(tau); }, grid, tolerance);
  if (report_clearance) add_obstacle_clearance(problem, poly, grid, out.positions, &out.report);
  return out;
}

/// Dense-grid verification of a trajectory against every constraint of `problem`, with the
/// collocation points given as normalized times (docs/planner.md, "Verification").
inline VerificationReport verify_trajectory(const PlanningProblem& problem,
                                            const FlatTrajectory& trajectory,
                                            const std::vector<double>& collocation_tau) {
  const std::vector<ConstraintFamily> families = constraint_families(problem);
  const std::vector<double> grid = dense_grid(collocation_tau, problem.verify.points_per_interval);
  return check_dense_grid(problem, families, trajectory, grid, problem.verify.tolerance).report;
}

}  // namespace flatquad

// PlannerOptions: how plan() works beyond the problem itself (docs/planner.md, "Options"): how
// fast, never what is verified. Every plan is checked on the dense grid whatever these say.
//
// Both methods read the same options. The full-collocation baseline honours every one that
// applies to it (screening, clearance, warm starts, a previous plan, the log, kPeaks) and refuses
// the flat-only ones (nlp, refinement strides, initial_rows) with an Error naming the field
// when they differ from their defaults.
#pragma once

#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flatquad/core/error.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/planning/flat/flat_nlp_options.hpp"
#include "flatquad/planning/plan_result.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"

namespace flatquad {

/// Where refinement adds constraint rows after a failed dense check.
enum class RefinementPoints {
  kViolatedGridPoints,  ///< points along each violated stretch of the dense grid (fast to converge)
  kPeaks,               ///< only the local maxima of the violation (fewer rows, more rounds)
};

struct PlannerOptions {
  /// Flat method: the NLP's structural options.
  FlatNlpOptions nlp;
  /// Obstacle rows only at collocation points where the current trajectory (the initial guess,
  /// then each solution) comes within this distance [m] of the obstacle's margin-inflated
  /// bounding box; infinity keeps every row, as the paper does. Rows left out are added back
  /// wherever the dense check finds a violation, so a verified plan meets every constraint
  /// either way; screening only makes the NLP smaller.
  double obstacle_screening_distance = 1.0;
  /// Lift rows (g + z'' >= min) only at collocation points where the current trajectory has
  /// g + z'' < min + g/2 (false: at every point). Verified and refined like screening.
  bool screen_lift = true;
  RefinementPoints refinement = RefinementPoints::kViolatedGridPoints;
  /// Flat method, kViolatedGridPoints: keep every stride-th point of each run of violated grid
  /// points (and every peak); 0 picks points_per_interval / 10. Obstacles use
  /// obstacle_refinement_stride.
  int refinement_stride = 0;
  int obstacle_refinement_stride = 1;
  /// Flat method [m]: when the dense check finds an obstacle violated, refinement also imposes
  /// that obstacle's rows along its whole pass: every (points_per_interval / 10)-th grid point
  /// of each stretch where the path comes within this distance of the obstacle's margin
  /// surface. Rows only at the violated points let the next solve slide the cut into the
  /// neighbouring collocation interval, round after round (docs/planner.md, Section 3). 0: off.
  double obstacle_refinement_window = 0.0;
  /// Warm-start refinement re-solves with the multipliers too (Ipopt warm_start_init_point).
  /// Off by default: on the paper's scenario a primal-only warm start (x, default barrier
  /// initialization) needs 17 iterations where the primal-dual one needs 72.
  bool warm_start_multipliers = false;
  /// Multi-start: a start whose solve ends unverified with an objective above the best verified
  /// plan of the earlier starts by more than this fraction of it (f > f_best + margin |f_best|)
  /// is not refined further (refinement only adds rows, so its objective would only grow). The
  /// plan reports the starts abandoned. Infinity refines every start to the end.
  double abandon_start_margin = 0.01;
  /// Rows predicted before the first solve: the dense check runs on each start's first guess and
  /// the first NLP also imposes rows where the guess violates a constraint (the points refinement
  /// would add). Changes how fast, never what is verified.
  bool predict_rows = false;
  /// Compute the clearance to the nominal obstacle surfaces in the report (exact distances).
  bool report_clearance = true;
  /// Warm start from a previous plan (replanning): the first start follows it, and its horizon
  /// when the horizon is free. The flat method takes its control points as they are when its
  /// spline (N, r, s) equals the problem's and ignores it otherwise.
  std::optional<FlatTrajectory> initial_trajectory;
  /// Flat method, with initial_trajectory: the rows of the previous plan's final NLP (its
  /// PlanResult::row_sites, collocation and refinement rows). The first solve imposes them too,
  /// so a replan in a world that has not changed much is verified by its first solve instead of
  /// refining again. Rows whose family index or time does not fit the problem are ignored.
  /// Changes how fast, never what is verified.
  std::vector<PlanRowSite> initial_rows;
  /// Called with one line per solve when set (progress, diagnostics).
  std::function<void(const std::string&)> log;

  /// The paper's formulation: every row at every collocation point (no screening). What a
  /// scenario file plans without a `screening` section (docs/scenario.md).
  static PlannerOptions every_row() {
    PlannerOptions o;
    o.obstacle_screening_distance = kUnbounded;
    o.screen_lift = false;
    return o;
  }
};

/// Screening: whether the obstacle row of surface s stays at a point where the current
/// trajectory is at p: p within the screening distance of the surface's bounding box (always
/// without screening).
inline bool screening_keeps_obstacle_row(const ConstraintSurface& s, const Eigen::Vector3d& p,
                                         const PlannerOptions& options) {
  if (!(options.obstacle_screening_distance < kUnbounded)) return true;
  for (int a = 0; a < 3; ++a) {
    const double half = axis_coordinate(s, a, s.level);
    if (!(std::abs(p[a] - s.center[a]) <= half + options.obstacle_screening_distance)) {
      return false;
    }
  }
  return true;
}

/// Screening: whether the lift row (g + z'' >= lower) stays at a point where the current
/// trajectory has z'' = `z_acceleration`: g + z'' < lower + g/2 (always without screen_lift).
inline bool screening_keeps_lift_row(double z_acceleration, double lower, double gravity,
                                     const PlannerOptions& options) {
  if (!options.screen_lift) return true;
  const double w = z_acceleration + gravity;
  return !(w > lower + 0.5 * gravity);
}

/// Throws Error naming the field when an option is out of its range.
inline void validate_planner_options(const PlannerOptions& o) {
  require(o.obstacle_screening_distance >= 0.0,
          "PlannerOptions::obstacle_screening_distance: expected a distance >= 0 [m] (infinity: "
          "no screening)");
  require(o.refinement_stride >= 0, "PlannerOptions::refinement_stride: expected >= 0 (0: auto)");
  require(o.obstacle_refinement_stride >= 1,
          "PlannerOptions::obstacle_refinement_stride: expected >= 1");
  require(o.obstacle_refinement_window >= 0.0 && std::isfinite(o.obstacle_refinement_window),
          "PlannerOptions::obstacle_refinement_window: expected a finite distance >= 0 [m]");
  require(o.abandon_start_margin >= 0.0,
          "PlannerOptions::abandon_start_margin: expected a fraction >= 0 (infinity: never)");
}

}  // namespace flatquad

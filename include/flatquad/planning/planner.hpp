// plan(): the planner's entry point (docs/planner.md). Builds the NLP of a PlanningProblem by
// the method it names (problem.method: the flat method of planning/flat/ or the full-collocation
// baseline of planning/full_collocation/), solves it with the backend named by
// problem.solver.name, verifies the result on the dense grid, refines the collocation where it
// is violated and re-solves warm-started, runs the multi-start detours, and returns the best
// verified plan. One driver runs both methods (planning/detail/plan_driver.hpp).
//
// Never throws: an invalid problem comes back as PlanStatus::kInvalidProblem with the reason. A
// solver failure never yields a trajectory that looks valid: PlanResult::trajectory is empty
// (the last iterate is in last_iterate and solve.x, for diagnosis only).
#pragma once

#include <cmath>
#include <functional>
#include <string>

#include "flatquad/core/compilation.hpp"
#include "flatquad/core/error.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/planning/limits.hpp"
#include "flatquad/planning/plan_result.hpp"
#include "flatquad/planning/planner_options.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/spline/knot_vector.hpp"

#if FLATQUAD_DEFINE_HEAVY
#include "flatquad/planning/detail/plan_driver.hpp"
#include "flatquad/planning/flat/flat_method.hpp"
#include "flatquad/planning/full_collocation/full_collocation_method.hpp"
#endif

namespace flatquad {

/// Throws Error when the problem is inconsistent or outside the limits of planning/limits.hpp
/// (what was expected, what came).
inline void validate_planning_problem(const PlanningProblem& p) {
  auto in = [](const limits::IntegerRange& r) {
    return "[" + std::to_string(r.min) + ", " + std::to_string(r.max) + "]";
  };
  auto require_in = [&in](const limits::IntegerRange& r, long long value, const std::string& what,
                          const std::string& why = "") {
    require(r.contains(value),
            what + ": expected an integer in " + in(r) + why + ", got " + std::to_string(value));
  };
  p.vehicle.validate();
  require(std::isfinite(p.t0), "t0: expected a finite start time");
  require_in(limits::kSplineOrder, p.spline.order, "spline order", " (snap must exist)");
  require_in({limits::kMinSplineSmoothness, p.spline.order - 1}, p.spline.smoothness,
             "spline smoothness", " (attitude and body rates continuous)");
  require_in(limits::kSplineIntervals, p.spline.intervals, "spline intervals");
  require_in(
      limits::kControlPoints,
      KnotVector::control_point_count(p.spline.intervals, p.spline.order, p.spline.smoothness),
      "spline control points per axis N (r - s) + s");
  require_in({limits::min_collocation_points(p.spline.intervals), limits::kMaxCollocationPoints},
             p.collocation.points, "collocation points");
  require_in(limits::kPointsPerInterval, p.verify.points_per_interval,
             "verify points_per_interval");
  require_in(limits::kMaxRefinements, p.verify.max_refinements, "verify max_refinements");
  require(std::isfinite(p.verify.tolerance) && p.verify.tolerance >= 0.0,
          "verify tolerance: expected a finite number >= 0");
  require(
      p.horizon.duration > 0.0 && p.horizon.duration <= limits::kMaxHorizon,
      "horizon: expected a positive duration <= 1e5 s, got " + std::to_string(p.horizon.duration));
  if (p.horizon.free) {
    require(p.horizon.min > 0.0 && p.horizon.min <= p.horizon.duration &&
                p.horizon.duration <= p.horizon.max && p.horizon.max <= limits::kMaxHorizon,
            "horizon: expected 0 < min <= initial <= max <= 1e5 s");
  }
  if (p.cost.kind == CostKind::kMinEffort) {
    require_in(limits::kEffortQuadraturePoints, p.cost.effort_quadrature_points,
               "effort quadrature points");
  }
  require_in(limits::kMultiStart, p.initial_guess.multi_start, "initial_guess multi_start");
  require(p.initial_guess.waypoints.size() <= limits::kMaxWaypoints,
          "initial_guess waypoints: expected at most " + std::to_string(limits::kMaxWaypoints));
  require(p.obstacles.size() <= limits::kMaxObstacles,
          "obstacles: expected at most " + std::to_string(limits::kMaxObstacles));
  require_in(limits::kSolverIterations, p.solver.max_iterations, "solver max_iterations");
  require(limits::jacobian_nonzeros(p) <= limits::kMaxJacobianNonzeros,
          "the NLP is too large: about " + std::to_string(limits::jacobian_nonzeros(p)) +
              " Jacobian nonzeros (limit 2e7)");
  require(limits::verification_points(p) <= limits::kMaxVerificationPoints,
          "the dense verification grid is too large: " +
              std::to_string(limits::verification_points(p)) + " points (limit 2e7)");
  for (int a = 0; a < 3; ++a) {
    require(!(p.bounds.position_min[a] > p.bounds.position_max[a]),
            "bounds position: expected min <= max on every axis");
    for (const BoundaryState* s : {&p.start, &p.goal}) {
      require(
          s->position[a] >= p.bounds.position_min[a] && s->position[a] <= p.bounds.position_max[a],
          std::string(s == &p.start ? "start" : "goal") +
              " position: expected inside the position bounds");
    }
  }
  for (std::size_t i = 0; i < p.obstacles.size(); ++i) {
    const Superellipsoid& ob = p.obstacles[i];
    require(ob.center.allFinite() && (ob.semi_axes.array() > 0.0).all() &&
                ob.semi_axes.allFinite() &&
                (ob.exponents.array() >= limits::kMinObstacleExponent).all() &&
                (ob.exponents.array() <= limits::kMaxObstacleExponent).all(),
            "obstacle " + std::to_string(i + 1) +
                ": expected a finite centre, positive semi-axes and exponents in [2, 100]");
    if (ob.moving()) {
      const std::string which = "obstacle " + (ob.name.empty() ? std::to_string(i + 1) : ob.name);
      require(p.method == PlanningMethod::kFlat,
              which +
                  " moves: expected method flat (full_collocation plans around static "
                  "obstacles only)");
      require(ob.motion.kind != ObstacleMotionKind::kConstantVelocity ||
                  (ob.motion.velocity.allFinite() && std::isfinite(ob.motion.reference_time)),
              which + " motion velocity: expected finite numbers [m/s]");
      require(ob.motion.kind != ObstacleMotionKind::kPath || (ob.motion.path && *ob.motion.path),
              which + " motion path: expected a function of time");
      for (const double t : {p.t0, p.t0 + p.horizon.duration}) {
        const ObstaclePathSample m = ob.motion.offset_at(t);
        require(m.displacement.allFinite() && m.velocity.allFinite() && m.acceleration.allFinite(),
                which + " motion: expected a finite position, velocity and acceleration at t = " +
                    std::to_string(t) + " s");
      }
    }
    const double end_time = p.t0 + p.horizon.duration;
    for (const BoundaryState* b : {&p.start, &p.goal}) {
      // a moving obstacle where it is at the start and at the (initial) arrival time
      const ConstraintSurface s = constraint_surface(
          ob.moving() ? ob.at(b == &p.start ? p.t0 : end_time) : ob, p.safety_margin);
      require(
          level_set<PowerMethod::kStdPow>(s, b->position[0], b->position[1], b->position[2]) > 0.0,
          std::string(b == &p.start ? "start" : "goal") + " position: inside obstacle " +
              (ob.name.empty() ? std::to_string(i + 1) : ob.name) + " (margin included)");
    }
  }
  require(p.method == PlanningMethod::kFlat || (!p.start_jet && !p.goal_jet),
          "start_jet, goal_jet: expected method flat");
  require(!p.start_jet ||
              (p.start_jet->allFinite() && (p.start_jet->col(0) - p.start.position).norm() <= 1e-9),
          "start_jet: expected finite numbers, its position equal to start.position");
  require(!p.goal_jet ||
              (p.goal_jet->allFinite() && (p.goal_jet->col(0) - p.goal.position).norm() <= 1e-9),
          "goal_jet: expected finite numbers, its position equal to goal.position");
  require(std::isfinite(p.safety_margin.value) && p.safety_margin.value >= 0.0,
          "safety_margin value: expected a finite number >= 0");
  require(p.cost.kind != CostKind::kMinTime || p.horizon.free,
          "cost min_time: expected a free horizon {min, max, initial}");
  require(p.bounds.min_lift_acceleration > 0.0 && std::isfinite(p.bounds.min_lift_acceleration),
          "bounds min_lift_acceleration: expected a positive number (thrust must point up)");
}

/// Plans `problem` (docs/planner.md). See PlanResult for what comes back.
FLATQUAD_HEAVY_INLINE PlanResult plan(const PlanningProblem& problem,
                                      const PlannerOptions& options = {});

#if FLATQUAD_DEFINE_HEAVY
FLATQUAD_HEAVY_INLINE PlanResult plan(const PlanningProblem& problem,
                                      const PlannerOptions& options) {
  try {
    validate_planning_problem(problem);
    validate_planner_options(options);
  } catch (const Error& e) {
    PlanResult result;
    result.method = problem.method;
    result.status = PlanStatus::kInvalidProblem;
    result.message = e.what();
    return result;
  }
  if (problem.method == PlanningMethod::kFullCollocation) {
    return detail::run_plan<detail::FullCollocationMethod>(problem, options);
  }
  return detail::run_plan<detail::FlatMethod>(problem, options);
}
#endif  // FLATQUAD_DEFINE_HEAVY

/// Deprecated, kept for one release: plan() of `problem` by full collocation with every node row
/// (PlannerOptions::every_row()), as this function planned before the one driver.
inline PlanResult plan_full_collocation(const PlanningProblem& problem,
                                        const std::function<void(const std::string&)>& log = {}) {
  PlanningProblem p = problem;
  p.method = PlanningMethod::kFullCollocation;
  PlannerOptions options = PlannerOptions::every_row();
  options.log = log;
  return plan(p, options);
}

}  // namespace flatquad

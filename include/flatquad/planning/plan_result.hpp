// PlanResult: what the planner returns, whatever the method and backend.
#pragma once

#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "flatquad/nlp/problem.hpp"
#include "flatquad/planning/planned_trajectory.hpp"
#include "flatquad/planning/planning_problem.hpp"

namespace flatquad {

/// One constraint evaluated on the dense verification grid.
struct ConstraintViolation {
  std::string constraint;  ///< e.g. "obstacle 1 (block)", "pitch max", "thrust min"
  double time = 0.0;       ///< where the worst value occurs [s]
  /// Worst violation in the constraint's own units (level-set value, rad, N, ...); <= 0 means
  /// satisfied (then it is minus the smallest slack).
  double violation = -std::numeric_limits<double>::infinity();
  /// For obstacles: how deep the path cuts into the constraint surface [m] (0 if it does not).
  double depth = 0.0;
};

/// One line for a violation, as plan messages write it: "obstacle 1 violated by 0.0123
/// (0.004 m deep) at t = 1.234 s" (the depth only when the path cuts in).
inline std::string describe(const ConstraintViolation& v) {
  char buffer[256];
  if (v.depth > 0.0) {
    std::snprintf(buffer, sizeof buffer, "%s violated by %.3g (%.3f m deep) at t = %.3f s",
                  v.constraint.c_str(), v.violation, v.depth, v.time);
  } else {
    std::snprintf(buffer, sizeof buffer, "%s violated by %.3g at t = %.3f s", v.constraint.c_str(),
                  v.violation, v.time);
  }
  return buffer;
}

struct VerificationReport {
  bool passed = false;
  int grid_points = 0;
  double tolerance = 0.0;
  ConstraintViolation worst;                        ///< the worst over all constraints
  std::vector<ConstraintViolation> per_constraint;  ///< the worst per constraint (obstacle, bound)
  /// Smallest Euclidean distance from the path to any nominal obstacle surface (no margin) [m].
  double min_obstacle_clearance = std::numeric_limits<double>::infinity();
  std::string closest_obstacle;
  double closest_obstacle_time = 0.0;
};

enum class PlanStatus {
  kVerified = 0,        ///< solver converged and the dense grid holds every constraint
  kUnverified,          ///< converged, dense grid violated, on_violation = warn: written, flagged
  kVerificationFailed,  ///< converged, dense grid violated, on_violation = fail
  kSolverFailed,        ///< the NLP solver did not converge (no valid trajectory)
  kInvalidProblem,  ///< the problem could not be built (bad dimensions, infeasible by construction)
};

inline const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kVerified:
      return "verified";
    case PlanStatus::kUnverified:
      return "unverified";
    case PlanStatus::kVerificationFailed:
      return "verification failed";
    case PlanStatus::kSolverFailed:
      return "solver failed";
    case PlanStatus::kInvalidProblem:
      return "invalid problem";
  }
  return "unknown";
}

/// One inequality row of the final NLP of a flat plan: a constraint family (index into
/// constraint_families() of the planned problem) imposed at a time. A replan passes them back
/// (PlannerOptions::initial_rows) so its first solve already has the rows refinement found.
struct PlanRowSite {
  int family = 0;
  double time = 0.0;  ///< [s]
};

struct PlanResult {
  PlanStatus status = PlanStatus::kInvalidProblem;
  std::string message;                            ///< one line a user can act on
  PlanningMethod method = PlanningMethod::kFlat;  ///< to_string(): "flat" | "full_collocation"
  nlp::SolveResult solve;  ///< the last NLP solve (status, solver words, iterations, ...)
  int solves = 0;          ///< 1 + refinement re-solves (+ multi-starts)
  int total_iterations = 0;
  /// Multi-start: starts abandoned before their dense check held, because a solve ended above
  /// the best verified plan by more than PlannerOptions::abandon_start_margin.
  int starts_abandoned = 0;
  double setup_seconds = 0.0;  ///< building problems and structures
  double solve_seconds = 0.0;  ///< inside the solver, all solves
  double objective = 0.0;
  double horizon = 0.0;  ///< tf - t0 [s]
  int num_variables = 0;
  int num_constraints = 0;
  std::vector<double> collocation_times;  ///< final collocation points [s]
  std::vector<PlanRowSite> row_sites;     ///< method kFlat: the final NLP's inequality rows
  VerificationReport verification;

  /// The plan: set when status is kVerified or kUnverified (on_violation: warn), empty
  /// otherwise. trajectory.jet(t) for every method; trajectory.bspline() for kFlat.
  PlannedTrajectory trajectory;
  /// When the plan failed after a solve (solver failure, failed verification): the solver's
  /// last iterate, for diagnosis only, NOT a plan. Empty otherwise.
  PlannedTrajectory last_iterate;

  bool has_trajectory() const { return !trajectory.empty(); }
};

}  // namespace flatquad

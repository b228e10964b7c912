// flatquad-track's replanning in the loop (track.replan, docs/replanning.md): the Replanner of
// planning/replanner.hpp run at track.replan.rate along the reference, with pop-up obstacles
// (sensing_radius), constant-velocity predictions of moving obstacles and a latency; what it
// writes (replans.csv, summary.json "replan").
#pragma once

#include <string>
#include <vector>

#include "backends.hpp"
#include "flatquad/planning/plan_result.hpp"
#include "flatquad/planning/replanner.hpp"
#include "flatquad/trajectory/spliced_trajectory.hpp"
#include "json_output.hpp"
#include "scenario.hpp"

namespace flatquad::cli {

struct ReplanRecord {
  double planned_at = 0.0;  ///< when the replan starts [s] (its splice time is + latency)
  ReplanResult result;
};

/// Where an obstacle became known to the planner.
struct Sighting {
  std::string obstacle;
  double t = 0.0;
};

struct ReplanRun {
  bool ok = false;   ///< the first plan was accepted
  PlanResult first;  ///< the first plan (the obstacles known at t0)
  SplicedTrajectory reference;
  std::vector<ReplanRecord> records;  ///< the first plan (index 0) and every update
  std::vector<Sighting> sightings;
  /// With moving obstacles: the plan made once at t0 for the obstacles frozen where they start,
  /// its smallest clearance [m] to the obstacles where they truly are (negative: it collides).
  bool has_frozen = false;
  double frozen_clearance = kUnbounded;
  std::string frozen_obstacle;
  double frozen_time = 0.0;
};

/// The predicted obstacle at t: a moving one at its true position with its true velocity there,
/// moving on at that velocity; a static one as it is.
Superellipsoid predicted_obstacle(const Superellipsoid& truth, double t);

/// Replans the scenario along the reference (track.replan). Throws Error for a problem the
/// planner rejects before the first solve.
ReplanRun run_replanning(const Scenario& scenario, const PlannerLog& log = {});

/// replans.csv: one row per replan (the first plan included).
std::string replans_csv(const ReplanRun& run);
inline const std::vector<std::string> kReplanCsvColumns{"t",
                                                        "splice_t",
                                                        "status",
                                                        "accepted",
                                                        "kept",
                                                        "horizon",
                                                        "iterations",
                                                        "solve_seconds",
                                                        "wall_seconds",
                                                        "cost",
                                                        "planned_clearance",
                                                        "known_obstacles",
                                                        "solves",
                                                        "rows",
                                                        "predicted_rows",
                                                        "fallback"};

/// replan_obstacles.csv: every obstacle's true centre at `rate` samples per second over
/// [t0, tf], and whether the planner knew it then (columns t, obstacle, x, y, z, known).
std::string replan_obstacles_csv(const Scenario& scenario, const ReplanRun& run, double rate);

/// replan_segments.csv: every accepted plan's path from its splice time to its end, 50 samples
/// each (columns segment, splice_t, t, x, y, z).
std::string replan_segments_csv(const ReplanRun& run);

/// summary.json's "replan" object.
Json replan_json(const ReplanSpec& spec, const ReplanRun& run);

/// One line for stdout.
std::string replan_report_text(const ReplanSpec& spec, const ReplanRun& run);

}  // namespace flatquad::cli

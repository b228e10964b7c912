// Bridges to the planner and the closed-loop simulation; see backends.hpp.
#include "backends.hpp"

#include "flatquad/control/trajectory_tracker.hpp"
#include "flatquad/planning/planner.hpp"
#include "flatquad/simulation/disturbance_expression.hpp"

namespace flatquad::cli {

PlanResult run_planner(const PlanningProblem& problem, const PlannerTuning& tuning,
                       const PlannerLog& log) {
  PlannerOptions options;
  options.obstacle_screening_distance = tuning.obstacle_screening_distance;
  options.screen_lift = tuning.screen_lift;
  options.log = log;
  return plan(problem, options);
}

SimulationResult run_tracking(const TrackSpec& track, ControllerKind kind,
                              const VehicleParameters& vehicle, const FlatTrajectory& reference) {
  PlantOptions plant = track.plant;
  bool any = false;
  for (const auto& e : track.disturbance_expressions) any = any || e != "0";
  if (any) {
    // A fresh function per run: each owns its parsers, so runs may execute in parallel.
    const DisturbanceFunction d(track.disturbance_expressions);
    plant.disturbance = [d](double t) { return d(t); };
  } else {
    plant.disturbance = {};
  }
  const TrajectoryTracker<FlatTrajectory> tracker(
      reference, FlatnessController(kind, vehicle, track.controller));
  return simulate_closed_loop(tracker, plant, track.simulation);
}

}  // namespace flatquad::cli

// The two library entry points the commands call, behind one small function each: the planner
// (planning/planner.hpp) and the closed-loop simulation (simulation/closed_loop.hpp).
#pragma once

#include "flatquad/control/controller_options.hpp"
#include "flatquad/planning/flat_trajectory.hpp"
#include "flatquad/planning/plan_result.hpp"
#include "flatquad/simulation/closed_loop.hpp"
#include "scenario.hpp"

namespace flatquad::cli {

/// Runs the planner on the problem. Solver trouble is in the returned status; throws
/// flatquad::Error when the problem is rejected as invalid.
PlanResult run_planner(const PlanningProblem& problem);

/// Simulates controller `kind` tracking `reference` on the plant of `track`
/// (docs/controllers.md). Failures during the run are in the result; throws flatquad::Error for
/// options the controller or simulation reject.
SimulationResult run_tracking(const TrackSpec& track, ControllerKind kind,
                              const VehicleParameters& vehicle, const FlatTrajectory& reference);

}  // namespace flatquad::cli

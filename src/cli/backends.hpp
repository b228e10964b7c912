// The two library entry points the commands call, behind one small function each: the planner
// (planning/planner.hpp) and the closed-loop simulation (simulation/closed_loop.hpp).
#pragma once

#include <functional>
#include <string>

#include "flatquad/control/controller_options.hpp"
#include "flatquad/planning/plan_result.hpp"
#include "flatquad/simulation/closed_loop.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"
#include "flatquad/trajectory/spliced_trajectory.hpp"
#include "scenario.hpp"

namespace flatquad::cli {

/// Receives one line per solve (progress), when set.
using PlannerLog = std::function<void(const std::string&)>;

/// Runs the planner on the problem. Everything that goes wrong is in the returned status
/// (kInvalidProblem for a problem the planner rejects).
PlanResult run_planner(const PlanningProblem& problem,
                       const PlannerOptions& options = PlannerOptions::every_row(),
                       const PlannerLog& log = {});

/// Simulates controller `kind` tracking `reference` on the plant of `track`
/// (docs/controllers.md). Failures during the run are in the result; throws flatquad::Error for
/// options the controller or simulation reject.
SimulationResult run_tracking(const TrackSpec& track, ControllerKind kind,
                              const VehicleParameters& vehicle, const FlatTrajectory& reference);

/// The same tracking a spliced reference (track.replan: every accepted replan, C^4 splices).
SimulationResult run_tracking(const TrackSpec& track, ControllerKind kind,
                              const VehicleParameters& vehicle, const SplicedTrajectory& reference);

}  // namespace flatquad::cli

// Scenario: one YAML file (docs/scenario.md) loaded into the library's option structs, fully
// validated. The loader is the only place where degrees (keys ending in `_deg`) are converted to
// radians and where the file's text positions are known; everything downstream is SI.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "flatquad/control/compensated_controller.hpp"
#include "flatquad/control/controller_options.hpp"
#include "flatquad/control/disturbance_observer.hpp"
#include "flatquad/planning/planner_options.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/simulation/disturbance_expression.hpp"
#include "flatquad/simulation/plant_options.hpp"

namespace flatquad::cli {

/// Names of the five disturbance channels of (63)-(67), in Disturbance order.
inline const std::array<const char*, 5> kDisturbanceChannels{"x", "y", "z", "theta", "phi"};

/// `track.replan` (docs/replanning.md): replanning in the loop.
struct ReplanSpec {
  bool enabled = false;
  double rate = 20.0;           ///< replans per second [Hz]
  double horizon = kUnbounded;  ///< receding window [s]; infinity: to the goal every time
  std::string solver;           ///< the replans' solver ("": plan.solver.name)
  double sensing_radius =
      kUnbounded;        ///< obstacles known within this distance [m] of their surface
  double latency = 0.0;  ///< each plan is used this long after it is started [s]
  /// A rejected replan is tried once more in the same update with this solver ("ipopt",
  /// "nlopt"; "": none, the plan is kept).
  std::string fallback;
};

/// The `track:` section (docs/scenario.md, "track").
struct TrackSpec {
  std::vector<ControllerKind> controllers{ControllerKind::kFeedback, ControllerKind::kFeedforward,
                                          ControllerKind::kRobustFeedback,
                                          ControllerKind::kRobustFeedforward};
  ControllerOptions controller;
  /// `track.observer`: the disturbance observer of fb_dob and ff_dob.
  ObserverOptions observer;
  /// `track.compensation`: what every law knows of the rotors and delays (off by default: the
  /// plain laws).
  CompensationOptions compensation;
  /// `track.fail_on_collision`: a flown path that enters a nominal obstacle makes
  /// flatquad-track exit with 1 (it is always reported as the status `collided`).
  bool fail_on_collision = false;
  /// Plant. `plant.disturbance` is left empty: each run builds its own DisturbanceFunction from
  /// `disturbance_expressions` (so runs can proceed in parallel).
  PlantOptions plant;
  /// muParser expressions of t for (d_x, d_y, d_z, d_theta, d_phi) [N], as written in the file;
  /// checked at load time.
  std::array<std::string, 5> disturbance_expressions{"0", "0", "0", "0", "0"};
  /// Named constants the expressions may use (LoadOptions::disturbance_constants).
  ExpressionConstants disturbance_constants{};
  SimulationOptions simulation;  ///< integrator, rates, duration, divergence limit
  ReplanSpec replan;             ///< `track.replan`
};

struct Scenario {
  std::string file;  ///< the path as given (used in messages)
  std::string name;
  bool has_plan = false;
  PlanningProblem problem;  ///< vehicle and name are filled even without a plan section
  /// Planner options: a scenario plans every row (PlannerOptions::every_row(), the paper's
  /// formulation) unless `plan.screening` asks for fewer (docs/scenario.md).
  PlannerOptions planner = PlannerOptions::every_row();
  bool has_track = false;
  TrackSpec track;
};

/// What the calling command needs from the file.
struct LoadOptions {
  bool require_plan = true;    ///< flatquad-plan, or flatquad-track without --plan
  bool require_track = false;  ///< flatquad-track
  /// flatquad-track planning in-process: it tracks B-spline plans, so plan.method must be flat.
  bool require_flat_method = false;
  /// Named constants the disturbance expressions may use besides t, pi and e
  /// (flatquad-campaign's `parameters:`); copied into TrackSpec::disturbance_constants.
  ExpressionConstants disturbance_constants{};
};

/// Largest scenario file accepted [bytes].
inline constexpr std::size_t kMaxScenarioBytes = 4u << 20;

/// Reads and validates a scenario file. Throws InputError (one line: file:line:column: key: what
/// was expected, what came) on any problem, including unreadable, binary or non-YAML files.
Scenario load_scenario_file(const std::string& path, const LoadOptions& options = {});

/// The same from text already in memory; `file` is the name used in messages.
Scenario load_scenario_text(const std::string& text, const std::string& file,
                            const LoadOptions& options = {});

}  // namespace flatquad::cli

// What flatquad-track reports per controller: track_<name>.csv, the stdout table and
// summary.json (docs/cli.md, "flatquad-track").
#pragma once

#include <string>
#include <vector>

#include "flatquad/control/controller_options.hpp"
#include "flatquad/simulation/closed_loop.hpp"
#include "flatquad/simulation/flown_path_clearance.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"
#include "json_output.hpp"

namespace flatquad::cli {

/// The columns of track_<name>.csv, in order.
inline const std::vector<std::string> kTrackCsvColumns{
    "t",     "x_ref", "y_ref",     "z_ref",   "x",  "y",  "z",  "vx", "vy", "vz",
    "theta", "phi",   "theta_dot", "phi_dot", "u1", "u2", "u3", "ex", "ey", "ez"};

/// One controller's run.
struct TrackOutcome {
  ControllerKind controller = ControllerKind::kFeedback;
  SimulationResult result;
  std::string csv_path;
  /// Set when the run could not start (the simulation threw): the reason.
  std::string error;
  /// The flown path's clearance to the scenario's obstacles and box (flown_path_clearance).
  FlownPathClearance clearance;
  /// track.fail_on_collision: a collision makes the run a failure (exit code 1).
  bool fail_on_collision = false;
  bool collided() const { return error.empty() && result.ok() && clearance.collided; }
  bool ok() const { return error.empty() && result.ok() && !(fail_on_collision && collided()); }
  /// "ok", "collided", "diverged", "controller domain guard", ..., or "not started".
  std::string status() const {
    if (!error.empty()) return "not started";
    return collided() ? "collided" : to_string(result.status);
  }
};

/// The columns fb_dob and ff_dob add: the observer's estimates in the units of the disturbances
/// d of (63)-(67), [N] for x, y, z and [N at the arm] for theta, phi.
inline const std::vector<std::string> kTrackEstimateColumns{"dx_hat", "dy_hat", "dz_hat",
                                                            "dtheta_hat", "dphi_hat"};

/// The columns a plant with rotors (track.plant.actuator) adds: the command (u1, u2, u3) the
/// rotors receive (after the input delay; u1..u3 are the applied inputs) and the four rotor
/// thrusts [N].
inline const std::vector<std::string> kTrackActuatorColumns{"u1_cmd", "u2_cmd", "u3_cmd", "f1",
                                                            "f2",     "f3",     "f4"};

/// The columns the rigid plant (track.plant.model: rigid_body) adds: yaw [rad] and its rate
/// [rad/s].
inline const std::vector<std::string> kTrackRigidBodyColumns{"psi", "psi_dot"};

/// Which of the plant's columns a run has (after the estimate columns, in this order).
struct TrackCsvExtras {
  bool actuator = false;
  bool rigid_body = false;
};

/// The extras of a run's result.
inline TrackCsvExtras track_csv_extras(const SimulationResult& result) {
  return TrackCsvExtras{result.actuator, result.rigid_body};
}

/// The columns of track_<name>.csv for `controller`: kTrackCsvColumns, then
/// kTrackEstimateColumns when it carries an observer (without the plant's extras).
std::vector<std::string> track_csv_columns(ControllerKind controller);

/// The same, then kTrackActuatorColumns and kTrackRigidBodyColumns as `extras` says.
std::vector<std::string> track_csv_columns(ControllerKind controller, const TrackCsvExtras& extras);

/// One row of it: the sample's values in the order of track_csv_columns(controller), the
/// estimates in the vehicle's disturbance units.
std::vector<double> track_csv_row(const TrackingSample& s, ControllerKind controller,
                                  const VehicleParameters& vehicle);

/// The same in the order of track_csv_columns(controller, extras).
std::vector<double> track_csv_row(const TrackingSample& s, ControllerKind controller,
                                  const VehicleParameters& vehicle, const TrackCsvExtras& extras);

/// track_<name>.csv text: the output samples of the run (up to where it stopped).
std::string track_csv(const SimulationResult& result);

/// The same with the estimate columns when `controller` carries an observer (in the vehicle's
/// disturbance units) and the plant's columns its result has (track_csv_extras).
std::string track_csv(const SimulationResult& result, ControllerKind controller,
                      const VehicleParameters& vehicle);

/// The stdout table, one row per controller: RMS and max errors per axis and in 3-D, RMS
/// velocity error, max |u_i|, control effort, integrator statistics, status.
std::string track_table(const std::vector<TrackOutcome>& outcomes);

/// One controller's entry of summary.json.
Json outcome_json(const TrackOutcome& outcome);

}  // namespace flatquad::cli

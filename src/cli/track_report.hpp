// What flatquad-track reports per controller: track_<name>.csv, the stdout table and
// summary.json (docs/cli.md, "flatquad-track").
#pragma once

#include <string>
#include <vector>

#include "flatquad/control/controller_options.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"
#include "flatquad/simulation/closed_loop.hpp"

namespace flatquad::cli {

class JsonWriter;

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
  bool ok() const { return error.empty() && result.ok(); }
  /// "ok", "diverged", "controller domain guard", ..., or "not started".
  std::string status() const { return error.empty() ? to_string(result.status) : "not started"; }
};

/// track_<name>.csv text: the output samples of the run (up to where it stopped).
std::string track_csv(const SimulationResult& result);

/// The stdout table, one row per controller: RMS and max errors per axis and in 3-D, RMS
/// velocity error, max |u_i|, control effort, integrator statistics, status.
std::string track_table(const std::vector<TrackOutcome>& outcomes);

/// One controller's entry of summary.json.
void write_outcome_json(JsonWriter& json, const TrackOutcome& outcome);

}  // namespace flatquad::cli

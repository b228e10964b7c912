// What flatquad-plan writes and flatquad-track reads: plan.csv (dense samples of the flat
// outputs, the state and the inputs) and the JSON plan summary, which carries the spline (knot
// parameters, t0, tf, control points) so that the plan reloads exactly.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/flatness/flatness_map.hpp"
#include "flatquad/planning/plan_result.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"
#include "json_output.hpp"
#include "scenario.hpp"

namespace flatquad::cli {

/// The columns of plan.csv, in order (docs/cli.md).
inline const std::vector<std::string> kPlanCsvColumns{
    "t",  "x",  "y",  "z",  "vx",    "vy",  "vz",        "ax",      "ay", "az", "jx", "jy",
    "jz", "sx", "sy", "sz", "theta", "phi", "theta_dot", "phi_dot", "u1", "u2", "u3"};

/// Uniform sample times on [t0, tf] at about `rate` Hz, both ends included: n = ceil(T rate)
/// intervals of T / n <= 1 / rate.
std::vector<double> sample_times(double t0, double tf, double rate);

/// One row of plan.csv at time t [s]: the flat outputs J and their derivatives up to snap, then
/// attitude, body rates and inputs from the exact flatness map (nan where it is undefined).
std::array<double, 23> plan_csv_row(double t, const FlatJet& J, const FlatnessMap& map);

/// plan.csv text: one row per sample time, flat outputs and their derivatives up to snap, then
/// attitude, body rates and inputs from the exact flatness map (nan where the map is undefined).
std::string plan_csv(const std::function<FlatJet(double)>& sample, double t0, double tf,
                     const VehicleParameters& vehicle, double rate);

/// Samples read back from a plan CSV.
struct PlanSamples {
  std::vector<double> t;
  std::vector<FlatJet> jets;  ///< position .. snap per sample
};

/// Reads a plan CSV (the columns t and x..sz are required; the others are ignored). Throws
/// InputError naming file, line and column for missing columns, bad numbers, ragged rows and
/// non-increasing time.
PlanSamples read_plan_csv_text(const std::string& text, const std::string& file);
PlanSamples read_plan_csv(const std::string& path);

/// The C^4 piecewise degree-9 spline that interpolates position..snap at every sample (a B-spline
/// of order 10, smoothness 5, one interval per sample gap). Needs uniformly spaced samples; throws
/// InputError otherwise. Exact at the samples; between them the error is of order dt^10.
FlatTrajectory trajectory_from_samples(const PlanSamples& samples, const std::string& file);

/// Facts about a planning run that PlanResult does not hold.
struct PlanRunInfo {
  std::string csv_path;  ///< "" when no CSV was written
  int csv_rows = 0;
  std::string cost;    ///< "min_jerk", ...
  std::string solver;  ///< backend requested
};

/// The JSON plan summary (docs/cli.md, "plan summary").
std::string plan_summary_json(const Scenario& scenario, const PlanResult& result,
                              const PlanRunInfo& info);

/// The summary as a JSON value (the track summary embeds it under "plan").
Json plan_summary_document(const Scenario& scenario, const PlanResult& result,
                           const PlanRunInfo& info);

/// The "trajectory" object of a plan summary: kind, knot parameters, t0, tf, knots and control
/// points.
Json trajectory_json(const FlatTrajectory& trajectory);

/// The human-readable plan summary flatquad-plan prints on stdout.
std::string plan_report_text(const Scenario& scenario, const PlanResult& result,
                             const PlanRunInfo& info);

/// A plan reloaded from a summary.
struct LoadedPlan {
  FlatTrajectory trajectory;
  std::string status;    ///< "verified" or "unverified"
  std::string scenario;  ///< name of the scenario it was planned for
};

/// Reads a plan summary (or a track summary.json, which embeds one under "plan"), or a plan CSV
/// when the file name ends in ".csv". Throws InputError when the file is not a usable plan: bad
/// format, missing keys, a failed plan, inconsistent spline data.
LoadedPlan read_plan_file(const std::string& path);

/// "status: message", without repeating the status when the message already starts with it.
std::string status_with_message(const std::string& status, const std::string& message);

/// Why a plan is not usable, in one line: its status and the planner's message, or the worst
/// violation of the dense check, or the solver's own words.
std::string plan_failure_reason(const PlanResult& result);

/// Lower-case words of a cost: "min_jerk", "min_snap", "min_acceleration", "min_time",
/// "min_effort".
std::string cost_name(const CostSpec& cost);

}  // namespace flatquad::cli

// Track CSV, the stdout table and the per-controller JSON; see track_report.hpp.
#include "track_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "number_format.hpp"

namespace flatquad::cli {

std::string track_csv(const SimulationResult& result) {
  return track_csv(result, ControllerKind::kFeedback, VehicleParameters{});
}

std::vector<std::string> track_csv_columns(ControllerKind controller) {
  return track_csv_columns(controller, TrackCsvExtras{});
}

std::vector<std::string> track_csv_columns(ControllerKind controller,
                                           const TrackCsvExtras& extras) {
  std::vector<std::string> columns = kTrackCsvColumns;
  if (has_observer(controller)) {
    columns.insert(columns.end(), kTrackEstimateColumns.begin(), kTrackEstimateColumns.end());
  }
  if (extras.actuator) {
    columns.insert(columns.end(), kTrackActuatorColumns.begin(), kTrackActuatorColumns.end());
  }
  if (extras.rigid_body) {
    columns.insert(columns.end(), kTrackRigidBodyColumns.begin(), kTrackRigidBodyColumns.end());
  }
  return columns;
}

std::vector<double> track_csv_row(const TrackingSample& s, ControllerKind controller,
                                  const VehicleParameters& vehicle) {
  return track_csv_row(s, controller, vehicle, TrackCsvExtras{});
}

std::vector<double> track_csv_row(const TrackingSample& s, ControllerKind controller,
                                  const VehicleParameters& vehicle, const TrackCsvExtras& extras) {
  using namespace state_index;
  const State& X = s.state;
  std::vector<double> row{s.t,        s.reference[0], s.reference[1], s.reference[2], X[kX],
                          X[kY],      X[kZ],          X[kVx],         X[kVy],         X[kVz],
                          X[kTheta],  X[kPhi],        X[kThetaDot],   X[kPhiDot],     s.input[0],
                          s.input[1], s.input[2],     s.error[0],     s.error[1],     s.error[2]};
  if (has_observer(controller)) {
    DisturbanceEstimate w;
    w.translational.col(0) = s.estimate.head<3>();
    w.rotational = s.estimate.tail<2>();
    const Eigen::Matrix<double, 5, 1> d = w.in_disturbance_units(vehicle);
    for (int c = 0; c < 5; ++c) row.push_back(d[c]);
  }
  if (extras.actuator) {
    for (int c = 0; c < 3; ++c) row.push_back(s.command[c]);
    for (int c = 0; c < 4; ++c) row.push_back(s.rotor_thrusts[c]);
  }
  if (extras.rigid_body) {
    row.push_back(s.psi);
    row.push_back(s.psi_dot);
  }
  return row;
}

std::string track_csv(const SimulationResult& result, ControllerKind controller,
                      const VehicleParameters& vehicle) {
  std::string out;
  const TrackCsvExtras extras = track_csv_extras(result);
  const std::vector<std::string> columns = track_csv_columns(controller, extras);
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) out += ',';
    out += columns[i];
  }
  out += '\n';
  for (const TrackingSample& s : result.samples) {
    const std::vector<double> row = track_csv_row(s, controller, vehicle, extras);
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c > 0) out += ',';
      append_number(out, row[c]);
    }
    out += '\n';
  }
  return out;
}

namespace {

std::string cell(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string clearance_cell(const FlownPathClearance& c) {
  return std::isfinite(c.nominal.distance) ? cell(c.nominal.distance) : "-";
}

Json name_or_null(const std::string& name) { return name.empty() ? Json() : Json(name); }

Json clearance_json(const FlownPathClearance& c) {
  Json obstacles = Json::array();
  for (const ObstacleClearance& o : c.obstacles) {
    obstacles.push_back({{"name", o.name},
                         {"min_distance", o.nominal.distance},
                         {"t", o.nominal.t},
                         {"margin_min_distance", o.margin.distance},
                         {"margin_t", o.margin.t}});
  }
  const Json axis =
      c.box_violation_axis < 0 ? Json() : Json(std::string(1, "xyz"[c.box_violation_axis]));
  return {{"min_distance", c.nominal.distance},
          {"obstacle", name_or_null(c.nominal_obstacle)},
          {"t", c.nominal.t},
          {"margin",
           {{"min_distance", c.margin.distance},
            {"obstacle", name_or_null(c.margin_obstacle)},
            {"t", c.margin.t}}},
          {"obstacles", std::move(obstacles)},
          {"box_violation", {{"max", c.box_violation}, {"t", c.box_violation_t}, {"axis", axis}}},
          {"collided", c.collided}};
}

}  // namespace

std::string track_table(const std::vector<TrackOutcome>& outcomes) {
  const std::vector<std::string> header{
      "ctrl",   "rms ex", "rms ey", "rms ez",  "rms 3d",  "max ex",  "max ey",
      "max ez", "max 3d", "rms ev", "max|u1|", "max|u2|", "max|u3|", "effort",
      "clear",  "steps",  "rhs",    "setups",  "errfail", "nlfail",  "status"};
  std::vector<std::vector<std::string>> rows;
  for (const auto& o : outcomes) {
    const TrackingMetrics& m = o.result.metrics;
    const IntegratorStatistics& s = o.result.statistics;
    if (o.result.samples.empty()) {  // stopped before the first sample: no metrics to show
      std::vector<std::string> row(header.size(), "-");
      row.front() = to_string(o.controller);
      row.back() = o.status();
      rows.push_back(row);
      continue;
    }
    rows.push_back({to_string(o.controller),
                    cell(m.rms_error[0]),
                    cell(m.rms_error[1]),
                    cell(m.rms_error[2]),
                    cell(m.rms_error_3d),
                    cell(m.max_abs_error[0]),
                    cell(m.max_abs_error[1]),
                    cell(m.max_abs_error[2]),
                    cell(m.max_error_3d),
                    cell(m.rms_velocity_error),
                    cell(m.max_abs_input[0]),
                    cell(m.max_abs_input[1]),
                    cell(m.max_abs_input[2]),
                    cell(m.control_effort_total),
                    clearance_cell(o.clearance),
                    std::to_string(s.steps),
                    std::to_string(s.rhs_evaluations),
                    std::to_string(s.linear_solver_setups),
                    std::to_string(s.error_test_failures),
                    std::to_string(s.nonlinear_convergence_failures),
                    o.status()});
  }
  std::vector<std::size_t> width(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) {
    width[c] = header[c].size();
    for (const auto& r : rows) width[c] = std::max(width[c], r[c].size());
  }
  auto line = [&](const std::vector<std::string>& r) {
    std::string s;
    for (std::size_t c = 0; c < r.size(); ++c) {
      if (c > 0) s += "  ";
      const std::string pad(width[c] - r[c].size(), ' ');
      s += (c == 0 || c + 1 == r.size()) ? r[c] + pad : pad + r[c];
    }
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s + "\n";
  };
  std::string out = line(header);
  for (const auto& r : rows) out += line(r);
  out +=
      "errors [m], velocity error [m/s], inputs [N, N m, N m], effort = integral of "
      "u1^2 + u2^2 + u3^2 dt, clear = the flown path's smallest distance to a nominal "
      "obstacle surface [m] (negative: inside)\n";
  return out;
}

Json outcome_json(const TrackOutcome& o) {
  const SimulationResult& r = o.result;
  const TrackingMetrics& m = r.metrics;
  auto vec = [](const Eigen::Vector3d& v) { return json_numbers({v[0], v[1], v[2]}); };
  Json j = {{"name", to_string(o.controller)},
            {"status", o.status()},
            {"ok", o.ok()},
            {"message", o.error.empty() ? r.message : o.error},
            {"control_status", to_string(r.control_status)},
            {"integrator_status", to_string(r.integrator_status)},
            {"end_time", r.end_time},
            {"failure_time", r.failure_time}};
  if (!r.ok()) {
    j["failure_state"] =
        json_numbers(std::vector<double>(r.failure_state.data(), r.failure_state.data() + 10));
  }
  j["csv"] = o.csv_path;
  j["samples"] = r.samples.size();
  j["metrics"] = {{"rms_error", vec(m.rms_error)},
                  {"max_abs_error", vec(m.max_abs_error)},
                  {"rms_error_3d", m.rms_error_3d},
                  {"max_error_3d", m.max_error_3d},
                  {"rms_velocity_error", m.rms_velocity_error},
                  {"max_abs_input", vec(m.max_abs_input)},
                  {"control_effort", vec(m.control_effort)},
                  {"control_effort_total", m.control_effort_total}};
  j["clearance"] = clearance_json(o.clearance);
  const IntegratorStatistics& s = r.statistics;
  j["integrator"] = {{"steps", s.steps},
                     {"rhs_evaluations", s.rhs_evaluations},
                     {"linear_solver_setups", s.linear_solver_setups},
                     {"error_test_failures", s.error_test_failures},
                     {"nonlinear_convergence_failures", s.nonlinear_convergence_failures},
                     {"resets", s.resets},
                     {"controller_calls", r.controller_calls}};
  return j;
}

}  // namespace flatquad::cli

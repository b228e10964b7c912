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
  std::vector<std::string> columns = kTrackCsvColumns;
  if (has_observer(controller)) {
    columns.insert(columns.end(), kTrackEstimateColumns.begin(), kTrackEstimateColumns.end());
  }
  return columns;
}

std::vector<double> track_csv_row(const TrackingSample& s, ControllerKind controller,
                                  const VehicleParameters& vehicle) {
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
  return row;
}

std::string track_csv(const SimulationResult& result, ControllerKind controller,
                      const VehicleParameters& vehicle) {
  std::string out;
  const std::vector<std::string> columns = track_csv_columns(controller);
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) out += ',';
    out += columns[i];
  }
  out += '\n';
  for (const TrackingSample& s : result.samples) {
    const std::vector<double> row = track_csv_row(s, controller, vehicle);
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

void write_approach(JsonWriter& j, const ClosestApproach& a, const std::string& obstacle) {
  j.key("min_distance").value(a.distance);
  j.key("obstacle");
  if (obstacle.empty()) {
    j.null();
  } else {
    j.value(obstacle);
  }
  j.key("t").value(a.t);
}

void write_clearance_json(JsonWriter& j, const FlownPathClearance& c) {
  j.begin_object();
  write_approach(j, c.nominal, c.nominal_obstacle);
  j.key("margin").begin_object();
  write_approach(j, c.margin, c.margin_obstacle);
  j.end_object();
  j.key("obstacles").begin_array();
  for (const ObstacleClearance& o : c.obstacles) {
    j.begin_object();
    j.key("name").value(o.name);
    j.key("min_distance").value(o.nominal.distance);
    j.key("t").value(o.nominal.t);
    j.key("margin_min_distance").value(o.margin.distance);
    j.key("margin_t").value(o.margin.t);
    j.end_object();
  }
  j.end_array();
  j.key("box_violation").begin_object();
  j.key("max").value(c.box_violation);
  j.key("t").value(c.box_violation_t);
  j.key("axis");
  if (c.box_violation_axis < 0) {
    j.null();
  } else {
    j.value(std::string(1, "xyz"[c.box_violation_axis]));
  }
  j.end_object();
  j.key("collided").value(c.collided);
  j.end_object();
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

void write_outcome_json(JsonWriter& j, const TrackOutcome& o) {
  const SimulationResult& r = o.result;
  const TrackingMetrics& m = r.metrics;
  auto vec = [](const Eigen::Vector3d& v) { return std::vector<double>{v[0], v[1], v[2]}; };
  j.begin_object();
  j.key("name").value(to_string(o.controller));
  j.key("status").value(o.status());
  j.key("ok").value(o.ok());
  j.key("message").value(o.error.empty() ? r.message : o.error);
  j.key("control_status").value(to_string(r.control_status));
  j.key("integrator_status").value(to_string(r.integrator_status));
  j.key("end_time").value(r.end_time);
  j.key("failure_time").value(r.failure_time);
  if (!r.ok()) {
    j.key("failure_state").numbers({r.failure_state.data(), r.failure_state.data() + 10});
  }
  j.key("csv").value(o.csv_path);
  j.key("samples").value(static_cast<long long>(r.samples.size()));
  j.key("metrics").begin_object();
  j.key("rms_error").numbers(vec(m.rms_error));
  j.key("max_abs_error").numbers(vec(m.max_abs_error));
  j.key("rms_error_3d").value(m.rms_error_3d);
  j.key("max_error_3d").value(m.max_error_3d);
  j.key("rms_velocity_error").value(m.rms_velocity_error);
  j.key("max_abs_input").numbers(vec(m.max_abs_input));
  j.key("control_effort").numbers(vec(m.control_effort));
  j.key("control_effort_total").value(m.control_effort_total);
  j.end_object();
  j.key("clearance");
  write_clearance_json(j, o.clearance);
  const IntegratorStatistics& s = r.statistics;
  j.key("integrator").begin_object();
  j.key("steps").value(static_cast<long long>(s.steps));
  j.key("rhs_evaluations").value(static_cast<long long>(s.rhs_evaluations));
  j.key("linear_solver_setups").value(static_cast<long long>(s.linear_solver_setups));
  j.key("error_test_failures").value(static_cast<long long>(s.error_test_failures));
  j.key("nonlinear_convergence_failures")
      .value(static_cast<long long>(s.nonlinear_convergence_failures));
  j.key("resets").value(static_cast<long long>(s.resets));
  j.key("controller_calls").value(static_cast<long long>(r.controller_calls));
  j.end_object();
  j.end_object();
}

}  // namespace flatquad::cli

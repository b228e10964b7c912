// plan.csv and the JSON plan summary: writers and readers; see plan_io.hpp.
#include "plan_io.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include "flatquad/flatness/flatness_map.hpp"
#include "flatquad/spline/bspline.hpp"
#include "input_error.hpp"
#include "number_format.hpp"
#include "yaml_view.hpp"

namespace flatquad::cli {

namespace {

constexpr std::size_t kMaxPlanBytes = 256u << 20;
constexpr int kRequiredCsvColumns = 16;  // t, x..sz

bool parse_csv_number(const std::string& field, double* v) {
  const char* first = field.data();
  const char* last = field.data() + field.size();
  while (first < last && (*first == ' ' || *first == '\t')) ++first;
  while (last > first && (last[-1] == ' ' || last[-1] == '\t')) --last;
  if (first < last && *first == '+') ++first;
  if (first == last) return false;
  const auto [ptr, ec] = std::from_chars(first, last, *v, std::chars_format::general);
  return ec == std::errc() && ptr == last && std::isfinite(*v);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(
        line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

}  // namespace

std::string status_with_message(const std::string& status, const std::string& message) {
  if (message.empty()) return status;
  if (message.compare(0, status.size(), status) == 0) return message;
  return status + ": " + message;
}

std::string plan_failure_reason(const PlanResult& result) {
  std::string why = to_string(result.status);
  if (!result.message.empty()) return status_with_message(why, result.message);
  if (result.status == PlanStatus::kVerificationFailed) {
    return why + ": " + describe(result.verification.worst);
  }
  return why + ": " + std::string(nlp::to_string(result.solve.status)) +
         (result.solve.message.empty() ? "" : " (" + result.solve.message + ")");
}

std::string cost_name(const CostSpec& cost) {
  switch (cost.kind) {
    case CostKind::kMinDerivative:
      return cost.derivative_order == 2 ? "min_acceleration"
                                        : (cost.derivative_order == 4 ? "min_snap" : "min_jerk");
    case CostKind::kMinTime:
      return "min_time";
    case CostKind::kMinEffort:
      return "min_effort";
  }
  return "unknown";
}

std::vector<double> sample_times(double t0, double tf, double rate) {
  const double T = tf - t0;
  const double raw = std::ceil(T * rate - 1e-9);
  const long n = std::max(1L, static_cast<long>(raw));
  std::vector<double> t(static_cast<std::size_t>(n) + 1);
  for (long i = 0; i <= n; ++i) {
    t[static_cast<std::size_t>(i)] =
        (i == n) ? tf : t0 + T * static_cast<double>(i) / static_cast<double>(n);
  }
  return t;
}

std::array<double, 23> plan_csv_row(double t, const FlatJet& J, const FlatnessMap& map) {
  using namespace state_index;
  const FlatStateInput si = map(J);
  const bool ok = si.status == FlatnessStatus::kOk;
  const double nan = std::nan("");
  std::array<double, 23> row;
  row[0] = t;
  for (int k = 0; k <= 4; ++k) {
    for (int a = 0; a < 3; ++a) row[static_cast<std::size_t>(1 + 3 * k + a)] = J(a, k);
  }
  const double derived[7] = {ok ? si.state[kTheta] : nan,    ok ? si.state[kPhi] : nan,
                             ok ? si.state[kThetaDot] : nan, ok ? si.state[kPhiDot] : nan,
                             ok ? si.input[0] : nan,         ok ? si.input[1] : nan,
                             ok ? si.input[2] : nan};
  for (std::size_t i = 0; i < 7; ++i) row[16 + i] = derived[i];
  return row;
}

std::string plan_csv(const std::function<FlatJet(double)>& sample, double t0, double tf,
                     const VehicleParameters& vehicle, double rate) {
  std::string out;
  for (std::size_t i = 0; i < kPlanCsvColumns.size(); ++i) {
    if (i > 0) out += ',';
    out += kPlanCsvColumns[i];
  }
  out += '\n';
  const FlatnessMap map(vehicle);
  for (const double t : sample_times(t0, tf, rate)) {
    const std::array<double, 23> row = plan_csv_row(t, sample(t), map);
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i > 0) out += ',';
      append_number(out, row[i]);
    }
    out += '\n';
  }
  return out;
}

PlanSamples read_plan_csv_text(const std::string& text, const std::string& file) {
  check_text(text, file);
  PlanSamples s;
  std::size_t pos = 0;
  int line_no = 0;
  std::array<int, kRequiredCsvColumns> column_of{};
  column_of.fill(-1);
  std::size_t fields_per_row = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string> fields = split(line);
    if (fields_per_row == 0) {
      // header
      fields_per_row = fields.size();
      std::vector<std::string> missing;
      for (int c = 0; c < kRequiredCsvColumns; ++c) {
        const std::string& want = kPlanCsvColumns[static_cast<std::size_t>(c)];
        for (std::size_t f = 0; f < fields.size(); ++f) {
          if (trim(fields[f]) == want) {
            if (column_of[static_cast<std::size_t>(c)] >= 0) {
              throw InputError(SourceLocation{file, line_no, 1},
                               "header: duplicate column '" + want + "'");
            }
            column_of[static_cast<std::size_t>(c)] = static_cast<int>(f);
          }
        }
        if (column_of[static_cast<std::size_t>(c)] < 0) missing.push_back("'" + want + "'");
      }
      if (!missing.empty()) {
        throw InputError(
            SourceLocation{file, line_no, 1},
            "header: expected the plan columns t,x,y,z,vx,vy,vz,ax,ay,az,jx,jy,jz,"
            "sx,sy,sz (as flatquad-plan writes them), missing " +
                [&] {
                  std::string list;
                  for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
                  return list;
                }());
      }
      continue;
    }
    if (fields.size() != fields_per_row) {
      throw InputError(SourceLocation{file, line_no, 1},
                       "row " + std::to_string(s.t.size() + 1) + ": expected " +
                           std::to_string(fields_per_row) + " fields like the header, got " +
                           std::to_string(fields.size()));
    }
    if (s.t.size() >= 10000000) {
      throw InputError(SourceLocation{file, line_no, 1}, "expected at most 1e7 rows");
    }
    std::array<double, kRequiredCsvColumns> v{};
    for (int c = 0; c < kRequiredCsvColumns; ++c) {
      const int f = column_of[static_cast<std::size_t>(c)];
      if (!parse_csv_number(fields[static_cast<std::size_t>(f)], &v[static_cast<std::size_t>(c)])) {
        int column = 1;
        for (int k = 0; k < f; ++k)
          column += static_cast<int>(fields[static_cast<std::size_t>(k)].size()) + 1;
        throw InputError(SourceLocation{file, line_no, column},
                         kPlanCsvColumns[static_cast<std::size_t>(c)] +
                             ": expected a finite number, got '" +
                             trim(fields[static_cast<std::size_t>(f)]).substr(0, 40) + "'");
      }
    }
    if (!s.t.empty() && !(v[0] > s.t.back())) {
      throw InputError(SourceLocation{file, line_no, 1},
                       "t: expected strictly increasing time (> " + format_number(s.t.back()) +
                           " s of the previous row), got " + format_number(v[0]));
    }
    s.t.push_back(v[0]);
    FlatJet J;
    for (int k = 0; k <= 4; ++k) {
      for (int a = 0; a < 3; ++a) J(a, k) = v[static_cast<std::size_t>(1 + 3 * k + a)];
    }
    s.jets.push_back(J);
  }
  if (fields_per_row == 0) {
    throw InputError(SourceLocation{file, 1, 1},
                     "expected a plan CSV with a header row, got an empty file");
  }
  if (s.t.size() < 2) {
    throw InputError(SourceLocation{file, line_no, 1},
                     "expected at least 2 samples, got " + std::to_string(s.t.size()));
  }
  return s;
}

PlanSamples read_plan_csv(const std::string& path) {
  return read_plan_csv_text(read_text_file(path, "plan file", kMaxPlanBytes), path);
}

FlatTrajectory trajectory_from_samples(const PlanSamples& s, const std::string& file) {
  const int n = static_cast<int>(s.t.size()) - 1;
  if (n < 1) throw InputError(SourceLocation{file, 0, 0}, "expected at least 2 samples");
  if (n > 100000) {
    throw InputError(SourceLocation{file, 0, 0},
                     "expected at most 100001 samples to rebuild the plan, got " +
                         std::to_string(n + 1) + "; use the plan summary (plan.json)");
  }
  const double t0 = s.t.front(), tf = s.t.back();
  const double dt = (tf - t0) / n;
  for (int i = 0; i <= n; ++i) {
    const double expected = t0 + dt * i;
    if (std::abs(s.t[static_cast<std::size_t>(i)] - expected) > 1e-6 * dt) {
      throw InputError(SourceLocation{file, i + 2, 1},
                       "t: expected uniformly spaced samples (t = " + format_number(expected) +
                           " s), got " + format_number(s.t[static_cast<std::size_t>(i)]) +
                           "; rebuilding a plan from CSV needs a constant step");
    }
  }
  constexpr int kOrder = 10, kSmooth = 5, kDerivs = 5;
  const KnotVector kv = KnotVector::clamped_uniform(n, kOrder, kSmooth);
  const int nc = kv.num_control_points();  // 5 (n + 1)
  const double c = 2.0 / (tf - t0);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(nc) * kOrder);
  Eigen::MatrixXd rhs(nc, 3);
  std::array<double, kOrder * kOrder> basis{};
  for (int i = 0; i <= n; ++i) {
    const double tau = kv.breakpoints()[static_cast<std::size_t>(i)];
    const int first = basis_derivatives<kOrder>(kv, tau, kDerivs - 1, basis.data());
    double scale = 1.0;
    for (int k = 0; k < kDerivs; ++k) {
      const int row = i * kDerivs + k;
      for (int j = 0; j < kOrder; ++j) {
        const double b = basis[static_cast<std::size_t>(k * kOrder + j)] * scale;
        if (b != 0.0) triplets.emplace_back(row, first + j, b);
      }
      for (int a = 0; a < 3; ++a) rhs(row, a) = s.jets[static_cast<std::size_t>(i)](a, k);
      scale *= c;
    }
  }
  Eigen::SparseMatrix<double> A(nc, nc);
  A.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(A);
  if (lu.info() != Eigen::Success) {
    throw InputError(SourceLocation{file, 0, 0}, "cannot rebuild the plan from its samples");
  }
  std::array<Eigen::VectorXd, 3> cp;
  for (int a = 0; a < 3; ++a) {
    cp[static_cast<std::size_t>(a)] = lu.solve(rhs.col(a));
    if (!cp[static_cast<std::size_t>(a)].allFinite()) {
      throw InputError(SourceLocation{file, 0, 0}, "cannot rebuild the plan from its samples");
    }
  }
  return FlatTrajectory(kv, cp, t0, tf);
}

// ---- JSON summary ------------------------------------------------------------------------------

namespace {

std::vector<double> to_std(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

Json violation_json(const ConstraintViolation& v) {
  return {{"constraint", v.constraint},
          {"time", v.time},
          {"violation", v.violation},
          {"depth", v.depth}};
}

// The initial collocation grid, obstacles, safety margin and bounds of the problem, so that a plot
// can draw the problem as the constraints see it (scripts/plot_figures.py). Angles in radians;
// null where unbounded.
void add_problem_geometry(Json& j, const PlanningProblem& p) {
  auto vec3 = [](const Eigen::Vector3d& v) { return json_numbers({v[0], v[1], v[2]}); };
  auto interval = [](const Interval& a) { return Json{{"min", a.min}, {"max", a.max}}; };
  auto pair = [](const Interval& a, const Interval& b) {
    return Json{{"min", json_numbers({a.min, b.min})}, {"max", json_numbers({a.max, b.max})}};
  };
  const bool uniform = p.collocation.nodes == NodeDistribution::kUniform;
  // the grid before refinement added points
  j["collocation"] = {{"points", p.collocation.points},
                      {"nodes", uniform ? "uniform" : "chebyshev_gauss_lobatto"}};
  Json& obstacles = j["obstacles"] = Json::array();
  for (std::size_t k = 0; k < p.obstacles.size(); ++k) {
    const Superellipsoid& ob = p.obstacles[k];
    Json o = {{"name", ob.name.empty() ? "obstacle " + std::to_string(k + 1) : ob.name},
              {"center", vec3(ob.center)},
              {"semi_axes", vec3(ob.semi_axes)},
              {"exponents", vec3(ob.exponents)}};
    if (ob.moving()) {
      // a moving obstacle: `center` is where it is at the reference time (docs/scenario.md)
      if (ob.motion.kind == ObstacleMotionKind::kConstantVelocity) {
        o["motion"] = {{"velocity", vec3(ob.motion.velocity)},
                       {"reference_time", ob.motion.reference_time}};
      } else {
        o["motion"] = {{"path", ob.motion.description}};
      }
    }
    obstacles.push_back(std::move(o));
  }
  j["safety_margin"] = {
      {"value", p.safety_margin.value},
      {"kind", p.safety_margin.kind == SafetyMarginKind::kDistance ? "distance" : "level_set"}};
  const BoundsSpec& b = p.bounds;
  j["bounds"] = {{"position", {{"min", vec3(b.position_min)}, {"max", vec3(b.position_max)}}},
                 {"attitude", pair(b.pitch, b.roll)},
                 {"rates", pair(b.pitch_rate, b.roll_rate)},
                 {"thrust", interval(b.thrust)},
                 {"torques", pair(b.pitch_torque, b.roll_torque)},
                 {"speed", {{"max", b.max_speed}}},
                 {"min_lift_acceleration", b.min_lift_acceleration}};
}

}  // namespace

Json plan_summary_document(const Scenario& scenario, const PlanResult& r, const PlanRunInfo& info) {
  Json j = {{"format", "flatquad-plan-summary"},
            {"version", 1},
            {"scenario", scenario.name},
            {"scenario_file", scenario.file},
            {"status", to_string(r.status)},
            {"verified", r.status == PlanStatus::kVerified},
            {"message", r.message},
            {"method", to_string(r.method)},
            {"cost", info.cost}};
  j["solver"] = {{"requested", info.solver},
                 {"name", r.solve.solver},
                 {"linear_solver", r.solve.linear_solver},
                 {"status", nlp::to_string(r.solve.status)},
                 {"message", r.solve.message},
                 {"iterations", r.solve.iterations},
                 {"solves", r.solves},
                 {"total_iterations", r.total_iterations},
                 {"starts_abandoned", r.starts_abandoned},
                 {"max_constraint_violation", r.solve.max_constraint_violation}};
  j["objective"] = r.objective;
  j["horizon"] = r.horizon;
  j["setup_seconds"] = r.setup_seconds;
  j["solve_seconds"] = r.solve_seconds;
  j["num_variables"] = r.num_variables;
  j["num_constraints"] = r.num_constraints;
  j["collocation_times"] = json_numbers(r.collocation_times);
  add_problem_geometry(j, scenario.problem);
  const VerificationReport& v = r.verification;
  Json per_constraint = Json::array();
  for (const auto& c : v.per_constraint) per_constraint.push_back(violation_json(c));
  j["verification"] = {{"passed", v.passed},
                       {"grid_points", v.grid_points},
                       {"tolerance", v.tolerance},
                       {"worst", violation_json(v.worst)},
                       {"min_obstacle_clearance", v.min_obstacle_clearance},
                       {"closest_obstacle", v.closest_obstacle},
                       {"closest_obstacle_time", v.closest_obstacle_time},
                       {"per_constraint", std::move(per_constraint)}};
  const VehicleParameters& veh = scenario.problem.vehicle;
  j["vehicle"] = {{"mass", veh.mass},
                  {"inertia", json_numbers({veh.inertia_x, veh.inertia_y, veh.inertia_z})},
                  {"arm_length", veh.arm_length},
                  {"gravity", veh.gravity}};
  j["csv"] = {{"path", info.csv_path}, {"rows", info.csv_rows}};
  j["trajectory"] = r.trajectory.is_bspline() ? trajectory_json(r.trajectory.bspline()) : Json();
  return j;
}

Json trajectory_json(const FlatTrajectory& tr) {
  return {{"kind", "bspline"},
          {"intervals", tr.knots().intervals()},
          {"order", tr.knots().order()},
          {"smoothness", tr.knots().smoothness()},
          {"t0", tr.t0()},
          {"tf", tr.tf()},
          {"knots", json_numbers(tr.knots().knots())},
          {"control_points",
           {{"x", json_numbers(to_std(tr.control_points(0)))},
            {"y", json_numbers(to_std(tr.control_points(1)))},
            {"z", json_numbers(to_std(tr.control_points(2)))}}}};
}

std::string plan_report_text(const Scenario& scenario, const PlanResult& r,
                             const PlanRunInfo& info) {
  auto num = [](double v, const char* f = "%.6g") {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return std::string(buf);
  };
  std::string s;
  auto row = [&s](const std::string& label, const std::string& text) {
    s += "  " + label + std::string(label.size() < 14 ? 14 - label.size() : 1, ' ') + text + "\n";
  };
  s += "flatquad-plan: " + scenario.name + " (" + scenario.file + ")\n";
  row("status", status_with_message(to_string(r.status), r.message));
  row("method", std::string(to_string(r.method)) + ", cost " + info.cost);
  row("solver", (r.solve.solver.empty() ? info.solver : r.solve.solver) + ": " +
                    nlp::to_string(r.solve.status) +
                    (r.solve.message.empty() ? "" : " (" + r.solve.message + ")") + ", " +
                    std::to_string(r.solve.iterations) + " iterations, " +
                    std::to_string(r.solves) + " solve(s), " + std::to_string(r.total_iterations) +
                    " iterations in total");
  row("objective", num(r.objective));
  row("horizon", num(r.horizon) + " s");
  row("time", num(r.solve_seconds, "%.3f") + " s solving, " + num(r.setup_seconds, "%.3f") +
                  " s setting up");
  row("size", std::to_string(r.num_variables) + " variables, " + std::to_string(r.num_constraints) +
                  " constraints, " + std::to_string(r.collocation_times.size()) +
                  " collocation points");
  const VerificationReport& v = r.verification;
  if (v.grid_points > 0) {
    std::string worst = v.worst.constraint.empty() ? "-" : v.worst.constraint;
    row("dense check", std::string(v.passed ? "passed" : "FAILED") + " on " +
                           std::to_string(v.grid_points) + " points; worst " + worst + " at t = " +
                           num(v.worst.time, "%.4f") + " s, violation " + num(v.worst.violation) +
                           (v.worst.depth > 0 ? ", " + num(v.worst.depth) + " m deep" : ""));
  }
  if (std::isfinite(v.min_obstacle_clearance)) {
    row("clearance", num(v.min_obstacle_clearance) + " m to " + v.closest_obstacle +
                         " at t = " + num(v.closest_obstacle_time, "%.4f") + " s");
  }
  if (!info.csv_path.empty()) {
    row("output", info.csv_path + " (" + std::to_string(info.csv_rows) + " rows)");
  }
  return s;
}

std::string plan_summary_json(const Scenario& scenario, const PlanResult& result,
                              const PlanRunInfo& info) {
  return json_text(plan_summary_document(scenario, result, info));
}

namespace {

LoadedPlan load_plan_object(const YamlValue& plan) {
  const YamlMap m = plan.open_map();
  const YamlValue format = m.at("format");
  if (format.text() != "flatquad-plan-summary") format.expected("'flatquad-plan-summary'");
  LoadedPlan out;
  out.scenario = m.has("scenario") ? m.at("scenario").text() : "";
  const YamlValue status = m.at("status");
  out.status = status.text();
  if (out.status != "verified" && out.status != "unverified") {
    status.expected("a verified (or unverified) plan");
  }
  const YamlValue tv = m.at("trajectory");
  if (tv.is_null()) tv.expected("the plan's B-spline (this summary has no trajectory)");
  const YamlMap t = tv.open_map();
  const YamlValue kind = t.at("kind");
  if (kind.text() != "bspline") kind.expected("'bspline'");
  const int intervals = static_cast<int>(t.at("intervals").integer(1, 100000));
  const int order = static_cast<int>(t.at("order").integer(2, kMaxSplineOrder));
  const YamlValue smooth_v = t.at("smoothness");
  const int smoothness = static_cast<int>(smooth_v.integer(0, order - 1));
  const double t0 = t.at("t0").number();
  const YamlValue tf_v = t.at("tf");
  const double tf = tf_v.number();
  if (!(tf > t0)) tf_v.expected("tf > t0 = " + format_number(t0));
  const KnotVector kv = KnotVector::clamped_uniform(intervals, order, smoothness);
  if (auto knots = t.find("knots")) {
    const std::vector<double> k = knots->number_list(0, 1000000);
    if (k != kv.knots()) {
      knots->expected("the clamped uniform knots of (intervals, order, smoothness) = (" +
                      std::to_string(intervals) + ", " + std::to_string(order) + ", " +
                      std::to_string(smoothness) + ")");
    }
  }
  const YamlMap cp = t.at("control_points").map({"x", "y", "z"});
  std::array<Eigen::VectorXd, 3> points;
  const char* axes[3] = {"x", "y", "z"};
  const auto nc = static_cast<std::size_t>(kv.num_control_points());
  for (int a = 0; a < 3; ++a) {
    const std::vector<double> v = cp.at(axes[a]).number_list(nc, nc);
    points[static_cast<std::size_t>(a)] =
        Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  }
  out.trajectory = FlatTrajectory(kv, points, t0, tf);
  return out;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

LoadedPlan read_plan_file(const std::string& path) {
  const std::string text = read_text_file(path, "plan file", kMaxPlanBytes);
  if (ends_with(path, ".csv") || ends_with(path, ".CSV")) {
    LoadedPlan out;
    out.trajectory = trajectory_from_samples(read_plan_csv_text(text, path), path);
    out.status = "samples";
    return out;
  }
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw InputError(SourceLocation{path, 1, 1},
                     "(top level): expected a plan summary (flatquad-plan --summary), got an "
                     "empty file");
  }
  const YamlValue root = parse_document(text, path);
  if (!root.is_map())
    root.expected("a plan summary (a JSON object written by flatquad-plan --summary)");
  const YamlMap m = root.open_map();
  if (!m.has("format") && m.has("plan")) return load_plan_object(m.at("plan"));
  if (auto f = m.find("format"); f && f->is_scalar() && f->text() == "flatquad-track-summary") {
    return load_plan_object(m.at("plan"));
  }
  return load_plan_object(root);
}

}  // namespace flatquad::cli

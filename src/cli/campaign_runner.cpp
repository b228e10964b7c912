// One campaign run; see campaign_runner.hpp.
#include "campaign_runner.hpp"

#include <charconv>
#include <chrono>
#include <cmath>
#include <exception>
#include <new>

#include "backends.hpp"
#include "number_format.hpp"
#include "plan_io.hpp"
#include "track_report.hpp"

namespace flatquad::cli::campaign {

namespace {

// Per solver and per controller, the cells after the prefix "<name>.".
const std::vector<std::string> kSolverCells{"status",        "verified",   "cost",
                                            "horizon",       "iterations", "solves",
                                            "min_clearance", "failure",    "plan_seconds"};
const std::vector<std::string> kControllerCells{"status",       "rms_3d",
                                                "max_3d",       "rms_x",
                                                "rms_y",        "rms_z",
                                                "max_x",        "max_y",
                                                "max_z",        "rms_velocity",
                                                "end_time",     "failure",
                                                "clearance",    "clearance_obstacle",
                                                "box_violation"};

// A position [x, y, z] of the run's tree; false when it is not three numbers.
bool read_point(const YAML::Node& tree, const std::string& path, std::array<double, 3>* p) {
  const YAML::Node n = find_at_path(tree, key_path(path));
  if (!n.IsSequence() || n.size() != 3) return false;
  for (std::size_t i = 0; i < 3; ++i) {
    if (!n[i].IsScalar()) return false;
    const std::string& s = n[i].Scalar();
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || ptr != s.data() + s.size()) return false;
    (*p)[i] = v;
  }
  return true;
}

YAML::Node number_list(const std::array<double, 3>& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (double x : v) n.push_back(plain_scalar(format_number(x)));
  return n;
}

YAML::Node scene_yaml(const Scene& scene) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (const SceneObstacle& o : scene.obstacles) {
    YAML::Node m(YAML::NodeType::Map);
    m["name"] = o.name;
    m["center"] = number_list(o.center);
    m["semi_axes"] = number_list(o.semi_axes);
    m["exponents"] = number_list(o.exponents);
    list.push_back(m);
  }
  return list;
}

// The index of each column group in the row.
struct Layout {
  std::size_t drawn = 2;  // after run, seed
  std::size_t status = 0;
  std::size_t solvers = 0;
  std::size_t controllers = 0;
  std::size_t run_seconds = 0;
};

Layout layout(const CampaignSpec& spec, std::size_t drawn_count) {
  Layout l;
  l.status = 2 + drawn_count;
  l.solvers = l.status + 2;
  l.controllers = l.solvers + spec.solvers.size() * kSolverCells.size();
  l.run_seconds = l.controllers + spec.controllers.size() * kControllerCells.size();
  return l;
}

std::size_t drawn_count(const CampaignSpec& spec) {
  return spec.sample.size() + spec.parameters.size() + (spec.draw_noise_seed ? 1 : 0) +
         (spec.scene ? 1 : 0);
}

void fill_plan(std::vector<std::string>& row, std::size_t at, const PlanResult& r) {
  const bool usable = r.status == PlanStatus::kVerified || r.status == PlanStatus::kUnverified;
  row[at + 0] = to_string(r.status);
  row[at + 1] = r.status == PlanStatus::kVerified ? "1" : "0";
  if (usable) {
    row[at + 2] = format_number(r.objective);
    row[at + 3] = format_number(r.horizon);
    if (r.has_trajectory()) row[at + 6] = format_number(r.verification.min_obstacle_clearance);
  }
  row[at + 4] = std::to_string(r.total_iterations);
  row[at + 5] = std::to_string(r.solves);
  if (r.status != PlanStatus::kVerified) row[at + 7] = plan_failure_reason(r);
  row[at + 8] = format_number(r.setup_seconds + r.solve_seconds);
}

void fill_track(std::vector<std::string>& row, std::size_t at, const TrackOutcome& o) {
  row[at + 0] = o.status();
  const SimulationResult& r = o.result;
  if (o.error.empty() && !r.samples.empty()) {
    const TrackingMetrics& m = r.metrics;
    row[at + 1] = format_number(m.rms_error_3d);
    row[at + 2] = format_number(m.max_error_3d);
    for (int i = 0; i < 3; ++i) {
      row[at + 3 + static_cast<std::size_t>(i)] = format_number(m.rms_error[i]);
      row[at + 6 + static_cast<std::size_t>(i)] = format_number(m.max_abs_error[i]);
    }
    row[at + 9] = format_number(m.rms_velocity_error);
    row[at + 10] = format_number(r.end_time);
    // the flown path's clearance (empty without obstacles) and box excursion
    if (std::isfinite(o.clearance.nominal.distance)) {
      row[at + 12] = format_number(o.clearance.nominal.distance);
      row[at + 13] = o.clearance.nominal_obstacle;
    }
    row[at + 14] = format_number(o.clearance.box_violation);
  }
  if (!o.ok()) row[at + 11] = o.error.empty() ? r.message : o.error;
  if (o.collided()) {
    row[at + 11] = "entered " + o.clearance.nominal_obstacle +
                   " at t = " + format_short(o.clearance.nominal.t) + " s";
  }
}

TrackOutcome track_one(const Scenario& s, ControllerKind kind, const FlatTrajectory& reference) {
  TrackOutcome o;
  o.controller = kind;
  try {
    o.result = run_tracking(s.track, kind, s.problem.vehicle, reference);
  } catch (const Error& e) {
    o.error = e.what();
  }
  const auto& bounds = s.problem.bounds;
  o.clearance = flown_path_clearance(o.result.samples, s.problem.obstacles, s.problem.safety_margin,
                                     bounds.position_min, bounds.position_max);
  o.fail_on_collision = s.track.fail_on_collision;
  return o;
}

}  // namespace

std::vector<std::string> run_columns(const CampaignSpec& spec) {
  std::vector<std::string> c{"run", "seed"};
  for (const auto& e : spec.sample) c.push_back(e.path);
  for (const auto& p : spec.parameters) c.push_back("parameters." + p.name);
  if (spec.draw_noise_seed) c.emplace_back("track.plant.noise.seed");
  if (spec.scene) c.emplace_back("scene.obstacles");
  c.emplace_back("run_status");
  c.emplace_back("run_message");
  for (const auto& s : spec.solvers) {
    for (const auto& cell : kSolverCells) c.push_back(s + "." + cell);
  }
  for (const auto k : spec.controllers) {
    for (const auto& cell : kControllerCells) c.push_back(std::string(to_string(k)) + "." + cell);
  }
  c.emplace_back("run_seconds");
  return c;
}

RealizedRun realize_run(const CampaignSpec& spec, long long index) {
  RealizedRun r;
  r.seed = run_seed(spec.seed, static_cast<std::uint64_t>(index));
  YAML::Node tree = YAML::Load(spec.run_base_text);
  for (const SampleEntry& e : spec.sample) {
    Stream stream(r.seed, "sample " + e.path);
    if (e.distribution.kind == Distribution::Kind::kChoice) {
      const ScalarValue& c = e.choices[e.distribution.draw_choice(stream)];
      r.drawn.push_back(c.text);
      set_at_path(tree, e.steps, c.node());
    } else {
      r.drawn.push_back(format_number(e.distribution.draw(stream)));
      set_at_path(tree, e.steps, plain_scalar(r.drawn.back()));
    }
  }
  for (const ParameterEntry& p : spec.parameters) {
    Stream stream(r.seed, "parameter " + p.name);
    const double v = p.distribution.draw(stream);
    r.drawn.push_back(format_number(v));
    r.constants.push_back({p.name, v});
  }
  if (spec.draw_noise_seed) {
    Stream stream(r.seed, "noise seed");
    r.drawn.push_back(std::to_string(stream.next() >> 32));
    set_at_path(tree, key_path("track.plant.noise.seed"), plain_scalar(r.drawn.back()));
  }
  if (spec.scene) {
    std::array<double, 3> start{0, 0, 0}, goal{0, 0, 0};
    if (!read_point(tree, "plan.start.position", &start) ||
        !read_point(tree, "plan.goal.position", &goal)) {
      r.invalid_status = kRunInvalidScenario;
      r.invalid_message = "scene: plan.start.position and plan.goal.position must be 3 numbers";
      r.drawn.emplace_back("0");
    } else {
      Stream stream(r.seed, "scene");
      const Scene scene = generate_scene(*spec.scene, stream, start, goal);
      r.drawn.push_back(std::to_string(scene.obstacles.size()));
      if (!scene.complete()) {
        r.invalid_status = kRunSceneIncomplete;
        r.invalid_message = "placed " + std::to_string(scene.obstacles.size()) + " of " +
                            std::to_string(scene.wanted) + " obstacles in " +
                            std::to_string(scene.attempts) + " attempts";
      }
      set_at_path(tree, key_path("plan.obstacles"), scene_yaml(scene));
    }
  }
  r.scenario_text = emit_yaml(tree);
  return r;
}

std::optional<FlatTrajectory> plan_reference(const CampaignSpec& spec, std::string* why) {
  LoadOptions load = spec.load_options();
  load.disturbance_constants = spec.central_constants();
  const Scenario s = load_scenario_text(spec.run_base_text, spec.base_label, load);
  PlanResult r;
  try {
    r = run_planner(s.problem, s.planner);
  } catch (const Error& e) {
    *why = std::string("the planner rejected the problem: ") + e.what();
    return std::nullopt;
  }
  const bool usable = r.status == PlanStatus::kVerified || r.status == PlanStatus::kUnverified;
  if (!usable || !r.has_trajectory()) {
    *why = plan_failure_reason(r);
    return std::nullopt;
  }
  if (!r.trajectory.is_bspline()) {
    *why = "the reference must be a B-spline plan (method flat) to be tracked";
    return std::nullopt;
  }
  *why = std::string(to_string(r.status)) + ", J = " + format_short(r.objective) + ", " +
         std::to_string(r.total_iterations) + " iterations in " + std::to_string(r.solves) +
         (r.solves == 1 ? " solve" : " solves");
  return r.trajectory.bspline();
}

bool row_failed(const CampaignSpec& spec, const std::vector<std::string>& row) {
  const Layout at = layout(spec, drawn_count(spec));
  if (row.size() <= at.run_seconds) return true;
  if (row[at.status] != kRunOk) return true;
  for (std::size_t k = 0; k < spec.solvers.size(); ++k) {
    if (row[at.solvers + k * kSolverCells.size()] != "verified") return true;
  }
  for (std::size_t k = 0; k < spec.controllers.size(); ++k) {
    if (row[at.controllers + k * kControllerCells.size()] != "ok") return true;  // collided too
  }
  return false;
}

std::vector<std::string> execute_run(const RunContext& context, long long index) {
  const auto start = std::chrono::steady_clock::now();
  const CampaignSpec& spec = *context.spec;
  const std::size_t n_drawn = drawn_count(spec);
  const Layout at = layout(spec, n_drawn);
  std::vector<std::string> row(at.run_seconds + 1);
  row[0] = std::to_string(index);
  row[1] = std::to_string(run_seed(spec.seed, static_cast<std::uint64_t>(index)));
  row[at.status] = kRunOk;
  try {
    const RealizedRun run = realize_run(spec, index);
    for (std::size_t k = 0; k < run.drawn.size() && k < n_drawn; ++k)
      row[at.drawn + k] = run.drawn[k];
    if (!run.invalid_status.empty()) {
      row[at.status] = run.invalid_status;
      row[at.status + 1] = run.invalid_message;
    } else {
      LoadOptions load = spec.load_options();
      load.disturbance_constants = run.constants;
      std::optional<Scenario> scenario;
      try {
        scenario = load_scenario_text(run.scenario_text,
                                      spec.file + " run " + std::to_string(index), load);
      } catch (const InputError& e) {
        row[at.status] = kRunInvalidScenario;
        row[at.status + 1] = e.message();
      }
      if (scenario) {
        const Scenario& s = *scenario;
        std::optional<FlatTrajectory> planned;
        for (std::size_t k = 0; k < spec.solvers.size(); ++k) {
          PlanningProblem problem = s.problem;
          problem.solver.name = spec.solvers[k];
          const std::size_t cell = at.solvers + k * kSolverCells.size();
          PlanResult r;
          try {
            r = run_planner(problem, s.planner);
          } catch (const Error& e) {
            r.status = PlanStatus::kInvalidProblem;
            r.message = e.what();
          }
          fill_plan(row, cell, r);
          const bool usable =
              r.status == PlanStatus::kVerified || r.status == PlanStatus::kUnverified;
          if (k == 0 && usable && r.trajectory.is_bspline()) planned = r.trajectory.bspline();
        }
        const FlatTrajectory* reference = nullptr;
        if (spec.mode == Mode::kTrack && context.reference) reference = &*context.reference;
        if (spec.mode == Mode::kPlanAndTrack && planned) reference = &*planned;
        for (std::size_t k = 0; k < spec.controllers.size(); ++k) {
          const std::size_t cell = at.controllers + k * kControllerCells.size();
          if (!reference) {
            row[cell] = kNoPlan;
            continue;
          }
          fill_track(row, cell, track_one(s, spec.controllers[k], *reference));
        }
      }
    }
  } catch (const std::bad_alloc&) {
    row[at.status] = kRunInternalError;
    row[at.status + 1] = "out of memory";
  } catch (const std::exception& e) {
    row[at.status] = kRunInternalError;
    row[at.status + 1] = e.what();
  }
  row[at.run_seconds] = format_number(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return row;
}

}  // namespace flatquad::cli::campaign

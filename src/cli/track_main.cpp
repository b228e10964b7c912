// flatquad-track: tracks a scenario's plan with the flatness-based controllers (docs/cli.md).
//
//   flatquad-track scenario.yaml [--plan plan.json] [-o out/] [--controller rff[,fb,...]]
//                  [--solver ipopt|nlopt] [--quiet]
//
// Plans in-process when no plan is given. Writes track_<name>.csv per controller and
// summary.json into the output directory. Exit codes: 0 every run completed within the
// divergence threshold, 1 a planning or tracking failure, 2 bad input (docs/errors.md).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "flatquad/solvers/blas_threads.hpp"

#include "atomic_file.hpp"
#include "backends.hpp"
#include "cli_common.hpp"
#include "command_line.hpp"
#include "number_format.hpp"
#include "plan_io.hpp"
#include "scenario.hpp"
#include "track_replan.hpp"
#include "track_report.hpp"
#include "yaml_view.hpp"

namespace cli = flatquad::cli;
namespace fs = std::filesystem;
using flatquad::ControllerKind;
using flatquad::PlanStatus;

namespace {

std::vector<ControllerKind> parse_controllers(const std::string& list) {
  std::vector<ControllerKind> out;
  std::stringstream ss(list);
  std::string item;
  std::vector<std::string> names;
  for (const ControllerKind k : flatquad::kControllerKinds) names.emplace_back(to_string(k));
  while (std::getline(ss, item, ',')) {
    ControllerKind kind = ControllerKind::kFeedback;
    if (!flatquad::controller_kind_from_string(item, &kind)) {
      const std::string hint = cli::closest_match(item, names);
      throw cli::InputError({"command line", 0, 0},
                            "--controller: expected " + cli::join_alternatives(names) +
                                " (comma-separated), got '" + item + "'" +
                                (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
    }
    if (std::find(out.begin(), out.end(), kind) == out.end()) out.push_back(kind);
  }
  if (out.empty()) {
    throw cli::InputError({"command line", 0, 0}, "--controller: expected at least one controller");
  }
  return out;
}

std::string track_summary_json(const cli::Scenario& scenario,
                               const std::vector<cli::TrackOutcome>& outcomes,
                               const flatquad::FlatTrajectory& reference,
                               const std::string& plan_file, const flatquad::PlanResult* planned,
                               const cli::PlanRunInfo& plan_info, const std::string& plan_status,
                               const cli::ReplanRun* replan) {
  using cli::Json;
  const bool all_ok = std::all_of(outcomes.begin(), outcomes.end(),
                                  [](const cli::TrackOutcome& o) { return o.ok(); });
  const auto& track = scenario.track;
  Json disturbances = Json::object();
  for (std::size_t i = 0; i < 5; ++i) {
    disturbances[cli::kDisturbanceChannels[i]] = track.disturbance_expressions[i];
  }
  const auto& n = track.plant.noise;
  Json controllers = Json::array();
  for (const auto& o : outcomes) controllers.push_back(cli::outcome_json(o));
  Json j = {{"format", "flatquad-track-summary"},
            {"version", 1},
            {"scenario", scenario.name},
            {"scenario_file", scenario.file},
            {"status", all_ok ? "ok" : "failed"},
            {"reference",
             {{"source", plan_file.empty() ? "planned" : "file"},
              {"file", plan_file},
              {"t0", reference.t0()},
              {"tf", reference.tf()}}},
            {"plant",
             {{"arm_length_error", track.plant.arm_length_error},
              {"disturbances", std::move(disturbances)},
              {"noise",
               {{"position", n.position},
                {"velocity", n.velocity},
                {"attitude", n.attitude},
                {"rates", n.rates},
                {"seed", static_cast<long long>(n.seed)}}}}},
            {"control_rate", track.simulation.control_rate},
            {"output_rate", track.simulation.output_rate},
            {"controllers", std::move(controllers)}};
  if (replan != nullptr) j["replan"] = cli::replan_json(track.replan, *replan);
  if (planned) {
    j["plan"] = cli::plan_summary_document(scenario, *planned, plan_info);
  } else {
    j["plan"] = {{"format", "flatquad-plan-summary"},
                 {"version", 1},
                 {"scenario", scenario.name},
                 {"status", plan_status == "samples" ? "verified" : plan_status},
                 {"source_file", plan_file},
                 {"trajectory", cli::trajectory_json(reference)}};
  }
  return cli::json_text(j);
}

int run(int argc, char** argv) {
  CLI::App app{"Tracks a planned trajectory with flatness-based controllers (docs/cli.md)",
               "flatquad-track"};
  std::string scenario_path, plan_file, out_dir = "out", controllers, solver;
  bool quiet = false;
  app.add_option("scenario", scenario_path, "scenario YAML file with a track section")->required();
  app.add_option("--plan", plan_file,
                 "plan summary from flatquad-plan --summary (or a summary.json, or a plan CSV)");
  app.add_option("-o,--output", out_dir, "output directory")->capture_default_str();
  app.add_option("--controller", controllers,
                 "controllers to run: fb, ff, rfb, rff, fb_dob, ff_dob (comma list)");
  app.add_option("--solver", solver, "override plan.solver.name when planning in-process")
      ->check(CLI::IsMember({"ipopt", "nlopt"}));
  app.add_flag("-q,--quiet", quiet, "print nothing on success");
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose,
               "print the planner's progress (one line per solve) on stderr");
  if (const auto code = cli::parse_command_line(app, argc, argv, "flatquad-track")) return *code;

  cli::Scenario scenario;
  cli::LoadedPlan loaded;
  try {
    std::error_code ec;
    if (out_dir.empty()) throw cli::InputError({"command line", 0, 0}, "-o: expected a directory");
    if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec)) {
      throw cli::InputError({"command line", 0, 0},
                            "-o: expected a directory, got the file '" + out_dir + "'");
    }
    cli::LoadOptions load;
    load.require_plan = plan_file.empty();
    load.require_track = true;
    load.require_flat_method = plan_file.empty();
    scenario = cli::load_scenario_file(scenario_path, load);
    if (!controllers.empty()) scenario.track.controllers = parse_controllers(controllers);
    if (!solver.empty()) scenario.problem.solver.name = solver;
    if (!plan_file.empty() && scenario.track.replan.enabled) {
      throw cli::InputError({scenario.file, 0, 0},
                            "track.replan: replanning plans in-process; drop --plan " + plan_file);
    }
    if (!plan_file.empty()) {
      loaded = cli::read_plan_file(plan_file);
      if (loaded.status == "unverified") {
        cli::print_warning(plan_file +
                           ": the plan is UNVERIFIED (it violates a constraint between "
                           "collocation points)");
      } else if (loaded.status == "samples") {
        cli::print_warning(plan_file +
                           ": reference rebuilt from CSV samples (C4 interpolation); "
                           "a plan summary (--summary plan.json) reloads the plan exactly");
      }
    }
  } catch (const cli::InputError& e) {
    cli::print_error(e.what());
    return cli::kExitBadInput;
  }

  flatquad::FlatTrajectory reference;
  cli::ReplanRun replan_run;
  const bool replanning = scenario.track.replan.enabled;
  flatquad::PlanResult planned;
  cli::PlanRunInfo plan_info;
  bool have_planned = false;
  if (plan_file.empty()) {
    try {
      cli::PlannerLog log;
      if (verbose) {
        log = [](const std::string& line) { std::cerr << "flatquad-track: " << line << "\n"; };
      }
      if (scenario.track.replan.enabled) {
        // the first plan knows the obstacles sensed at t0; the replans follow (track_replan.hpp)
        replan_run = cli::run_replanning(scenario, log);
        planned = replan_run.first;
      } else {
        planned = cli::run_planner(scenario.problem, scenario.planner, log);
      }
    } catch (const flatquad::Error& e) {
      cli::print_error(scenario.file + ": the planner rejected the problem: " + e.what());
      return cli::kExitBadInput;
    }
    plan_info.cost = cli::cost_name(scenario.problem.cost);
    plan_info.solver = scenario.problem.solver.name;
    if (planned.status == PlanStatus::kInvalidProblem) {
      cli::print_error(scenario.file + ": the planner rejected the problem: " + planned.message);
      return cli::kExitBadInput;
    }
    const bool usable =
        planned.status == PlanStatus::kVerified || planned.status == PlanStatus::kUnverified;
    if (!usable || !planned.trajectory.is_bspline()) {
      std::cout << cli::plan_report_text(scenario, planned, plan_info);
      cli::print_error(scenario.file + ": planning failed: " +
                       cli::status_with_message(to_string(planned.status), planned.message) +
                       "; nothing to track");
      return cli::kExitFailure;
    }
    if (planned.status == PlanStatus::kUnverified) {
      cli::print_warning("tracking an UNVERIFIED plan (verify.on_violation is warn)");
    }
    reference = planned.trajectory.bspline();
    have_planned = true;
    if (!quiet) {
      std::cout << cli::plan_report_text(scenario, planned, plan_info);
      if (replanning) std::cout << cli::replan_report_text(scenario.track.replan, replan_run);
      std::cout << "\n";
    }
  } else {
    reference = loaded.trajectory;
  }

  std::vector<cli::TrackOutcome> outcomes;
  for (const ControllerKind kind : scenario.track.controllers) {
    cli::TrackOutcome o;
    o.controller = kind;
    try {
      o.result = replanning
                     ? cli::run_tracking(scenario.track, kind, scenario.problem.vehicle,
                                         replan_run.reference)
                     : cli::run_tracking(scenario.track, kind, scenario.problem.vehicle, reference);
    } catch (const flatquad::Error& e) {
      o.error = e.what();
    }
    o.csv_path = (fs::path(out_dir) / ("track_" + std::string(to_string(kind)) + ".csv")).string();
    const auto& bounds = scenario.problem.bounds;
    o.clearance = flatquad::flown_path_clearance(o.result.samples, scenario.problem.obstacles,
                                                 scenario.problem.safety_margin,
                                                 bounds.position_min, bounds.position_max);
    o.fail_on_collision = scenario.track.fail_on_collision;
    outcomes.push_back(std::move(o));
  }

  try {
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (!fs::is_directory(out_dir)) {
      throw flatquad::Error("cannot create the output directory '" + out_dir +
                            "': " + ec.message());
    }
    for (const auto& o : outcomes) {
      cli::write_file_atomically(o.csv_path,
                                 cli::track_csv(o.result, o.controller, scenario.problem.vehicle));
    }
    if (replanning) {
      cli::write_file_atomically((fs::path(out_dir) / "replans.csv").string(),
                                 cli::replans_csv(replan_run));
      cli::write_file_atomically(
          (fs::path(out_dir) / "replan_obstacles.csv").string(),
          cli::replan_obstacles_csv(scenario, replan_run, scenario.track.simulation.output_rate));
      cli::write_file_atomically((fs::path(out_dir) / "replan_segments.csv").string(),
                                 cli::replan_segments_csv(replan_run));
    }
    const std::string summary_path = (fs::path(out_dir) / "summary.json").string();
    cli::write_file_atomically(
        summary_path, track_summary_json(scenario, outcomes, reference, plan_file,
                                         have_planned ? &planned : nullptr, plan_info,
                                         loaded.status, replanning ? &replan_run : nullptr));
  } catch (const flatquad::Error& e) {
    cli::print_error(e.what());
    return cli::kExitFailure;
  }

  const bool all_ok = std::all_of(outcomes.begin(), outcomes.end(),
                                  [](const cli::TrackOutcome& o) { return o.ok(); });
  if (!quiet || !all_ok) {
    std::cout << "flatquad-track: " << scenario.name << " (" << scenario.file << "), reference "
              << (plan_file.empty() ? "planned in-process" : plan_file) << ", t in ["
              << reference.t0() << ", " << reference.tf() << "] s, outputs in " << out_dir << "/\n"
              << cli::track_table(outcomes) << std::flush;
  }
  for (const auto& o : outcomes) {
    const std::string name = to_string(o.controller);
    if (o.collided()) {
      const std::string what = name + ": the flown path entered " + o.clearance.nominal_obstacle +
                               " (" + cli::format_short(o.clearance.nominal.distance) +
                               " m at t = " + cli::format_short(o.clearance.nominal.t) + " s)";
      if (o.ok()) {
        cli::print_warning(what);
      } else {
        cli::print_error(what + " and track.fail_on_collision is set");
      }
      continue;
    }
    if (o.ok()) continue;
    if (!o.error.empty()) {
      cli::print_error(name + ": tracking could not start: " + o.error);
    } else {
      const flatquad::State& X = o.result.failure_state;
      std::string state;
      for (int i = 0; i < 10; ++i) state += (i ? ", " : "") + cli::format_number(X[i]);
      cli::print_error(name +
                       ": tracking failed at t = " + cli::format_number(o.result.failure_time) +
                       " s: " + o.status() + ": " + o.result.message + "; state [" + state + "]");
    }
  }
  return all_ok ? cli::kExitOk : cli::kExitFailure;
}

}  // namespace

int main(int argc, char** argv) {
  // One BLAS thread before any solver call: faster on small or loaded machines, and the same
  // iteration counts on every run (solvers/blas_threads.hpp, docs/performance.md).
  flatquad::set_blas_threads(1);
  cli::install_signal_cleanup();
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    cli::print_error("out of memory");
    return cli::kExitFailure;
  } catch (const std::exception& e) {
    cli::print_error(std::string("internal error: ") + e.what());
    return cli::kExitFailure;
  } catch (...) {
    cli::print_error("internal error");
    return cli::kExitFailure;
  }
}

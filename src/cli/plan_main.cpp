// flatquad-plan: plans the optimal trajectory of a scenario file (docs/cli.md).
//
//   flatquad-plan scenario.yaml [-o plan.csv] [--summary plan.json] [--solver ipopt|nlopt]
//                 [--rate HZ] [--save-failed] [--quiet]
//
// Exit codes: 0 planned and verified (or unverified with on_violation: warn), 1 solver or dense
// verification failed, 2 bad input (docs/errors.md).
#include <CLI/CLI.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>

#include "flatquad/solvers/blas_threads.hpp"

#include "atomic_file.hpp"
#include "backends.hpp"
#include "cli_common.hpp"
#include "command_line.hpp"
#include "number_format.hpp"
#include "plan_io.hpp"
#include "scenario.hpp"

namespace cli = flatquad::cli;
using flatquad::PlanResult;
using flatquad::PlanStatus;

namespace {

constexpr double kMaxCsvRows = 1e7;

std::string failed_path(const std::string& csv) {
  std::filesystem::path p(csv);
  const std::string stem = p.stem().string();
  return (p.parent_path() / (stem + ".failed.csv")).string();
}

int run(int argc, char** argv) {
  CLI::App app{"Plans an optimal flatness-based quadrotor trajectory (docs/cli.md)",
               "flatquad-plan"};
  std::string scenario_path, output = "plan.csv", summary, solver;
  double rate = 100.0;
  bool quiet = false, save_failed = false;
  app.add_option("scenario", scenario_path, "scenario YAML file (docs/scenario.md)")->required();
  app.add_option("-o,--output", output, "plan CSV to write")->capture_default_str();
  app.add_option("--summary", summary,
                 "JSON summary to write (reloadable by flatquad-track --plan)");
  app.add_option("--solver", solver, "override plan.solver.name")
      ->check(CLI::IsMember({"ipopt", "nlopt"}));
  app.add_option("--rate", rate, "CSV sample rate [Hz]")->capture_default_str();
  app.add_flag("--save-failed", save_failed,
               "when planning fails, write the solver's last iterate to <output stem>.failed.csv");
  app.add_flag("-q,--quiet", quiet, "print nothing on success");
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose,
               "print the planner's progress (one line per solve) on stderr");
  if (const auto code = cli::parse_command_line(app, argc, argv, "flatquad-plan")) return *code;

  cli::Scenario scenario;
  try {
    if (!(std::isfinite(rate) && rate > 0.0)) {
      throw cli::InputError({"command line", 0, 0},
                            "--rate: expected a rate > 0 [Hz], got " + cli::format_number(rate));
    }
    cli::check_output_file(output, "-o");
    if (!summary.empty()) {
      cli::check_output_file(summary, "--summary");
      if (std::filesystem::absolute(summary) == std::filesystem::absolute(output)) {
        throw cli::InputError(
            {"command line", 0, 0},
            "--summary: expected a file different from -o, got '" + summary + "'");
      }
    }
    scenario = cli::load_scenario_file(scenario_path, {true, false});
    if (!solver.empty()) scenario.problem.solver.name = solver;
    const double longest = scenario.problem.horizon.free ? scenario.problem.horizon.max
                                                         : scenario.problem.horizon.duration;
    if (longest * rate > kMaxCsvRows) {
      throw cli::InputError({"command line", 0, 0},
                            "--rate: expected at most 1e7 CSV rows, got about " +
                                cli::format_number(std::ceil(longest * rate)) + " (horizon " +
                                cli::format_number(longest) + " s)");
    }
  } catch (const cli::InputError& e) {
    cli::print_error(e.what());
    return cli::kExitBadInput;
  }

  PlanResult result;
  try {
    cli::PlannerLog log;
    if (verbose)
      log = [](const std::string& line) { std::cerr << "flatquad-plan: " << line << "\n"; };
    result = cli::run_planner(scenario.problem, scenario.planner, log);
  } catch (const flatquad::Error& e) {
    cli::print_error(scenario.file + ": the planner rejected the problem: " + e.what());
    return cli::kExitBadInput;
  }
  if (result.status == PlanStatus::kInvalidProblem) {
    cli::print_error(scenario.file + ": the planner rejected the problem: " + result.message);
    return cli::kExitBadInput;
  }

  cli::PlanRunInfo info;
  info.cost = cli::cost_name(scenario.problem.cost);
  info.solver = scenario.problem.solver.name;
  const bool usable =
      result.status == PlanStatus::kVerified || result.status == PlanStatus::kUnverified;
  const flatquad::PlannedTrajectory& planned = result.trajectory;
  const double t0 = scenario.problem.t0;
  const double tf = t0 + result.horizon;

  int exit_code = usable ? cli::kExitOk : cli::kExitFailure;
  try {
    if (usable && planned && result.horizon > 0.0) {
      const std::string csv = cli::plan_csv([&planned](double t) { return planned.jet(t); }, t0, tf,
                                            scenario.problem.vehicle, rate);
      info.csv_path = output;
      info.csv_rows = static_cast<int>(cli::sample_times(t0, tf, rate).size());
      cli::write_file_atomically(output, csv);
    } else if (!usable && save_failed && result.last_iterate) {
      // The solver's last iterate, kept for diagnosis when the plan failed.
      const flatquad::PlannedTrajectory& last = result.last_iterate;
      const std::string path = failed_path(output);
      cli::write_file_atomically(
          path, cli::plan_csv([&last](double t) { return last.jet(t); }, last.t0(), last.tf(),
                              scenario.problem.vehicle, rate));
      cli::print_warning("the solver's last iterate (NOT a valid plan) is in " + path);
    }
    if (!summary.empty()) {
      cli::write_file_atomically(summary, cli::plan_summary_json(scenario, result, info));
    }
  } catch (const flatquad::Error& e) {
    cli::print_error(e.what());
    return cli::kExitFailure;
  }

  if (!quiet || !usable) std::cout << cli::plan_report_text(scenario, result, info) << std::flush;
  if (result.status == PlanStatus::kUnverified) {
    cli::print_warning("UNVERIFIED PLAN: " + result.verification.worst.constraint +
                       " is violated between collocation points at t = " +
                       cli::format_short(result.verification.worst.time) + " s by " +
                       cli::format_short(result.verification.worst.violation) + " (" +
                       cli::format_short(result.verification.worst.depth) +
                       " m deep); written anyway because verify.on_violation is warn");
  }
  if (!usable) {
    cli::print_error(scenario.file + ": planning failed: " + cli::plan_failure_reason(result));
  }
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  // One BLAS thread before any solver call: faster on small or loaded machines, and the same
  // iteration counts on every run (solvers/blas_threads.hpp, docs/performance.md).
  flatquad::set_blas_threads(1);
  cli::install_signal_cleanup();
  return cli::run_guarded(&run, argc, argv);
}

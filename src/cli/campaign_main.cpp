// flatquad-campaign: Monte Carlo campaigns over vehicles, disturbances and scenes
// (docs/campaign.md, docs/cli.md).
//
//   flatquad-campaign campaign.yaml -o DIR [--runs N] [--jobs J] [--shard K/N] [--seed S]
//                     [--resume] [--quiet] [--no-plots]
//   flatquad-campaign merge DIR... -o DIR [--quiet] [--no-plots]
//   flatquad-campaign scenario campaign.yaml (--run I | --reference) [-o FILE] [--runs N]
//                     [--seed S]
//
// Exit codes: 0 every run of the campaign (or shard) is in DIR (runs that failed are results,
// recorded in runs.csv), 1 the reference of mode track could not be planned or an output could
// not be written, 2 bad input; interrupted by SIGINT or SIGTERM it stops taking runs, lets
// the running ones finish, leaves a resumable directory and dies of the signal.
#include <CLI/CLI.hpp>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <set>
#include <thread>

#include "flatquad/solvers/blas_threads.hpp"

#include "atomic_file.hpp"
#include "campaign_merge.hpp"
#include "campaign_pool.hpp"
#include "campaign_results.hpp"
#include "campaign_runner.hpp"
#include "campaign_scenario.hpp"
#include "campaign_summary.hpp"
#include "cli_common.hpp"
#include "command_line.hpp"
#include "number_format.hpp"
#include "yaml_view.hpp"

namespace cli = flatquad::cli;
namespace cp = flatquad::cli::campaign;
namespace fs = std::filesystem;

namespace {

// ---- signals: the first SIGINT/SIGTERM/SIGHUP asks for a stop, a second one is handled by the
// atomic-file cleanup of install_signal_cleanup() (remove temporary files, die of the signal).

volatile std::sig_atomic_t g_stop_signal = 0;
std::atomic<bool> g_stop{false};
struct sigaction g_previous[32];

extern "C" void request_stop(int sig) {
  if (g_stop_signal == 0) {
    g_stop_signal = sig;
    g_stop.store(true);
    static const char msg[] =
        "\nflatquad-campaign: stopping after the runs in progress (again to abandon them)\n";
    const ssize_t ignored = ::write(2, msg, sizeof msg - 1);
    (void)ignored;
    return;
  }
  const struct sigaction& previous = g_previous[sig];
  if (previous.sa_handler != SIG_DFL && previous.sa_handler != SIG_IGN &&
      previous.sa_handler != nullptr) {
    previous.sa_handler(sig);
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void install_stop_handlers() {
  cli::install_signal_cleanup();
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction action {};
    action.sa_handler = &request_stop;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;
    ::sigaction(sig, &action, &g_previous[sig]);
  }
}

/// Dies of the signal that stopped the campaign (exit status 128 + signal for the shell).
[[noreturn]] void die_of_stop_signal() {
  const int sig = g_stop_signal;
  ::signal(sig, SIG_DFL);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, sig);
  ::pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  ::raise(sig);
  std::_Exit(128 + sig);
}

// ---- progress ---------------------------------------------------------------------------------

class Progress {
 public:
  Progress(long long total, long long already, bool quiet)
      : total_(total),
        already_(already),
        quiet_(quiet),
        tty_(::isatty(2) != 0),
        start_(std::chrono::steady_clock::now()),
        last_(start_) {}

  void update(long long done, long long failures, bool final) {
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    // A terminal: redrawn 4 times a second. Otherwise a line every 10 s when runs finished,
    // every minute when none did (a sign of life during long runs).
    if (!final && since < (tty_ ? 0.25 : (done != last_done_ ? 10.0 : 60.0))) return;
    last_ = now;
    last_done_ = done;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
    const long long left = total_ - already_ - done;
    std::string eta = "-";
    if (rate > 0) eta = duration_text(static_cast<double>(left) / rate);
    char line[256];
    std::snprintf(line, sizeof line, "%lld/%lld runs  %.3g runs/s  ETA %s  failures %lld",
                  already_ + done, total_, rate, eta.c_str(), failures);
    if (tty_) {
      const int width = 30;
      const int filled = total_ > 0 ? static_cast<int>(width * (already_ + done) / total_) : width;
      std::string bar(static_cast<std::size_t>(filled), '#');
      bar.resize(width, '-');
      std::cerr << "\r[" << bar << "] " << line << "\x1b[K" << (final ? "\n" : "") << std::flush;
    } else {
      std::cerr << "flatquad-campaign: " << line << "\n" << std::flush;
    }
  }

 private:
  static std::string duration_text(double s) {
    char buf[32];
    if (s < 60) {
      std::snprintf(buf, sizeof buf, "%.0f s", s);
    } else if (s < 3600) {
      std::snprintf(buf, sizeof buf, "%d min %02d s", static_cast<int>(s / 60),
                    static_cast<int>(s) % 60);
    } else {
      std::snprintf(buf, sizeof buf, "%d h %02d min", static_cast<int>(s / 3600),
                    static_cast<int>(s / 60) % 60);
    }
    return buf;
  }

  long long total_, already_;
  long long last_done_ = 0;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point start_, last_;
};

// ---- command line -------------------------------------------------------------------------------

const cli::SourceLocation kCommandLine{"command line", 0, 0};

long long parse_count(const std::string& flag, const std::string& text, long long lo,
                      long long hi) {
  long long v = 0;
  std::size_t used = 0;
  try {
    v = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || v < lo || v > hi) {
    throw cli::InputError(kCommandLine, flag + ": expected an integer in [" + std::to_string(lo) +
                                            ", " + std::to_string(hi) + "], got '" + text + "'");
  }
  return v;
}

std::uint64_t parse_seed(const std::string& text) {
  std::uint64_t v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size()) {
    throw cli::InputError(kCommandLine,
                          "--seed: expected an integer in [0, 18446744073709551615], "
                          "got '" +
                              text + "'");
  }
  return v;
}

void parse_shard(const std::string& text, long long* index, long long* count) {
  const std::size_t slash = text.find('/');
  const auto bad = [&] {
    return cli::InputError(kCommandLine,
                           "--shard: expected K/N with 0 <= K < N (K counts from "
                           "0, e.g. 0/4 ... 3/4), got '" +
                               text + "'");
  };
  if (slash == std::string::npos) throw bad();
  try {
    *index = parse_count("--shard", text.substr(0, slash), 0, 1000000);
    *count = parse_count("--shard", text.substr(slash + 1), 1, 1000000);
  } catch (const cli::InputError&) {
    throw bad();
  }
  if (*index >= *count) throw bad();
}

void prepare_directory(const std::string& dir) {
  std::error_code ec;
  if (dir.empty()) throw cli::InputError(kCommandLine, "-o: expected a directory");
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw cli::InputError(kCommandLine, "-o: expected a directory, got the file '" + dir + "'");
  }
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) {
    throw flatquad::Error("cannot create the output directory '" + dir + "': " + ec.message());
  }
}

void finish_plots(const std::string& dir, bool no_plots, bool quiet) {
  if (no_plots) return;
  const std::string why = cp::draw_plots(dir);
  if (!why.empty()) {
    cli::print_warning("plots not drawn: " + why + "; draw them with scripts/plot_campaign.py " +
                       dir);
  } else if (!quiet) {
    std::cerr << "flatquad-campaign: plots in " << (fs::path(dir) / "plots").string() << "/\n";
  }
}

// ---- flatquad-campaign campaign.yaml -o DIR ----------------------------------------------------

int run_campaign(int argc, char** argv) {
  CLI::App app{
      "Runs a Monte Carlo campaign of plans and closed-loop simulations (docs/campaign.md)",
      "flatquad-campaign"};
  std::string campaign_path, out_dir, runs_text, jobs_text, shard_text, seed_text;
  bool resume = false, quiet = false, no_plots = false;
  app.add_option("campaign", campaign_path, "campaign YAML file (docs/campaign.md)")->required();
  app.add_option("-o,--output", out_dir, "output directory")->required();
  app.add_option("--runs", runs_text, "number of runs (replaces the file's runs:)");
  app.add_option("--jobs", jobs_text, "runs in parallel (default: the number of cores)");
  app.add_option("--shard", shard_text, "run only shard K of N (K = 0 .. N-1) of the runs");
  app.add_option("--seed", seed_text, "campaign seed (replaces the file's seed:)");
  app.add_flag("--resume", resume, "continue the campaign already in the output directory");
  app.add_flag("-q,--quiet", quiet, "print nothing but errors and warnings");
  app.add_flag("--no-plots", no_plots, "do not draw DIR/plots/");
  app.footer(
      "Also: flatquad-campaign merge DIR... -o DIR (joins the shards of one campaign)\n"
      "      flatquad-campaign scenario campaign.yaml --run I [-o FILE] (one run as a scenario)");
  if (const auto code = cli::parse_command_line(app, argc, argv, "flatquad-campaign")) return *code;

  cp::CampaignSpec spec;
  long long shard_index = 0, shard_count = 1;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  cp::CampaignState state;
  cp::CsvTable previous;
  bool continuing = false;
  const fs::path dir(out_dir);
  try {
    cp::CampaignOverrides overrides;
    if (!runs_text.empty()) overrides.runs = parse_count("--runs", runs_text, 1, cp::kMaxRuns);
    if (!seed_text.empty()) overrides.seed = parse_seed(seed_text);
    if (!jobs_text.empty()) jobs = static_cast<int>(parse_count("--jobs", jobs_text, 1, 1024));
    if (!shard_text.empty()) parse_shard(shard_text, &shard_index, &shard_count);
    spec = cp::load_campaign_file(campaign_path, overrides);

    std::error_code ec;
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
      throw cli::InputError(kCommandLine,
                            "-o: expected a directory, got the file '" + out_dir + "'");
    }
    state.hash = spec.hash;
    state.runs = spec.runs;
    state.shard_index = shard_index;
    state.shard_count = shard_count;
    cp::shard_range(spec.runs, shard_index, shard_count, &state.first_run, &state.end_run);
    const bool has_state = fs::exists(dir / "state.json", ec);
    const bool has_runs = fs::exists(dir / "runs.csv", ec);
    if ((has_state || has_runs) && !resume) {
      throw cli::InputError(kCommandLine,
                            "-o: '" + out_dir +
                                "' already holds a campaign's output; pass "
                                "--resume to continue it, or choose another directory");
    }
    if (resume && has_state) {
      const cp::CampaignState old = cp::read_state((dir / "state.json").string());
      if (old.hash != spec.hash) {
        throw cli::InputError(
            kCommandLine, "--resume: '" + out_dir + "' holds the campaign with hash " + old.hash +
                              ", this one has hash " + spec.hash +
                              " (another campaign file, --runs or --seed, or another "
                              "version of flatquad-campaign)");
      }
      if (old.shard_index != shard_index || old.shard_count != shard_count) {
        throw cli::InputError(kCommandLine, "--resume: '" + out_dir + "' holds shard " +
                                                std::to_string(old.shard_index) + "/" +
                                                std::to_string(old.shard_count) + ", not " +
                                                std::to_string(shard_index) + "/" +
                                                std::to_string(shard_count));
      }
      if (has_runs) {
        const std::string runs_file = (dir / "runs.csv").string();
        previous = cp::parse_csv(cli::read_text_file(runs_file, "runs file", std::size_t{1} << 34),
                                 runs_file);
        if (!previous.header.empty() && previous.header != cp::run_columns(spec)) {
          throw cli::InputError({runs_file, 1, 1}, "the columns are not this campaign's");
        }
        continuing = !previous.header.empty();
      }
    } else if (resume && has_runs) {
      throw cli::InputError(kCommandLine, "--resume: '" + out_dir +
                                              "' has a runs.csv but no "
                                              "state.json; it is not a campaign directory");
    }
  } catch (const cli::InputError& e) {
    cli::print_error(e.what());
    return cli::kExitBadInput;
  }

  // Which runs are left.
  std::set<long long> done;
  for (const auto& row : previous.rows) {
    long long run = -1;
    try {
      run = std::stoll(row[0]);
    } catch (const std::exception&) {
    }
    if (run < state.first_run || run >= state.end_run || !done.insert(run).second) {
      cli::print_error((dir / "runs.csv").string() + ": run '" + row[0] +
                       "' is outside this shard or repeated; the directory is not resumable");
      return cli::kExitBadInput;
    }
  }
  std::vector<long long> pending;
  for (long long i = state.first_run; i < state.end_run; ++i) {
    if (!done.count(i)) pending.push_back(i);
  }

  cp::RunContext context;
  context.spec = &spec;
  if (!quiet) {
    std::cerr << "flatquad-campaign: " << spec.name << " (" << to_string(spec.mode) << "), runs "
              << state.first_run << "-" << state.end_run - 1 << " of " << spec.runs;
    if (shard_count > 1) std::cerr << " (shard " << shard_index << "/" << shard_count << ")";
    std::cerr << ", " << pending.size() << " to do on " << jobs
              << (jobs == 1 ? " thread" : " threads") << ", hash " << spec.hash << "\n";
  }
  // Mode track: the reference first, so that a failure to plan it leaves nothing behind.
  if (spec.mode == cp::Mode::kTrack && !pending.empty()) {
    std::string why;
    context.reference = cp::plan_reference(spec, &why);
    if (!context.reference) {
      cli::print_error(spec.base_label + ": planning the reference of mode track failed: " + why);
      return cli::kExitFailure;
    }
    if (!quiet) std::cerr << "flatquad-campaign: reference planned once: " << why << "\n";
  }
  try {
    prepare_directory(out_dir);
    cli::write_file_atomically((dir / "campaign.yaml").string(), spec.resolved_yaml);
    state.status = "running";
    state.runs_done = static_cast<long long>(done.size());
    cli::write_file_atomically((dir / "state.json").string(), cp::state_json(state));
  } catch (const flatquad::Error& e) {
    cli::print_error(e.what());
    return cli::kExitFailure;
  }

  // The runs.
  std::atomic<long long> completed{0}, failures{0};
  try {
    cp::RowAppender appender((dir / "runs.csv").string(),
                             continuing ? static_cast<long long>(previous.complete_bytes) : 0);
    if (!continuing) appender.append(cp::csv_line(cp::run_columns(spec)));
    Progress progress(state.end_run - state.first_run, static_cast<long long>(done.size()), quiet);
    const auto work = [&](long long index) {
      const std::vector<std::string> row = cp::execute_run(context, index);
      appender.append(cp::csv_line(row));
      if (cp::row_failed(spec, row)) ++failures;
      ++completed;
    };
    cp::run_pool(pending, jobs, work, g_stop,
                 [&] { progress.update(completed.load(), failures.load(), false); });
    appender.sync();
    progress.update(completed.load(), failures.load(), true);
  } catch (const flatquad::Error& e) {
    cli::print_error(e.what());
    return cli::kExitFailure;
  }

  if (g_stop.load() && completed.load() < static_cast<long long>(pending.size())) {
    state.status = "interrupted";
    state.runs_done = static_cast<long long>(done.size()) + completed.load();
    try {
      cli::write_file_atomically((dir / "state.json").string(), cp::state_json(state));
    } catch (const flatquad::Error& e) {
      cli::print_error(e.what());
    }
    std::cerr << "flatquad-campaign: interrupted: " << state.runs_done << " of "
              << state.end_run - state.first_run << " runs are in " << (dir / "runs.csv").string()
              << "; continue with the same command and --resume\n";
    die_of_stop_signal();
  }

  try {
    const std::string runs_file = (dir / "runs.csv").string();
    cp::CsvTable table =
        cp::parse_csv(cli::read_text_file(runs_file, "runs file", std::size_t{1} << 34), runs_file);
    cp::sort_by_run(&table);
    cp::write_results(out_dir, spec, table, state);
    if (!quiet) std::cout << cp::summary_text(spec, table) << std::flush;
  } catch (const flatquad::Error& e) {
    cli::print_error(e.what());
    return cli::kExitFailure;
  }
  if (shard_count == 1) finish_plots(out_dir, no_plots, quiet);
  return cli::kExitOk;
}

// ---- flatquad-campaign merge DIR... -o DIR ----------------------------------------------------

int run_merge(int argc, char** argv) {
  CLI::App app{"Joins the shard directories of one campaign (docs/campaign.md)",
               "flatquad-campaign merge"};
  std::vector<std::string> dirs;
  std::string out_dir;
  bool quiet = false, no_plots = false;
  app.add_option("dirs", dirs, "shard output directories")->required();
  app.add_option("-o,--output", out_dir, "merged output directory")->required();
  app.add_flag("-q,--quiet", quiet, "print nothing but errors and warnings");
  app.add_flag("--no-plots", no_plots, "do not draw DIR/plots/");
  if (const auto code = cli::parse_command_line(app, argc, argv, "flatquad-campaign merge"))
    return *code;
  cp::MergedCampaign merged;
  try {
    std::error_code ec;
    for (const auto& d : dirs) {
      if (fs::exists(out_dir, ec) && fs::exists(d, ec) && fs::equivalent(d, out_dir, ec)) {
        throw cli::InputError(kCommandLine,
                              "-o: the merged directory must not be one of the "
                              "shard directories ('" +
                                  d + "')");
      }
    }
    merged = cp::merge_shards(dirs);
  } catch (const cli::InputError& e) {
    cli::print_error(e.what());
    return cli::kExitBadInput;
  }
  try {
    prepare_directory(out_dir);
    cp::CampaignState state;
    state.hash = merged.spec.hash;
    state.runs = merged.spec.runs;
    state.shard_index = 0;
    state.shard_count = 1;
    state.first_run = 0;
    state.end_run = merged.spec.runs;
    cp::write_results(out_dir, merged.spec, merged.table, state);
    if (!quiet) std::cout << cp::summary_text(merged.spec, merged.table) << std::flush;
  } catch (const cli::InputError& e) {
    cli::print_error(e.what());
    return cli::kExitBadInput;
  } catch (const flatquad::Error& e) {
    cli::print_error(e.what());
    return cli::kExitFailure;
  }
  finish_plots(out_dir, no_plots, quiet);
  return cli::kExitOk;
}

// ---- flatquad-campaign scenario campaign.yaml --run I ------------------------------------------

int run_scenario_export(int argc, char** argv) {
  CLI::App app{
      "Writes one run of a campaign as a scenario file for flatquad-plan and "
      "flatquad-track (docs/campaign.md)",
      "flatquad-campaign scenario"};
  std::string campaign_path, out_file, run_text, runs_text, seed_text;
  bool reference = false;
  app.add_option("campaign", campaign_path,
                 "campaign YAML file, or the campaign.yaml of an output directory")
      ->required();
  app.add_option("--run", run_text, "the run's index, 0 .. runs - 1 (as in runs.csv)");
  app.add_flag("--reference", reference, "mode track: the reference every run tracks");
  app.add_option("-o,--output", out_file, "the scenario file (default: stdout)");
  app.add_option("--runs", runs_text, "number of runs (as given to the campaign)");
  app.add_option("--seed", seed_text, "campaign seed (as given to the campaign)");
  if (const auto code = cli::parse_command_line(app, argc, argv, "flatquad-campaign scenario"))
    return *code;
  cp::ExportedScenario exported;
  try {
    cp::CampaignOverrides overrides;
    if (!runs_text.empty()) overrides.runs = parse_count("--runs", runs_text, 1, cp::kMaxRuns);
    if (!seed_text.empty()) overrides.seed = parse_seed(seed_text);
    if (reference == !run_text.empty()) {
      throw cli::InputError(kCommandLine, "expected one of --run I and --reference");
    }
    const cp::CampaignSpec spec = cp::load_campaign_file(campaign_path, overrides);
    if (reference) {
      if (spec.mode != cp::Mode::kTrack) {
        throw cli::InputError(kCommandLine,
                              std::string("--reference: the campaign's mode is ") +
                                  to_string(spec.mode) +
                                  "; only mode track plans one reference for all runs");
      }
      exported = cp::reference_scenario(spec);
    } else {
      const long long index = parse_count("--run", run_text, 0, spec.runs - 1);
      exported = cp::run_scenario(spec, index);
    }
  } catch (const cli::InputError& e) {
    cli::print_error(e.what());
    return cli::kExitBadInput;
  }
  if (!exported.warning.empty()) cli::print_warning(exported.warning);
  if (out_file.empty() || out_file == "-") {
    std::cout << exported.text << std::flush;
    return std::cout ? cli::kExitOk : cli::kExitFailure;
  }
  try {
    cli::write_file_atomically(out_file, exported.text);
  } catch (const flatquad::Error& e) {
    cli::print_error(e.what());
    return cli::kExitFailure;
  }
  return cli::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  // One BLAS thread before any solver call (solvers/blas_threads.hpp): deterministic iteration
  // counts, and the campaign's own threads are the parallelism.
  flatquad::set_blas_threads(1);
  install_stop_handlers();
  if (argc >= 2 && std::string(argv[1]) == "merge") {
    return cli::run_guarded(&run_merge, argc - 1, argv + 1);
  }
  if (argc >= 2 && std::string(argv[1]) == "scenario") {
    return cli::run_guarded(&run_scenario_export, argc - 1, argv + 1);
  }
  return cli::run_guarded(&run_campaign, argc, argv);
}

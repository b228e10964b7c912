// flatquad-campaign's throughput and overhead (figures in docs/performance.md, "Campaigns").
//
//  * BM_Campaign/jobs:J: runs of campaigns/sim1-controllers.yaml (Simulation 1 tracked by FB,
//    FF, RFB, RFF under sampled disturbances, arm-length errors and masses) done as the tool does
//    them: draws applied to the YAML tree, the scenario emitted and loaded by the scenario
//    loader, four closed-loop runs, the row formatted and appended to a file, on J threads of
//    the campaign's pool. Counters runs_per_s (wall clock) and cpu_ms_per_run (CPU time of the
//    process, and of its children for the forked variant: the work, less sensitive than the
//    wall clock to what else the machine runs).
//  * BM_BareRuns: the same runs one by one with nothing of the campaign: the scenarios loaded
//    beforehand (outside the timed region), then only the four closed-loop simulations of each.
//    The campaign's overhead is BM_Campaign/jobs:1 / BM_BareRuns - 1, in cpu_ms_per_run.
//  * BM_PlanCampaign/<solver>/jobs:J: a planning campaign (Simulation 1 with a sampled goal)
//    with Ipopt's dense KKT solver or with MUMPS, whose solves the Ipopt adapter serializes:
//    the speed-up from 1 to 2 jobs shows what the lock costs.
//  * BM_PlanCampaignProcesses/<solver>: the same runs in 2 processes (fork; what 2 shards run
//    side by side do), 1 thread each: no lock and no getrusage shared between the two.
// The references are planned once, outside every timed region. Use real time (threads).
// FLATQUAD_BENCH_SMOKE=1 (CTest smoke run) uses 4 runs instead of 48 and 24.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "backends.hpp"
#include "campaign_output.hpp"
#include "campaign_pool.hpp"
#include "campaign_runner.hpp"
#include "campaign_spec.hpp"
#include "flatquad/solvers/blas_threads.hpp"

namespace {

namespace cp = flatquad::cli::campaign;
namespace fs = std::filesystem;

// CPU seconds of this process and its finished children (user + system): the work, whatever
// else the machine runs at the same time.
double cpu_seconds() {
  double t = 0.0;
  for (const int who : {RUSAGE_SELF, RUSAGE_CHILDREN}) {
    rusage u{};
    ::getrusage(who, &u);
    t += static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  }
  return t;
}

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// runs_per_s (wall clock), cpu_ms_per_run, and cores_busy = CPU time / wall time (how many cores
// the runs kept busy: up to the jobs, less when a lock or the machine's other load holds them).
class Counters {
 public:
  explicit Counters(std::size_t runs) : runs_(runs), cpu0_(cpu_seconds()), wall0_(wall_seconds()) {}
  void report(benchmark::State& state) const {
    const double n = static_cast<double>(runs_) * static_cast<double>(state.iterations());
    const double cpu = cpu_seconds() - cpu0_;
    state.counters["runs_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
    state.counters["cpu_ms_per_run"] = 1e3 * cpu / n;
    state.counters["cores_busy"] = cpu / (wall_seconds() - wall0_);
  }

 private:
  std::size_t runs_;
  double cpu0_;
  double wall0_;
};

// One BLAS thread, as the tools set it (solvers/blas_threads.hpp).
const bool kBlasPinned = [] {
  flatquad::set_blas_threads(1);
  return true;
}();

bool smoke() {
  const char* s = std::getenv("FLATQUAD_BENCH_SMOKE");
  return s != nullptr && s[0] == '1';
}

struct Campaign {
  cp::CampaignSpec spec;
  cp::RunContext context;
};

const Campaign& sim1() {
  static Campaign c;
  static bool ready = false;
  if (!ready) {
    c.spec = cp::load_campaign_file(std::string(FLATQUAD_SOURCE_DIR) +
                                    "/campaigns/sim1-controllers.yaml");
    c.context.spec = &c.spec;
    std::string why;
    c.context.reference = cp::plan_reference(c.spec, &why);
    if (!c.context.reference) throw std::runtime_error("reference: " + why);
    ready = true;
  }
  return c;
}

std::vector<long long> indices(long long n) {
  std::vector<long long> v;
  for (long long i = 0; i < n; ++i) v.push_back(i);
  return v;
}

// The runs as the tool does them: pool, execute_run, rows appended to a file.
void run_campaign(const Campaign& c, const std::vector<long long>& runs, int jobs) {
  const std::string file = (fs::temp_directory_path() /
                            ("flatquad-bench-campaign-" + std::to_string(::getpid()) + ".csv"))
                               .string();
  {
    cp::RowAppender rows(file, 0);
    rows.append(cp::csv_line(cp::run_columns(c.spec)));
    const std::atomic<bool> stop{false};
    cp::run_pool(runs, jobs,
                 [&](long long i) { rows.append(cp::csv_line(cp::execute_run(c.context, i))); },
                 stop, {});
  }
  fs::remove(file);
}

void BM_Campaign(benchmark::State& state) {
  const Campaign& c = sim1();
  const auto runs = indices(smoke() ? 4 : 48);
  const Counters counters(runs.size());
  for (auto _ : state) run_campaign(c, runs, static_cast<int>(state.range(0)));
  counters.report(state);
}

void BM_BareRuns(benchmark::State& state) {
  const Campaign& c = sim1();
  const auto runs = indices(smoke() ? 4 : 48);
  std::vector<flatquad::cli::Scenario> scenarios;
  for (long long i : runs) {
    const cp::RealizedRun r = cp::realize_run(c.spec, i);
    flatquad::cli::LoadOptions load = c.spec.load_options();
    load.disturbance_constants = r.constants;
    scenarios.push_back(flatquad::cli::load_scenario_text(r.scenario_text, "bench", load));
  }
  const Counters counters(runs.size());
  for (auto _ : state) {
    for (const auto& s : scenarios) {
      for (const auto kind : s.track.controllers) {
        benchmark::DoNotOptimize(
            flatquad::cli::run_tracking(s.track, kind, s.problem.vehicle, *c.context.reference));
      }
    }
  }
  counters.report(state);
}

const Campaign& plan_campaign(const std::string& linear_solver) {
  static std::map<std::string, Campaign> cache;  // node-based: the spec pointers stay valid
  const auto found = cache.find(linear_solver);
  if (found != cache.end()) return found->second;
  const std::string text = "name: bench-plan\nbase: " + std::string(FLATQUAD_SOURCE_DIR) +
                           "/scenarios/paper-sim1.yaml\nmode: plan\nruns: 1000\nseed: 1\n"
                           "set: {plan.solver.linear_solver: " +
                           linear_solver +
                           "}\n"
                           "sample:\n  plan.goal.position[0]: {uniform: [4.5, 5.5]}\n"
                           "  plan.goal.position[1]: {uniform: [10.5, 11.5]}\n";
  Campaign& c = cache[linear_solver];
  c.spec = cp::load_campaign_text(text, std::string(FLATQUAD_SOURCE_DIR) + "/bench.yaml");
  c.context.spec = &c.spec;
  return c;
}

void BM_PlanCampaign(benchmark::State& state, const std::string& linear_solver) {
  const Campaign& c = plan_campaign(linear_solver);
  const auto runs = indices(smoke() ? 4 : 24);
  const Counters counters(runs.size());
  for (auto _ : state) run_campaign(c, runs, static_cast<int>(state.range(0)));
  counters.report(state);
}

// The runs split into `processes` halves, each run by a forked child on one thread.
void BM_PlanCampaignProcesses(benchmark::State& state, const std::string& linear_solver) {
  const Campaign& c = plan_campaign(linear_solver);
  const auto runs = indices(smoke() ? 4 : 24);
  const int processes = 2;
  const Counters counters(runs.size());
  for (auto _ : state) {
    std::vector<pid_t> children;
    for (int k = 0; k < processes; ++k) {
      std::vector<long long> part;
      for (std::size_t i = static_cast<std::size_t>(k); i < runs.size(); i += processes)
        part.push_back(runs[i]);
      const pid_t pid = ::fork();
      if (pid == 0) {
        run_campaign(c, part, 1);
        ::_exit(0);
      }
      children.push_back(pid);
    }
    for (const pid_t pid : children) {
      int status = 0;
      ::waitpid(pid, &status, 0);
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) state.SkipWithError("a child failed");
    }
  }
  counters.report(state);
}

BENCHMARK(BM_BareRuns)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_Campaign)
    ->ArgName("jobs")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_PlanCampaign, dense, std::string("dense"))
    ->ArgName("jobs")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_PlanCampaign, mumps, std::string("mumps"))
    ->ArgName("jobs")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_PlanCampaignProcesses, dense, std::string("dense"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_PlanCampaignProcesses, mumps, std::string("mumps"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

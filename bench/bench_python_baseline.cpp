// The C++ side of bench/python_overhead.py (docs/performance.md, "Python"): the calls the
// Python package wraps, timed directly, so that the script can report what going through Python
// adds. The scenario is scenarios/paper-sim1.yaml, loaded by the CLI's loader as Python loads it.
//
//   BM_Plan             cli::run_planner on the scenario's problem (what flatquad.plan() runs)
//   BM_Step/<kind>      one controller step on a fixed state and reference jet, for fb, rff and
//                       fb_dob (ObserverController::step, 2 ms apart: what Controller.step runs)
#include <benchmark/benchmark.h>

#include <optional>
#include <string>

#include "backends.hpp"
#include "flatquad/control/observer_controller.hpp"
#include "flatquad/control/trajectory_tracker.hpp"
#include "flatquad/solvers/blas_threads.hpp"
#include "scenario.hpp"

namespace {

namespace cli = flatquad::cli;

const cli::Scenario& scenario() {
  static const cli::Scenario s = [] {
    cli::LoadOptions o;
    o.require_track = true;
    return cli::load_scenario_file(FLATQUAD_SOURCE_DIR "/scenarios/paper-sim1.yaml", o);
  }();
  return s;
}

void BM_Plan(benchmark::State& state) {
  flatquad::set_blas_threads(1);
  const cli::Scenario& s = scenario();
  for (auto _ : state) {
    flatquad::PlanResult r = cli::run_planner(s.problem, s.planner);
    benchmark::DoNotOptimize(r.objective);
  }
}
BENCHMARK(BM_Plan)->Unit(benchmark::kMillisecond);

/// The reference at t = 2.5 s and the state 3 cm beside it (each law runs its whole path).
struct StepInput {
  flatquad::ReferenceJet jet;
  flatquad::State state;
};

const StepInput& step_input() {
  static const StepInput in = [] {
    const cli::Scenario& s = scenario();
    const flatquad::PlanResult r = cli::run_planner(s.problem, s.planner);
    StepInput i;
    i.jet = flatquad::flat_trajectory_jet(r.trajectory.bspline(), 2.5, 6);
    const flatquad::FlatStateInput si =
        flatquad::FlatnessMap(s.problem.vehicle)(i.jet.leftCols<5>());
    i.state = si.state;
    i.state[0] += 0.03;
    return i;
  }();
  return in;
}

void BM_Step(benchmark::State& state) {
  const flatquad::ControllerKind kind =
      flatquad::kControllerKinds[static_cast<std::size_t>(state.range(0))];
  state.SetLabel(to_string(kind));
  const cli::Scenario& s = scenario();
  const StepInput& in = step_input();
  const flatquad::FlatnessController controller(kind, s.problem.vehicle, s.track.controller);
  std::optional<flatquad::ObserverController> observer;
  if (controller.observer()) {
    observer.emplace(controller,
                     flatquad::DisturbanceObserver(s.problem.vehicle, s.track.observer));
  }
  double t = 0.0;
  for (auto _ : state) {
    const flatquad::ControlOutput out =
        observer ? observer->step(t, in.state, in.jet) : controller(in.jet, in.state);
    benchmark::DoNotOptimize(out.u);
    t += 0.002;
  }
}
// fb, rff, fb_dob (indices in kControllerKinds)
BENCHMARK(BM_Step)->Arg(0)->Arg(3)->Arg(4);

}  // namespace

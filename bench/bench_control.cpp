// Controller and closed-loop benchmarks (issue 6; figures in docs/performance.md).
//
//  * Step latency: each controller (FB, FF, RFB, RFF, the vector robust form of RFB, RFF, and
//    fb_dob, ff_dob: the law alone, and ObserverTracker::step with the observer's update)
//    timed call by call over 10^6 calls with steady_clock, reported as counters median_ns,
//    p99_9_ns, max_ns (raw, clock reads included; clock_ns is the median of an empty timed
//    region in the same run). "Step" is the control law on a precomputed reference jet; "Tracker"
//    adds the reference evaluation from the planned FlatTrajectory (what an autopilot calls).
//    Baselines in the same run: the shared-basis FlatTrajectory::jet, and the per-axis
//    BSpline::evaluate it replaced; x_jet = median / median of FlatTrajectory::jet<4>, timed
//    interleaved with every call (counter jet_median_ns).
//  * Closed loop: the paper's Simulation 1 and 2 tracking experiments (simulate_closed_loop,
//    CVODE), continuous and sampled at 500 Hz; counter sim_s_per_wall_s (simulated seconds per
//    wall-clock second) and the work (controller calls, right-hand-side evaluations, steps).
//
// The references are planned once, outside every timed region: Simulation 1 (paper_simulation_1)
// and, for Simulation 2, the minimum-effort plan (its minimum-time plan takes 10-50 s to verify;
// the tracking experiment, the worst case of Sec. 7.2, is the same for both).
// FLATQUAD_BENCH_SMOKE=1 (set by the CTest smoke run) shortens the latency loops to 10^4 calls.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "flatquad/control/compensated_controller.hpp"
#include "flatquad/control/flatness_controllers.hpp"
#include "flatquad/control/observer_tracker.hpp"
#include "flatquad/control/trajectory_tracker.hpp"
#include "flatquad/flatness/flatness_map.hpp"
#include "flatquad/planning/planner.hpp"
#include "flatquad/simulation/closed_loop.hpp"
#include "paper_scenarios.hpp"

namespace {

using namespace flatquad;
using Clock = std::chrono::steady_clock;

constexpr double kPi = 3.141592653589793;

int latency_calls() {
  const char* smoke = std::getenv("FLATQUAD_BENCH_SMOKE");
  return smoke != nullptr && smoke[0] == '1' ? 10000 : 1000000;
}

// ---- scenarios --------------------------------------------------------------------------------

struct Scenario {
  std::string name;
  FlatTrajectory reference;
  ControllerOptions options;  // gains and robust term; the kind is chosen per benchmark
  PlantOptions plant;
};

FlatTrajectory planned(const PlanningProblem& problem) {
  const PlanResult r = plan(problem);
  if (!r.has_trajectory()) {
    throw std::runtime_error("bench_control: planning " + problem.name + " failed: " + r.message);
  }
  return r.trajectory.bspline();
}

/// Simulation 1 (Sec. 7.1, scenarios/paper-sim1.yaml): alpha = 0.4 = Delta_l / l, d_x = d_y =
/// d_z = cos(2t) + 1 N, epsilon = 0.1, beta = 1, the printed gains, no noise.
const Scenario& simulation_1() {
  static const Scenario s = [] {
    Scenario c;
    c.name = "sim1";
    c.reference = planned(testing::paper_simulation_1());
    c.options.robust.alpha = 0.4;
    c.options.robust.beta = 1.0;
    c.options.robust.epsilon = 0.1;
    c.plant.arm_length_error = 0.4;
    c.plant.disturbance = [](double t) {
      Disturbance d = Disturbance::Zero();
      d[0] = d[1] = d[2] = std::cos(2.0 * t) + 1.0;
      return d;
    };
    return c;
  }();
  return s;
}

/// Simulation 2 worst case (Sec. 7.2, scenarios/paper-sim2-*.yaml): alpha = 0.5, the wind
/// (119)-(120) as forces, measurement noise held at 1 kHz, the larger gains of Sec. 7.2.
const Scenario& simulation_2() {
  static const Scenario s = [] {
    Scenario c;
    c.name = "sim2";
    c.reference = planned(testing::paper_simulation_2_min_effort());
    c.options.gains.x = {10000.0, 4000.0, 500.0, 40.0};
    c.options.gains.y = {10000.0, 4000.0, 500.0, 40.0};
    c.options.gains.z = {100.0, 20.0};
    c.options.robust.alpha = 0.5;
    c.options.robust.beta = 1.0;
    c.options.robust.epsilon = 0.1;
    c.plant.arm_length_error = 0.5;
    c.plant.disturbance = [](double t) {
      const double w = 10.0 + 5.0 * std::sin(2.0 * kPi * t);
      Disturbance d;
      d << 0.01 * w, 0.01 * w, 0.01 * w, 0.1 * w, 0.1 * w;
      return d;
    };
    c.plant.noise.position = 0.001;
    c.plant.noise.velocity = 0.01;
    c.plant.noise.attitude = 0.1 * kPi / 180.0;
    c.plant.noise.rates = 0.5 * kPi / 180.0;
    c.plant.noise.seed = 1;
    c.plant.noise.rate = 1000.0;
    return c;
  }();
  return s;
}

struct Variant {
  const char* name;
  ControllerKind kind;
  RobustForm form;
};

constexpr std::array<Variant, 8> kVariants{{
    {"fb", ControllerKind::kFeedback, RobustForm::kPerAxis},
    {"ff", ControllerKind::kFeedforward, RobustForm::kPerAxis},
    {"rfb", ControllerKind::kRobustFeedback, RobustForm::kPerAxis},
    {"rff", ControllerKind::kRobustFeedforward, RobustForm::kPerAxis},
    {"rfb_vector", ControllerKind::kRobustFeedback, RobustForm::kVector},
    {"rff_vector", ControllerKind::kRobustFeedforward, RobustForm::kVector},
    {"fb_dob", ControllerKind::kFeedbackObserver, RobustForm::kPerAxis},
    {"ff_dob", ControllerKind::kFeedforwardObserver, RobustForm::kPerAxis},
}};
constexpr int kFirstObserverVariant = 6;

FlatnessController make_controller(const Scenario& s, const Variant& v) {
  ControllerOptions o = s.options;
  o.robust.form = v.form;
  return FlatnessController(v.kind, VehicleParameters{}, o);  // the AR-Drone of Sec. 7
}

// ---- latency measurement ----------------------------------------------------------------------

struct Latency {
  double median_ns = 0.0;
  double p99_9_ns = 0.0;
  double max_ns = 0.0;
  double mean_ns = 0.0;
};

Latency summarize(std::vector<double>& ns) {
  Latency l;
  if (ns.empty()) return l;
  double sum = 0.0;
  for (double x : ns) sum += x;
  l.mean_ns = sum / static_cast<double>(ns.size());
  const auto at = [&ns](double q) {
    const std::size_t k = std::min(ns.size() - 1, static_cast<std::size_t>(q * (ns.size() - 1)));
    std::nth_element(ns.begin(), ns.begin() + static_cast<std::ptrdiff_t>(k), ns.end());
    return ns[k];
  };
  l.median_ns = at(0.5);
  l.p99_9_ns = at(0.999);
  l.max_ns = *std::max_element(ns.begin(), ns.end());
  return l;
}

/// Times `call(i)` for i = 0..calls-1 one by one (two clock reads around each call).
template <class Call>
Latency time_calls(int calls, Call&& call) {
  std::vector<double> ns(static_cast<std::size_t>(calls));
  for (int i = 0; i < calls; ++i) {
    const auto a = Clock::now();
    call(i);
    const auto b = Clock::now();
    ns[static_cast<std::size_t>(i)] = std::chrono::duration<double, std::nano>(b - a).count();
  }
  return summarize(ns);
}

/// Times in the reference's interval (the closed loop's tick grid at 500 Hz, cycled).
std::vector<double> tick_times(const FlatTrajectory& reference) {
  std::vector<double> t;
  const double T = reference.duration();
  for (int i = 0; i < 2500; ++i) t.push_back(reference.t0() + T * (i + 0.5) / 2500.0);
  return t;
}

/// Measured states: the reference's flat state plus a smooth offset (a tracking error of a few
/// cm), so every law runs its whole path.
std::vector<State> measured_states(const FlatTrajectory& reference,
                                   const std::vector<double>& times) {
  const FlatnessMap map(VehicleParameters{});
  std::vector<State> X;
  for (double t : times) {
    State x = map(reference.jet<4>(t)).state;
    x[state_index::kX] += 0.03 * std::sin(3.0 * t);
    x[state_index::kY] -= 0.02 * std::cos(2.0 * t);
    x[state_index::kZ] += 0.01 * std::sin(t);
    x[state_index::kVx] += 0.05 * std::cos(3.0 * t);
    X.push_back(x);
  }
  return X;
}

double clock_overhead_ns() {
  static const double overhead =
      time_calls(100000, [](int i) { benchmark::DoNotOptimize(i); }).median_ns;
  return overhead;
}

/// Times `call(i)` as time_calls does, and interleaved with it (after each call) the baseline
/// FlatTrajectory::jet<4> on Simulation 1's reference at the same tick, so that the ratio of the
/// two medians holds under a changing machine load.
struct Paired {
  Latency subject;
  Latency jet;
};

template <class Call>
Paired time_against_jet(int calls, Call&& call) {
  const FlatTrajectory& ref = simulation_1().reference;
  const std::vector<double> times = tick_times(ref);
  std::vector<double> ns(static_cast<std::size_t>(calls)), jet_ns(ns.size());
  for (int i = 0; i < calls; ++i) {
    const auto a = Clock::now();
    call(i);
    const auto b = Clock::now();
    benchmark::DoNotOptimize(ref.jet<4>(times[static_cast<std::size_t>(i) % times.size()]));
    const auto c = Clock::now();
    ns[static_cast<std::size_t>(i)] = std::chrono::duration<double, std::nano>(b - a).count();
    jet_ns[static_cast<std::size_t>(i)] = std::chrono::duration<double, std::nano>(c - b).count();
  }
  return {summarize(ns), summarize(jet_ns)};
}

void report(benchmark::State& state, const Paired& p, int calls) {
  const Latency& l = p.subject;
  state.counters["median_ns"] = l.median_ns;
  state.counters["p99_9_ns"] = l.p99_9_ns;
  state.counters["max_ns"] = l.max_ns;
  state.counters["mean_ns"] = l.mean_ns;
  state.counters["clock_ns"] = clock_overhead_ns();
  state.counters["calls"] = calls;
  state.counters["jet_median_ns"] = p.jet.median_ns;
  state.counters["x_jet"] = l.median_ns / p.jet.median_ns;
}

// ---- reference evaluation ---------------------------------------------------------------------

void BM_ClockOverhead(benchmark::State& state) {
  const int calls = latency_calls();
  Paired l;
  for (auto _ : state) l = time_against_jet(calls, [](int i) { benchmark::DoNotOptimize(i); });
  report(state, l, calls);
}
BENCHMARK(BM_ClockOverhead)->Iterations(1)->Unit(benchmark::kMillisecond);

/// FlatTrajectory::jet<K>: one basis evaluation shared by the three axes.
template <int K>
void BM_TrajectoryJet(benchmark::State& state) {
  const FlatTrajectory& ref = simulation_1().reference;
  const std::vector<double> times = tick_times(ref);
  const int calls = latency_calls();
  Paired l;
  for (auto _ : state) {
    l = time_against_jet(calls, [&](int i) {
      benchmark::DoNotOptimize(ref.jet<K>(times[static_cast<std::size_t>(i) % times.size()]));
    });
  }
  report(state, l, calls);
}
BENCHMARK_TEMPLATE(BM_TrajectoryJet, 4)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_TrajectoryJet, 6)->Iterations(1)->Unit(benchmark::kMillisecond);

/// The evaluation FlatTrajectory::jet<4> did before issue 6: BSpline::evaluate per axis.
void BM_TrajectoryJetPerAxis(benchmark::State& state) {
  const FlatTrajectory& ref = simulation_1().reference;
  const std::vector<double> times = tick_times(ref);
  const int calls = latency_calls();
  Paired l;
  for (auto _ : state) {
    l = time_against_jet(calls, [&](int i) {
      const double t = times[static_cast<std::size_t>(i) % times.size()];
      FlatJet J;
      std::array<double, kMaxSplineOrder> d;
      for (int a = 0; a < 3; ++a) {
        ref.axis(a).evaluate(t, 4, d.data());
        for (int k = 0; k <= 4; ++k) J(a, k) = d[static_cast<std::size_t>(k)];
      }
      benchmark::DoNotOptimize(J);
    });
  }
  report(state, l, calls);
}
BENCHMARK(BM_TrajectoryJetPerAxis)->Iterations(1)->Unit(benchmark::kMillisecond);

// ---- controller steps -------------------------------------------------------------------------

/// The latency loop both step benchmarks share: `call(k)` is one controller step at tick k.
template <class Call>
void measure_steps(benchmark::State& state, const Variant& v, std::size_t n, Call&& call) {
  const int calls = latency_calls();
  long failed = 0;
  Paired l;
  for (auto _ : state) {
    l = time_against_jet(calls, [&](int i) {
      const ControlOutput o = call(static_cast<std::size_t>(i) % n);
      failed += o.status != ControlStatus::kOk;
      benchmark::DoNotOptimize(o.u);
    });
  }
  report(state, l, calls);
  state.counters["failed_steps"] = static_cast<double>(failed);
  state.SetLabel(v.name);
}

/// The control law alone on precomputed reference jets (arg: index into kVariants).
void BM_Step(benchmark::State& state) {
  const Variant& v = kVariants[static_cast<std::size_t>(state.range(0))];
  const Scenario& s = simulation_1();
  const FlatnessController controller = make_controller(s, v);
  const std::vector<double> times = tick_times(s.reference);
  const std::vector<State> X = measured_states(s.reference, times);
  std::vector<ReferenceJet> jets;
  for (double t : times) jets.push_back(flat_trajectory_jet(s.reference, t, 6));
  measure_steps(state, v, times.size(), [&](std::size_t k) { return controller(jets[k], X[k]); });
}
BENCHMARK(BM_Step)
    ->DenseRange(0, kVariants.size() - 1)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

/// The ticks and measured states of an observer law's own 500 Hz flight of Simulation 1 (recorded
/// once, outside the timed regions), for the stateful steps to run on a plant that answers them.
struct RecordedFlight {
  std::vector<double> times;
  std::vector<State> states;
};
RecordedFlight recorded_flight(const Scenario& s, const Variant& v) {
  ObserverTracker<> tracker(s.reference, make_controller(s, v),
                            DisturbanceObserver(VehicleParameters{}, ObserverOptions{}));
  SimulationOptions sim;
  sim.control_rate = 500.0;
  sim.output_rate = 500.0;
  const SimulationResult flight = simulate_closed_loop(tracker, s.plant, sim);
  if (!flight.ok()) throw std::runtime_error("bench_control: " + flight.message);
  RecordedFlight r;
  for (const TrackingSample& sample : flight.samples) {
    r.times.push_back(sample.t);
    r.states.push_back(sample.state);
  }
  return r;
}

/// fb_dob / ff_dob as an autopilot runs them: ObserverTracker::step at the 500 Hz tick grid, i.e.
/// the observer's propagation over the elapsed period and its correction, the reference jet and
/// the law. The measured states are those of the same controller's own 500 Hz flight of
/// Simulation 1 (recorded once, outside the timed region), so the observer sees a plant that
/// answers its inputs; the tracker restarts where the tick grid wraps around.
void BM_ObserverTrackerStep(benchmark::State& state) {
  const Variant& v = kVariants[static_cast<std::size_t>(state.range(0))];
  const Scenario& s = simulation_1();
  ObserverTracker<> tracker(s.reference, make_controller(s, v),
                            DisturbanceObserver(VehicleParameters{}, ObserverOptions{}));
  const RecordedFlight f = recorded_flight(s, v);
  const std::vector<double>& times = f.times;
  const std::vector<State>& X = f.states;
  tracker.reset(times[0], X[0]);
  measure_steps(state, v, times.size(), [&](std::size_t k) {
    if (k == 0) tracker.reset(times[0], X[0]);
    return tracker.step(times[k], X[k]);
  });
}
BENCHMARK(BM_ObserverTrackerStep)
    ->DenseRange(kFirstObserverVariant, kVariants.size() - 1)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

/// The actuator-aware laws (CompensatedController) as an autopilot runs them at 500 Hz: the law
/// modelling 30 ms rotor lag and a 10 ms measurement delay (the observer on the modelled applied
/// input, the prediction over the delay, the lag's lead with its second law evaluation, the
/// saturation), on the states of the plain law's own flight as in BM_ObserverTrackerStep.
/// Arg 0: the variant (every law); the reference jets come from the planned trajectory.
void BM_CompensatedStep(benchmark::State& state) {
  const Variant& v = kVariants[static_cast<std::size_t>(state.range(0))];
  const Scenario& s = simulation_1();
  const RecordedFlight f = recorded_flight(s, kVariants[kFirstObserverVariant]);
  const std::vector<double>& times = f.times;
  const std::vector<State>& X = f.states;
  CompensationOptions co;
  co.actuator_model = true;
  co.actuator.lag_up = co.actuator.lag_down = 0.03;
  co.measurement_delay = 0.01;
  CompensatedController law(make_controller(s, v),
                            DisturbanceObserver(VehicleParameters{}, ObserverOptions{}), co);
  const auto jet_at = [&s](double t) { return flat_trajectory_jet(s.reference, t, 6); };
  measure_steps(state, v, times.size(), [&](std::size_t k) {
    if (k == 0) law.reset();
    return law.step(times[k], X[k], jet_at);
  });
}
BENCHMARK(BM_CompensatedStep)
    ->DenseRange(0, kVariants.size() - 1)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

/// TrajectoryTracker: reference jet from the planned FlatTrajectory + control law.
void BM_TrackerStep(benchmark::State& state) {
  const Variant& v = kVariants[static_cast<std::size_t>(state.range(0))];
  const Scenario& s = simulation_1();
  const TrajectoryTracker<> tracker(s.reference, make_controller(s, v));
  const std::vector<double> times = tick_times(s.reference);
  const std::vector<State> X = measured_states(s.reference, times);
  measure_steps(state, v, times.size(), [&](std::size_t k) { return tracker(times[k], X[k]); });
}
BENCHMARK(BM_TrackerStep)
    ->DenseRange(0, kVariants.size() - 1)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// ---- closed loop ------------------------------------------------------------------------------

/// simulate_closed_loop on Simulation 1 (arg 0 = 0) or 2 (arg 0 = 1) with controller
/// kVariants[arg 1], continuous (arg 2 = 0) or sampled at arg 2 Hz; arg 3 = 1 selects CVODE for
/// the sampled loop (the path before issue 6) instead of the default Dormand-Prince.
/// sim_s_per_wall_s is measured on the wall clock (steady_clock), sim_s_per_cpu_s on this
/// thread's CPU time (Google Benchmark's rate counters divide by CPU time).
void BM_ClosedLoop(benchmark::State& state) {
  const Scenario& s = state.range(0) == 0 ? simulation_1() : simulation_2();
  const Variant& v = kVariants[static_cast<std::size_t>(state.range(1))];
  const TrajectoryTracker<> tracker(s.reference, make_controller(s, v));
  const ObserverTracker<> observer_tracker =
      has_observer(v.kind)
          ? ObserverTracker<>(s.reference, make_controller(s, v),
                              DisturbanceObserver(VehicleParameters{}, ObserverOptions{}))
          : ObserverTracker<>(s.reference, make_controller(s, kVariants[kFirstObserverVariant]),
                              DisturbanceObserver(VehicleParameters{}, ObserverOptions{}));
  SimulationOptions sim;
  sim.control_rate = static_cast<double>(state.range(2));
  if (state.range(3) == 1) sim.sampled_integrator = SampledIntegrator::kCvode;
  SimulationResult r;
  double wall = 0.0;
  for (auto _ : state) {
    const auto start = Clock::now();
    r = has_observer(v.kind) ? simulate_closed_loop(observer_tracker, s.plant, sim)
                             : simulate_closed_loop(tracker, s.plant, sim);
    benchmark::ClobberMemory();
    wall += std::chrono::duration<double>(Clock::now() - start).count();
  }
  const double simulated = r.end_time - s.reference.t0();
  state.counters["sim_s_per_wall_s"] = simulated * static_cast<double>(state.iterations()) / wall;
  state.counters["sim_s_per_cpu_s"] =
      benchmark::Counter(simulated, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["controller_calls"] = static_cast<double>(r.controller_calls);
  state.counters["rhs_evals"] = static_cast<double>(r.statistics.rhs_evaluations);
  state.counters["steps"] = static_cast<double>(r.statistics.steps);
  state.counters["resets"] = static_cast<double>(r.statistics.resets);
  state.counters["ok"] = r.ok() ? 1.0 : 0.0;
  state.counters["rms_3d_m"] = r.metrics.rms_error_3d;
  std::string label = s.name + "/" + v.name;
  if (sim.control_rate > 0.0) {
    label += state.range(3) == 1 ? "/500Hz/cvode" : "/500Hz/dormand-prince";
  } else {
    label += "/continuous/cvode";
  }
  state.SetLabel(label);
}
BENCHMARK(BM_ClosedLoop)
    ->ArgsProduct({{0, 1}, {0, 1, 2, 3, 6, 7}, {0, 500}, {0}})
    ->Unit(benchmark::kMillisecond);
// the sampled loop on CVODE, the baseline of the Dormand-Prince figures
BENCHMARK(BM_ClosedLoop)->ArgsProduct({{0, 1}, {0, 3}, {500}, {1}})->Unit(benchmark::kMillisecond);

}  // namespace

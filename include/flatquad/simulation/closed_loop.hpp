// The closed-loop tracking experiment of paper Sec. 7: a TrajectoryTracker (or an ObserverTracker,
// fb_dob / ff_dob) against the uncertain plant (63)-(67) integrated by CVODE (BDF, Newton, dense;
// CvodeIntegrator).
//
//  * Plant: true arm length l (1 + arm_length_error) (the controller knows only l), disturbances
//    d(t) (PlantOptions::disturbance, e.g. a DisturbanceFunction), initial offset added to the
//    reference's initial state (the exact flatness map of the reference at t0).
//  * Measurement noise: seeded Gaussian per state group, held over intervals of 1/rate; the
//    controller sees X + n, the plant evolves cleanly.
//  * Continuous mode (control_rate = 0, as the paper): the controller runs inside the right-hand
//    side. Sampled mode (control_rate > 0, as an autopilot): zero-order hold, the controller runs
//    at t0 + k / control_rate and the integrator restarts at every sample (an explicit
//    Dormand-Prince 5(4) pair by default, SimulationOptions::sampled_integrator). CVODE is also
//    reinitialized wherever the held noise changes, so it never steps across a discontinuity.
//    Likewise at the reference's end tf when the run goes beyond it: the reference is held there
//    with zero derivatives, so its jet jumps (z'' and z''' are free at a level-attitude goal, the
//    snap of x and y too), and with the controller inside the right-hand side so does the ODE.
//  * Disturbance observer (ObserverTracker): in the continuous mode its state is integrated with
//    the plant in the same ODE (zhat' of (O2), driven by the measurement the controller sees and
//    the inputs it returns), started consistent with the first measurement; in the sampled mode
//    the tracker's own exact discretization runs at every sample ((O3)-(O4), zero-order hold).
//  * Output samples at t0 + i / output_rate (and at the end), with t, reference, state, inputs,
//    position errors and the observer's estimate; metrics over these samples; control effort
//    integral_0^T u_i^2 dt as extra ODE states (exact to the integrator tolerance in both modes).
//  * Failure: a controller domain guard (ControlStatus), an integrator failure, a disturbance
//    that throws or is non-finite, or divergence stop the run; the result gives time, state and
//    cause. The right-hand side never returns NaN to CVODE: a guard failing at a trial point is
//    reported as a recoverable failure, so CVODE retries with a smaller step.
//
// Needs the flatquad::cvode target.
#pragma once

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flatquad/control/control_status.hpp"
#include "flatquad/control/observer_tracker.hpp"
#include "flatquad/control/trajectory_tracker.hpp"
#include "flatquad/core/error.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/flatness/flatness_map.hpp"
#include "flatquad/model/quadrotor_model.hpp"
#include "flatquad/simulation/cvode_integrator.hpp"
#include "flatquad/simulation/loop_integrator.hpp"
#include "flatquad/simulation/plant_options.hpp"

namespace flatquad {

enum class SimulationStatus {
  kOk = 0,
  kControllerFailure,   ///< a domain guard of the controller (see control_status)
  kIntegratorFailure,   ///< CVODE failed (see integrator_status and message)
  kDisturbanceFailure,  ///< d(t) threw or was non-finite
  kDiverged,            ///< position error above SimulationOptions::divergence_limit
};

inline const char* to_string(SimulationStatus s) {
  switch (s) {
    case SimulationStatus::kOk:
      return "ok";
    case SimulationStatus::kControllerFailure:
      return "controller domain guard";
    case SimulationStatus::kIntegratorFailure:
      return "integrator failure";
    case SimulationStatus::kDisturbanceFailure:
      return "disturbance evaluation failed";
    case SimulationStatus::kDiverged:
      return "diverged";
  }
  return "unknown";
}

/// One output sample (the columns of track_<name>.csv).
struct TrackingSample {
  double t = 0.0;                                                ///< [s]
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();           ///< F_d(t) [m]
  Eigen::Vector3d reference_velocity = Eigen::Vector3d::Zero();  ///< F_d'(t) [m/s]
  State state = State::Zero();                                   ///< true plant state
  Input input = Input::Zero();  ///< inputs acting at t (continuous: the controller at t)
  Eigen::Vector3d error = Eigen::Vector3d::Zero();  ///< (x, y, z) - F_d [m]
  /// fb_dob, ff_dob: the estimate the controller used at t (continuous: at t; sampled: at the
  /// last sample), (w_x, w_y, w_z) [m/s^2] and (w_theta, w_phi) [rad/s^2]; zero otherwise.
  Eigen::Matrix<double, 5, 1> estimate = Eigen::Matrix<double, 5, 1>::Zero();
};

/// Metrics over the output samples.
struct TrackingMetrics {
  Eigen::Vector3d rms_error = Eigen::Vector3d::Zero();       ///< per axis [m]
  Eigen::Vector3d max_abs_error = Eigen::Vector3d::Zero();   ///< per axis [m]
  double rms_error_3d = 0.0;                                 ///< sqrt(mean |e|^2) [m]
  double max_error_3d = 0.0;                                 ///< max |e| [m]
  double rms_velocity_error = 0.0;                           ///< sqrt(mean |v - v_d|^2) [m/s]
  Input max_abs_input = Input::Zero();                       ///< max |u_i| [N, N m, N m]
  Eigen::Vector3d control_effort = Eigen::Vector3d::Zero();  ///< integral u_i^2 dt [N^2 s, ...]
  double control_effort_total = 0.0;                         ///< sum of the three
};

struct SimulationResult {
  SimulationStatus status = SimulationStatus::kOk;
  ControlStatus control_status = ControlStatus::kOk;           ///< cause when a guard stopped it
  IntegratorStatus integrator_status = IntegratorStatus::kOk;  ///< CVODE's status
  std::string message;    ///< the cause in words (empty when ok)
  double end_time = 0.0;  ///< where the simulation ended [s]
  double failure_time = std::numeric_limits<double>::quiet_NaN();  ///< NaN when ok
  State failure_state = State::Zero();  ///< last valid plant state at failure_time
  IntegratorStatistics statistics;
  long controller_calls = 0;
  std::vector<TrackingSample> samples;
  TrackingMetrics metrics;
  bool ok() const { return status == SimulationStatus::kOk; }
};

/// Throws Error for options outside their domain.
inline void validate_simulation_options(const PlantOptions& plant, const SimulationOptions& sim) {
  require(std::isfinite(plant.arm_length_error) && plant.arm_length_error > -1.0,
          "plant.arm_length_error: expected a finite value > -1, got " +
              std::to_string(plant.arm_length_error));
  require(plant.initial_offset.allFinite(), "plant.initial_offset: expected finite values");
  const NoiseOptions& n = plant.noise;
  for (double s : {n.position, n.velocity, n.attitude, n.rates}) {
    require(std::isfinite(s) && s >= 0.0,
            "plant.noise: expected finite standard deviations >= 0, got " + std::to_string(s));
  }
  require(std::isfinite(n.rate) && n.rate >= 0.0,
          "plant.noise.rate: expected a rate >= 0 Hz, got " + std::to_string(n.rate));
  require(std::isfinite(sim.output_rate) && sim.output_rate > 0.0,
          "integrator.output_rate: expected a rate > 0 Hz, got " + std::to_string(sim.output_rate));
  require(std::isfinite(sim.control_rate) && sim.control_rate >= 0.0,
          "integrator.control_rate: expected 0 (continuous) or a rate > 0 Hz, got " +
              std::to_string(sim.control_rate));
  require(std::isfinite(sim.duration) && sim.duration >= 0.0,
          "duration: expected a duration >= 0 s, got " + std::to_string(sim.duration));
  require(std::isfinite(sim.hover_before) && sim.hover_before >= 0.0,
          "hover_before: expected a duration >= 0 s, got " + std::to_string(sim.hover_before));
  require(std::isfinite(sim.divergence_limit) && sim.divergence_limit >= 0.0,
          "divergence_limit: expected a limit >= 0 m, got " + std::to_string(sim.divergence_limit));
}

namespace detail {

/// Pre-drawn measurement noise, one State per hold interval.
class NoiseTable {
 public:
  NoiseTable(const NoiseOptions& options, double t0, double t_end, double rate)
      : t0_(t0), rate_(rate) {
    if (!options.enabled()) return;
    const double span = std::max(t_end - t0, 0.0) * rate;
    require(span < 5e7, "plant.noise.rate: too many noise samples (" + std::to_string(span) + ")");
    const std::size_t count = static_cast<std::size_t>(std::ceil(span)) + 2;
    std::mt19937_64 rng(options.seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    const std::array<double, 10> sd{
        options.position, options.velocity, options.position, options.velocity, options.position,
        options.velocity, options.attitude, options.rates,    options.attitude, options.rates};
    values_.resize(count);
    for (State& n : values_) {
      for (int i = 0; i < 10; ++i) n[i] = sd[static_cast<std::size_t>(i)] * normal(rng);
    }
  }
  bool enabled() const { return !values_.empty(); }
  double rate() const { return rate_; }
  /// Index of the hold interval that contains t.
  std::size_t index(double t) const {
    const double k = std::floor((t - t0_) * rate_ + 1e-9);
    if (!(k > 0.0)) return 0;
    return std::min(static_cast<std::size_t>(k), values_.size() - 1);
  }
  const State& at(std::size_t k) const { return values_[std::min(k, values_.size() - 1)]; }

 private:
  double t0_;
  double rate_;
  std::vector<State> values_;
};

inline TrackingMetrics compute_metrics(const std::vector<TrackingSample>& samples,
                                       const Eigen::Vector3d& effort) {
  TrackingMetrics m;
  m.control_effort = effort;
  m.control_effort_total = effort.sum();
  if (samples.empty()) return m;
  Eigen::Vector3d sq = Eigen::Vector3d::Zero();
  double sq3 = 0.0, sqv = 0.0;
  using namespace state_index;
  for (const TrackingSample& s : samples) {
    sq += s.error.cwiseAbs2();
    sq3 += s.error.squaredNorm();
    const Eigen::Vector3d v(s.state[kVx], s.state[kVy], s.state[kVz]);
    sqv += (v - s.reference_velocity).squaredNorm();
    m.max_abs_error = m.max_abs_error.cwiseMax(s.error.cwiseAbs());
    m.max_error_3d = std::max(m.max_error_3d, s.error.norm());
    m.max_abs_input = m.max_abs_input.cwiseMax(s.input.cwiseAbs());
  }
  const double n = static_cast<double>(samples.size());
  m.rms_error = (sq / n).cwiseSqrt();
  m.rms_error_3d = std::sqrt(sq3 / n);
  m.rms_velocity_error = std::sqrt(sqv / n);
  return m;
}

/// The loop's view of a controller without state: the same step in both modes.
template <class Reference>
class StatelessLoop {
 public:
  explicit StatelessLoop(const TrajectoryTracker<Reference>& tracker) : tracker_(tracker) {}
  const TrajectoryTracker<Reference>& tracker() const { return tracker_; }
  int ode_states(bool /*sampled*/) const { return 0; }
  /// Before `until` the controller is given the jet `held` instead of the reference's.
  void hold(double until, const ReferenceJet& held) {
    hold_until_ = until;
    held_ = held;
  }
  void start(double /*t0*/, const State& /*measured*/, double* /*z*/) {}
  ControlOutput continuous(double t, const State& measured, const double* /*z*/,
                           double* /*z_dot*/) const noexcept {
    if (t < hold_until_) return tracker_.controller()(held_, measured);
    return tracker_(t, measured);
  }
  ControlOutput sampled(double t, const State& measured) noexcept {
    return continuous(t, measured, nullptr, nullptr);
  }
  double switch_time() const { return -std::numeric_limits<double>::infinity(); }

 private:
  const TrajectoryTracker<Reference>& tracker_;
  double hold_until_ = -std::numeric_limits<double>::infinity();
  ReferenceJet held_ = ReferenceJet::Zero();
};

/// The loop's view of an ObserverTracker: continuous mode, the observer state is part of the ODE
/// (its derivative written beside the plant's); sampled mode, the tracker (a copy owned here)
/// steps its discrete observer.
template <class Reference>
class ObserverLoop {
 public:
  ObserverLoop(const ObserverTracker<Reference>& tracker, const DisturbanceEstimate& initial)
      : observer_tracker_(tracker), initial_(initial) {}
  const TrajectoryTracker<Reference>& tracker() const { return observer_tracker_.tracker(); }
  int ode_states(bool sampled) const { return sampled ? 0 : kMaxObserverStates; }
  void hold(double until, const ReferenceJet& held) {
    hold_until_ = until;
    held_ = held;
  }
  /// The end of the observer's start-up phase (the ODE changes there), or -infinity.
  double switch_time() const {
    const double s = observer_tracker_.observer().startup();
    return s > 0.0 ? t0_ + s : -std::numeric_limits<double>::infinity();
  }
  void start(double t0, const State& measured, double* z) {
    t0_ = t0;
    observer_tracker_.reset(t0, measured, initial_);
    if (z) {
      Eigen::Map<ObserverState> state(z);
      state = observer_tracker_.observer().consistent_state(measured, initial_);
    }
  }
  ControlOutput continuous(double t, const State& measured, const double* z,
                           double* z_dot) const noexcept {
    const Eigen::Map<const ObserverState> zhat(z);
    const ControlOutput o = t < hold_until_
                                ? observer_tracker_.observer_controller().law(held_, measured, zhat)
                                : observer_tracker_.law(t, measured, zhat);
    if (z_dot && o.status == ControlStatus::kOk) {
      Eigen::Map<ObserverState> rate(z_dot);
      rate = observer_tracker_.observer().rate(zhat, measured, o.u,
                                               observer_tracker_.observer().full_after(t - t0_));
    }
    return o;
  }
  ControlOutput sampled(double t, const State& measured) noexcept {
    if (t < hold_until_) return observer_tracker_.step(t, measured, held_);
    return observer_tracker_.step(t, measured);
  }

 private:
  ObserverTracker<Reference> observer_tracker_;
  DisturbanceEstimate initial_;
  double t0_ = 0.0;
  double hold_until_ = -std::numeric_limits<double>::infinity();
  ReferenceJet held_ = ReferenceJet::Zero();
};

template <class Loop>
SimulationResult run_closed_loop(Loop& loop, const PlantOptions& plant,
                                 const SimulationOptions& sim);

}  // namespace detail

/// Runs the closed loop from the reference's t0 for `sim.duration` (0: the reference's
/// duration). Throws Error for invalid options or when the reference's initial state cannot be
/// computed; every failure during the run is reported in the result.
template <class Reference>
SimulationResult simulate_closed_loop(const TrajectoryTracker<Reference>& tracker,
                                      const PlantOptions& plant, const SimulationOptions& sim) {
  detail::StatelessLoop<Reference> loop(tracker);
  return detail::run_closed_loop(loop, plant, sim);
}

/// The same for fb_dob / ff_dob with their observer, started consistent with the first
/// measurement and with the estimate `initial` (zero: nothing known; the tracker is copied, its
/// own state is not changed).
template <class Reference>
SimulationResult simulate_closed_loop(const ObserverTracker<Reference>& tracker,
                                      const PlantOptions& plant, const SimulationOptions& sim,
                                      const DisturbanceEstimate& initial = DisturbanceEstimate{}) {
  detail::ObserverLoop<Reference> loop(tracker, initial);
  return detail::run_closed_loop(loop, plant, sim);
}

template <class Loop>
SimulationResult detail::run_closed_loop(Loop& loop, const PlantOptions& plant,
                                         const SimulationOptions& sim) {
  using namespace state_index;
  validate_simulation_options(plant, sim);
  const auto& tracker = loop.tracker();
  const VehicleParameters& vehicle = tracker.controller().vehicle();
  const double t0 = tracker.reference().t0();
  const double duration = sim.duration > 0.0 ? sim.duration : tracker.reference().tf() - t0;
  require(std::isfinite(duration) && duration > 0.0,
          "simulation: expected a positive duration, got " + std::to_string(duration));
  const double t_end = t0 + duration;
  const bool sampled = sim.control_rate > 0.0;
  const double delta_l = plant.arm_length_error * vehicle.arm_length;  // Delta_l of (66)-(67)
  // With a hover before the mission the run starts at ts < t0 (SimulationOptions::hover_before),
  // the controller holding the reference's initial position until t0.
  const bool hover = sim.hover_before > 0.0;
  const double ts = t0 - sim.hover_before;

  const FlatnessMap map(vehicle);
  FlatJetN<4> initial_jet = tracker.reference().template jet<4>(t0);
  if (hover) {
    initial_jet.rightCols<4>().setZero();
    ReferenceJet held = ReferenceJet::Zero();
    held.col(0) = initial_jet.col(0);
    loop.hold(t0, held);
  }
  const FlatStateInput start = map(initial_jet);
  require(start.status == FlatnessStatus::kOk,
          std::string("simulation: the reference's initial state is undefined: ") +
              to_string(start.status));
  const State X0 = start.state + plant.initial_offset;

  const double noise_rate =
      plant.noise.rate > 0.0 ? plant.noise.rate : (sampled ? sim.control_rate : 1000.0);
  const detail::NoiseTable noise(plant.noise, ts, t_end, noise_rate);
  State noise_now = State::Zero();

  SimulationResult result;
  Input held_u = Input::Zero();
  ControlStatus rhs_control_status = ControlStatus::kOk;
  bool disturbance_failed = false;
  std::string disturbance_message;

  auto disturbance_at = [&](double t, Disturbance& d) -> bool {
    if (!plant.disturbance) {
      d.setZero();
      return true;
    }
    try {
      d = plant.disturbance(t);
    } catch (const std::exception& e) {
      disturbance_message = e.what();
      return false;
    } catch (...) {
      disturbance_message = "unknown exception";
      return false;
    }
    if (!d.allFinite()) {
      disturbance_message = "non-finite value at t = " + std::to_string(t);
      return false;
    }
    return true;
  };

  constexpr int kPlantStates = 13;  // X and the three effort integrals
  const int extra = loop.ode_states(sampled);
  auto rhs = [&](double t, const double* y, double* ydot) -> int {
    const Eigen::Map<const State> X(y);
    if (!X.allFinite()) return 1;
    Input u = held_u;
    if (!sampled) {
      ++result.controller_calls;
      const ControlOutput o =
          loop.continuous(t, X + noise_now, y + kPlantStates, ydot + kPlantStates);
      if (o.status != ControlStatus::kOk) {
        rhs_control_status = o.status;
        return 1;  // recoverable: CVODE retries with a smaller step
      }
      u = o.u;
    }
    Disturbance d;
    if (!disturbance_at(t, d)) {
      disturbance_failed = true;
      return -1;
    }
    const State Xdot = quadrotor_dynamics(X, u, vehicle, delta_l, d);
    if (!Xdot.allFinite()) return 1;
    for (int i = 0; i < 10; ++i) ydot[i] = Xdot[i];
    for (int i = 0; i < 3; ++i) ydot[10 + i] = u[i] * u[i];
    return 0;
  };

  LoopIntegrator integrator(sampled && sim.sampled_integrator == SampledIntegrator::kDormandPrince,
                            kPlantStates + extra, rhs, sim.integrator);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(kPlantStates + extra);
  y.head<10>() = X0;

  auto stop = [&](SimulationStatus status, double t, const State& X, const std::string& why) {
    result.status = status;
    result.failure_time = t;
    result.failure_state = X;
    result.end_time = t;
    result.message = why;
  };
  auto time_text = [](double t) { return std::to_string(t) + " s"; };

  auto record = [&](double t, const State& X, const Input& u,
                    const Eigen::Matrix<double, 5, 1>& estimate) -> bool {
    const auto Fd = tracker.reference().template jet<1>(t);
    TrackingSample s;
    s.t = t;
    s.reference = Fd.col(0);
    s.reference_velocity = Fd.col(1);
    s.state = X;
    s.input = u;
    s.error = Eigen::Vector3d(X[kX], X[kY], X[kZ]) - s.reference;
    s.estimate = estimate;
    result.samples.push_back(s);
    if (sim.divergence_limit > 0.0 && !(s.error.norm() <= sim.divergence_limit)) {
      stop(SimulationStatus::kDiverged, t, X,
           "position error " + std::to_string(s.error.norm()) + " m above the divergence limit " +
               std::to_string(sim.divergence_limit) + " m at t = " + time_text(t));
      return false;
    }
    return true;
  };

  // The controller at a sample (sampled mode: a step of the discrete loop) or at an output time
  // (continuous mode: the law at the ODE's state z); u and the estimate it used come back.
  Eigen::Matrix<double, 5, 1> estimate_now = Eigen::Matrix<double, 5, 1>::Zero();
  auto control_at = [&](double t, const State& X, const double* z, Input& u) -> bool {
    ++result.controller_calls;
    const ControlOutput o =
        sampled ? loop.sampled(t, X + noise_now) : loop.continuous(t, X + noise_now, z, nullptr);
    if (o.status != ControlStatus::kOk) {
      result.control_status = o.status;
      stop(SimulationStatus::kControllerFailure, t, X,
           std::string("controller: ") + to_string(o.status) + " at t = " + time_text(t));
      return false;
    }
    u = o.u;
    estimate_now = o.disturbance_estimate;
    return true;
  };

  const double tol = 1e-12 * std::max(1.0, std::abs(t_end));
  const double expected = duration * sim.output_rate + 2.0;
  if (expected < 1e7) result.samples.reserve(static_cast<std::size_t>(expected));

  if (noise.enabled()) noise_now = noise.at(noise.index(ts));
  loop.start(ts, X0 + noise_now, extra > 0 ? y.data() + kPlantStates : nullptr);
  Input u_now;
  if (!control_at(ts, X0, y.data() + kPlantStates, u_now)) {
    result.statistics = integrator.statistics();
    result.metrics = detail::compute_metrics(result.samples, Eigen::Vector3d::Zero());
    return result;
  }
  held_u = u_now;
  integrator.reset(ts, y);
  // Without a hover the first sample is the start; with one, the first output time is t0.
  bool running = hover || record(t0, X0, u_now, estimate_now);
  Eigen::Vector3d effort_at_t0 = Eigen::Vector3d::Zero();  // the hover's share, left out

  long out_i = hover ? 0 : 1, ctrl_k = 1;
  std::size_t noise_k = noise.enabled() ? noise.index(ts) + 1 : 0;
  const double inf = std::numeric_limits<double>::infinity();
  // The reference's end, where its jet jumps (see the header comment); only the continuous
  // mode's right-hand side sees the reference.
  const double t_ref_end = tracker.reference().tf();
  bool ref_end_ahead = !sampled && t_ref_end > t0 + tol && t_ref_end < t_end - tol;
  // The observer's switch from its start-up phase (continuous mode: the ODE changes there).
  const double t_switch = loop.switch_time();
  bool switch_ahead = !sampled && t_switch > ts + tol && t_switch < t_end - tol;
  // The end of the hover, where the reference takes over from the hold.
  bool start_ahead = hover && !sampled;
  double t = ts;
  while (running && t < t_end - tol) {
    const double t_out = t0 + static_cast<double>(out_i) / sim.output_rate;
    const double t_ctrl = sampled ? ts + static_cast<double>(ctrl_k) / sim.control_rate : inf;
    const double t_noise =
        (!sampled && noise.enabled()) ? ts + static_cast<double>(noise_k) / noise.rate() : inf;
    const double t_jump = start_ahead ? t0 : (ref_end_ahead ? t_ref_end : inf);
    const double t_phase = switch_ahead ? t_switch : inf;
    const double te = std::min({t_out, t_ctrl, t_noise, t_jump, t_phase, t_end});
    rhs_control_status = ControlStatus::kOk;
    const IntegratorStatus status = integrator.advance_to(te);
    if (status != IntegratorStatus::kOk) {
      const auto Y = integrator.state();
      const State X = Y.head<10>();
      result.integrator_status = status;
      if (disturbance_failed) {
        stop(SimulationStatus::kDisturbanceFailure, integrator.time(), X,
             "disturbance: " + disturbance_message);
      } else if (rhs_control_status != ControlStatus::kOk) {
        result.control_status = rhs_control_status;
        stop(SimulationStatus::kControllerFailure, integrator.time(), X,
             std::string("controller: ") + to_string(rhs_control_status) + " near t = " +
                 time_text(integrator.time()) + " (integrator: " + to_string(status) + ")");
      } else {
        stop(SimulationStatus::kIntegratorFailure, integrator.time(), X,
             std::string("integrator: ") + to_string(status) +
                 " at t = " + time_text(integrator.time()) +
                 (integrator.message().empty() ? "" : " (" + integrator.message() + ")"));
      }
      break;
    }
    t = te;
    y = integrator.state();
    const State X = y.head<10>();
    const bool is_out = std::abs(te - t_out) <= tol;
    const bool is_ctrl = std::abs(te - t_ctrl) <= tol;
    const bool is_noise = std::abs(te - t_noise) <= tol;
    const bool is_end = std::abs(te - t_end) <= tol;
    bool reinit = false;
    if (switch_ahead && std::abs(te - t_phase) <= tol) {
      switch_ahead = false;
      reinit = true;
    }
    if (start_ahead && std::abs(te - t0) <= tol) {
      start_ahead = false;
      reinit = true;
    } else if (ref_end_ahead && std::abs(te - t_jump) <= tol) {
      ref_end_ahead = false;
      reinit = true;
    }
    if (is_noise) {
      noise_now = noise.at(noise_k++);
      reinit = true;
    }
    if (is_ctrl) {
      if (noise.enabled()) noise_now = noise.at(noise.index(te));
      if (!control_at(te, X, nullptr, held_u)) break;
      ++ctrl_k;
      reinit = true;
    }
    if (reinit && !is_end) integrator.reset(te, y);
    if (is_out || is_end) {
      Input u = held_u;
      if (!sampled && !control_at(te, X, y.data() + kPlantStates, u)) break;
      if (hover && result.samples.empty()) effort_at_t0 = y.segment<3>(10);
      if (!record(te, X, u, estimate_now)) break;
      if (is_out) ++out_i;
    }
  }
  if (result.ok()) result.end_time = t;
  result.statistics = integrator.statistics();
  const auto Y = integrator.state();
  result.metrics = detail::compute_metrics(result.samples, Y.segment<3>(10) - effort_at_t0);
  return result;
}

}  // namespace flatquad

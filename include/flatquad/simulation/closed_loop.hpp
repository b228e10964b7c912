// The closed-loop tracking experiment of paper Sec. 7: a TrajectoryTracker (or an ObserverTracker,
// fb_dob / ff_dob) against the uncertain plant (63)-(67) integrated by CVODE (BDF, Newton, dense;
// CvodeIntegrator).
//
//  * Plant: true arm length l (1 + arm_length_error) (the controller knows only l), disturbances
//    d(t) (PlantOptions::disturbance, e.g. a DisturbanceFunction), initial offset added to the
//    reference's initial state (the exact flatness map of the reference at t0). The equations:
//    the paper's (63)-(67) (the default) or the 6-DOF rigid body with its yaw loop
//    (PlantOptions::model, model/rigid_body.hpp; the controller sees the paper's 10-state of it);
//    ideal inputs (the default) or rotors (PlantOptions::actuator, vehicle_plant.hpp): the command
//    is allocated and clamped, the rotor thrusts follow (A2) as 4 extra ODE states started at the
//    first command's steady state, and their wrench acts. Effort integrals and the samples' inputs
//    are the applied ones.
//  * Delays (sampled mode only): the controller at the tick t_k receives the plant at
//    t_k - measurement_delay (the initial state before the start) plus the noise drawn for t_k,
//    and its command acts from t_k + input_delay (the first command acts until then). Capture and
//    activation times are stop points of the integrator, held exactly (FIFOs of captured states
//    and pending commands), which restarts at activations as at samples.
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
// The Loop concept (run_closed_loop; StatelessLoop and ObserverLoop below are its two models):
//   tracker()                 the TrajectoryTracker (reference, controller, vehicle)
//   ode_states(sampled)       how many states the loop integrates with the plant (continuous)
//   hold(until, jet)          before `until` the controller gets `jet` instead of the reference
//   start(ts, measured, z)    at the start, with the first measurement; z its ODE states or null
//   continuous(t, measured, z, z_dot)   the law inside the right-hand side (z_dot null: output)
//   sampled(t, measured)      one step of the discrete law at the tick t = t_k
//   switch_time()             where the loop's ODE changes (or -infinity)
// `measured` is all a law receives: the paper's 10-state of the plant at t_k - measurement_delay
// plus the noise. The true rotor thrusts, the pending commands and the rigid body's yaw never
// reach it: a law that models the actuator or the delays keeps its own model of them (from its
// own options and the commands it returned).
//
// Needs the flatquad::cvode target.
#pragma once

#include <algorithm>
#include <cmath>
#include <deque>
#include <exception>
#include <limits>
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
#include "flatquad/simulation/simulation_result.hpp"
#include "flatquad/simulation/vehicle_plant.hpp"

namespace flatquad {

namespace detail {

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
  validate_plant_options(plant, vehicle);
  const double t0 = tracker.reference().t0();
  const double duration = sim.duration > 0.0 ? sim.duration : tracker.reference().tf() - t0;
  require(std::isfinite(duration) && duration > 0.0,
          "simulation: expected a positive duration, got " + std::to_string(duration));
  const double t_end = t0 + duration;
  const bool sampled = sim.control_rate > 0.0;
  const detail::VehiclePlant vp(vehicle, plant);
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
  result.rigid_body = vp.rigid();
  result.actuator = vp.has_actuator();
  Wrench held_w = Wrench::Zero();  // sampled mode: the command acting (u1, u2, u3, tau_z)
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

  // y = [plant, effort (3), rotors (0 or 4), the loop's states]; the paper's plant with ideal
  // inputs has 13 before the loop's, as always.
  const int i_effort = vp.effort_index(), i_rotor = vp.rotor_index(), i_loop = vp.states();
  const int extra = loop.ode_states(sampled);
  auto rhs = [&](double t, const double* y, double* ydot) -> int {
    if (!vp.finite(y)) return 1;
    const State X = vp.paper_state(y);
    Wrench w = held_w;
    if (!sampled) {
      ++result.controller_calls;
      const ControlOutput o = loop.continuous(t, X + noise_now, y + i_loop, ydot + i_loop);
      if (o.status != ControlStatus::kOk) {
        rhs_control_status = o.status;
        return 1;  // recoverable: CVODE retries with a smaller step
      }
      w = vp.command(o.u, y);
    }
    Disturbance d;
    if (!disturbance_at(t, d)) {
      disturbance_failed = true;
      return -1;
    }
    const Wrench a = vp.applied(w, y + i_rotor);
    if (!vp.rate(y, X, a, d, ydot)) return 1;
    for (int i = 0; i < 3; ++i) ydot[i_effort + i] = a[i] * a[i];
    if (vp.rotor_states() > 0) vp.rotor_rate(w, y + i_rotor, ydot + i_rotor);
    return 0;
  };

  LoopIntegrator integrator(sampled && sim.sampled_integrator == SampledIntegrator::kDormandPrince,
                            i_loop + extra, rhs, sim.integrator);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(i_loop + extra);
  vp.initial_state(X0, y.data());
  const detail::VehiclePlant::Vector y_initial = vp.copy(y.data());

  auto stop = [&](SimulationStatus status, double t, const State& X, const std::string& why) {
    result.status = status;
    result.failure_time = t;
    result.failure_state = X;
    result.end_time = t;
    result.message = why;
  };
  auto time_text = [](double t) { return std::to_string(t) + " s"; };

  // A sample at t of the ODE state yt under the command w (the applied inputs from the rotors).
  auto record = [&](double t, const double* yt, const Wrench& w,
                    const Eigen::Matrix<double, 5, 1>& estimate) -> bool {
    const auto Fd = tracker.reference().template jet<1>(t);
    TrackingSample s;
    const State X = vp.paper_state(yt, &s.psi, &s.psi_dot);
    s.t = t;
    s.reference = Fd.col(0);
    s.reference_velocity = Fd.col(1);
    s.state = X;
    s.input = vp.applied(w, yt + i_rotor, &s.rotor_thrusts).template head<3>();
    if (vp.has_actuator()) s.command = w.head<3>();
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

  // The controller at a sample (sampled mode: a step of the discrete loop on the measured plant
  // state ym, delayed) or at an output time (continuous mode: the law at the ODE's state z); the
  // command w (with the yaw loop's tau_z at ym) and the estimate it used come back. X is the plant
  // now (for a failure).
  Eigen::Matrix<double, 5, 1> estimate_now = Eigen::Matrix<double, 5, 1>::Zero();
  auto control_at = [&](double t, const double* ym, const State& X, const double* z,
                        Wrench& w) -> bool {
    ++result.controller_calls;
    const State measured = vp.paper_state(ym) + noise_now;
    const ControlOutput o =
        sampled ? loop.sampled(t, measured) : loop.continuous(t, measured, z, nullptr);
    if (o.status != ControlStatus::kOk) {
      result.control_status = o.status;
      stop(SimulationStatus::kControllerFailure, t, X,
           std::string("controller: ") + to_string(o.status) + " at t = " + time_text(t));
      return false;
    }
    w = vp.command(o.u, ym);
    estimate_now = o.disturbance_estimate;
    return true;
  };

  const double tol = 1e-12 * std::max(1.0, std::abs(t_end));
  const double expected = duration * sim.output_rate + 2.0;
  if (expected < 1e7) result.samples.reserve(static_cast<std::size_t>(expected));

  if (noise.enabled()) noise_now = noise.at(noise.index(ts));
  loop.start(ts, X0 + noise_now, extra > 0 ? y.data() + i_loop : nullptr);
  Wrench w_now;
  if (!control_at(ts, y.data(), X0, y.data() + i_loop, w_now)) {
    result.statistics = integrator.statistics();
    result.metrics = detail::compute_metrics(result.samples, Eigen::Vector3d::Zero());
    return result;
  }
  held_w = w_now;
  // The rotors already spin at the first command (no start transient).
  if (vp.rotor_states() > 0) {
    y.segment<4>(i_rotor) = vp.rotor_command(w_now);
  }
  integrator.reset(ts, y);
  // Without a hover the first sample is the start; with one, the first output time is t0.
  bool running = hover || record(t0, y.data(), w_now, estimate_now);
  Eigen::Vector3d effort_at_t0 = Eigen::Vector3d::Zero();  // the hover's share, left out

  // Delays (sampled mode): the measurement of tick k is the plant at its capture time
  // ts + k / rate - measurement_delay (before ts: the initial state), the command of tick k acts
  // from ts + k / rate + input_delay. Both are stop points of the integrator.
  const double measurement_delay = sampled ? plant.measurement_delay : 0.0;
  const double input_delay = sampled ? plant.input_delay : 0.0;
  struct Pending {
    double t;
    Wrench w;
  };
  std::deque<detail::VehiclePlant::Vector> captured;
  std::deque<Pending> pending;
  auto capture_time = [&](long k) {
    return ts + static_cast<double>(k) / sim.control_rate - measurement_delay;
  };
  long capture_k = 1;
  if (measurement_delay > 0.0) {
    while (capture_time(capture_k) <= ts + tol) ++capture_k;
  }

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
    const double t_capture = measurement_delay > 0.0 ? capture_time(capture_k) : inf;
    const double t_act = pending.empty() ? inf : pending.front().t;
    const double te = std::min({t_out, t_ctrl, t_noise, t_jump, t_phase, t_capture, t_act, t_end});
    rhs_control_status = ControlStatus::kOk;
    const IntegratorStatus status = integrator.advance_to(te);
    if (status != IntegratorStatus::kOk) {
      const auto Y = integrator.state();
      const State X = vp.paper_state(Y.data());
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
    const State X = vp.paper_state(y.data());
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
    // A capture only reads the state (the ODE does not change there: no restart).
    if (std::abs(te - t_capture) <= tol) {
      captured.push_back(vp.copy(y.data()));
      ++capture_k;
    }
    bool command_changed = false;
    if (std::abs(te - t_act) <= tol) {
      held_w = pending.front().w;
      pending.pop_front();
      command_changed = true;
    }
    if (is_ctrl) {
      if (noise.enabled()) noise_now = noise.at(noise.index(te));
      // The measurement of this tick: the plant now, or at te - measurement_delay.
      detail::VehiclePlant::Vector ym = vp.copy(y.data());
      if (measurement_delay > 0.0) {
        if (capture_time(ctrl_k) <= ts + tol) {
          ym = y_initial;
        } else if (!captured.empty()) {
          ym = captured.front();
          captured.pop_front();
        }
      }
      Wrench w;
      if (!control_at(te, ym.data(), X, nullptr, w)) break;
      if (input_delay > 0.0) {
        pending.push_back({te + input_delay, w});
      } else {
        held_w = w;
        command_changed = true;
      }
      ++ctrl_k;
      reinit = true;
    }
    if (command_changed) {
      vp.snap_rotors(vp.rotor_command(held_w), y.data() + i_rotor);
      reinit = true;
    }
    if (reinit && !is_end) {
      vp.normalize(y.data());
      integrator.reset(te, y);
    }
    if (is_out || is_end) {
      Wrench w = held_w;
      if (!sampled && !control_at(te, y.data(), X, y.data() + i_loop, w)) break;
      if (hover && result.samples.empty()) effort_at_t0 = y.segment<3>(i_effort);
      if (!record(te, y.data(), w, estimate_now)) break;
      if (is_out) ++out_i;
    }
  }
  if (result.ok()) result.end_time = t;
  result.statistics = integrator.statistics();
  const auto Y = integrator.state();
  result.metrics = detail::compute_metrics(result.samples, Y.segment<3>(i_effort) - effort_at_t0);
  return result;
}

}  // namespace flatquad

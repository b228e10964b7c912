// CompensatedController: any of the six laws with a model of the vehicle between the law and the
// flight: rotor lag and limits, a measurement delay and an input delay (docs/controllers.md,
// "Laws that know the vehicle"). The stateful step an autopilot calls at every control tick:
//
//   controller.reset();                                   // forget the history
//   u = controller.step(t, measured, jet_at).u;           // every tick
//
// where `measured` is the state the autopilot has at t (taken measurement_delay earlier) and
// jet_at(s) the reference jet at time s (a callable; the overload with one jet shifts it by its
// Taylor series). The caller gives nothing more: the rotors' state is the law's own model of them.
//
// One step at tick t with the measurement X_m of time t_m = t - tau_m, the command acting from
// t_a = t + tau_i (tau_m, tau_i the modelled delays):
//  1. Observer (fb_dob, ff_dob): propagated from the last measurement's time to t_m under the
//     input the rotors applied over that interval by the law's actuator model (its exact mean,
//     (A2) of model/actuator.hpp), then corrected with X_m ((O3)-(O4)): the observer sees what
//     acts, so the lag and the delay are not taken for a disturbance.
//  2. Prediction (P1): the nominal model (7)-(11) with the estimated disturbance (w and its
//     derivatives) integrated from X_m at t_m to t_a under the modelled applied inputs (RK4,
//     steps of at most `prediction_step`, breaking at every command's activation): a Smith
//     predictor by the model.
//  3. The law at the predicted state, the reference at t_a and the estimate there: u_des, and the
//     rotor thrusts f_des = A^-1 (u_des, 0) (A1).
//  4. Lead (P2): with rotor lag, the command that makes the lagged rotors follow f_des is
//     c = f_des + tau f_des' (tau by the direction, (A2)); f_des' is the law's derivative along the
//     model's flow, (f_des(t_a + h) - f_des(t_a)) / h with the state predicted h further under
//     u_des. Any difference between the rotors and f_des then decays at 1 / tau.
//  5. Saturation: with rotor limits, the command is saturated with thrust priority
//     (RotorAllocation::saturated_thrusts) before it is sent, and the actuator model runs on the
//     saturated command, so the observer does not wind up against the limits.
//
// With no lag, no delay and no limits modelled, steps 1-5 reduce to the plain law (and the
// observer law's ObserverController step) but for the exact mean of a held input, which is the
// held input: tested. Nothing allocates; the history is a fixed ring of kCompensationHistory
// commands, enough for delays up to that many control periods.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "flatquad/control/control_status.hpp"
#include "flatquad/control/disturbance_observer.hpp"
#include "flatquad/control/feedback_law.hpp"
#include "flatquad/control/flatness_controllers.hpp"
#include "flatquad/control/trajectory_tracker.hpp"
#include "flatquad/core/error.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/model/actuator.hpp"
#include "flatquad/model/euler_torque_map.hpp"
#include "flatquad/model/quadrotor_model.hpp"

namespace flatquad {

/// Commands kept for the prediction (the delays over the control period, plus two).
inline constexpr int kCompensationHistory = 128;

/// track.compensation: what the law knows of the vehicle. All off by default (the plain law).
struct CompensationOptions {
  /// The law's model of the rotors (layout, lag, limits); used when `actuator_model` is set.
  RotorOptions actuator;
  bool actuator_model = false;
  double measurement_delay = 0.0;  ///< tau_m: the measurement's age at the tick [s]
  double input_delay = 0.0;        ///< tau_i: from the tick to when the command acts [s]
  /// (P2): feed the lag's inverse (needs a modelled lag to do anything).
  bool lead = true;
  double lead_step = 1e-3;  ///< h of (P2) [s]
  double lead_gain = 1.0;   ///< kappa in [0, 1]: c = f_des + kappa tau f_des'
  /// Lead the collective thrust too (else only the torques, the rotors' differential part).
  bool lead_collective = true;
  double prediction_step = 2e-3;  ///< the longest RK4 step of (P1) [s]
  /// The rotor time constants the observer's model of the applied input uses [s]; negative:
  /// the actuator model's (`actuator.lag_up`, `lag_down`). A value above the true lag keeps the
  /// observer's loop around the rotors a negative feedback whatever the true lag below it
  /// (docs/controllers.md), at the price of a slower estimate during fast thrust changes.
  double observer_lag = -1.0;
  /// The vehicle is a rigid body (track.plant.model: rigid_body): the law's commanded Euler
  /// accelerations become body torques by (E3) of model/euler_torque_map.hpp, and the modelled
  /// applied torques become Euler accelerations by (E4) for the observer and the prediction.
  bool rigid_body = false;
  /// Hand the law the estimate's derivatives (w', w''; (D3)-(D6)) or only w itself.
  bool estimate_derivatives = true;

  bool enabled() const {
    return actuator_model || measurement_delay > 0.0 || input_delay > 0.0 || rigid_body;
  }

  /// Throws Error naming `name` (e.g. "track.compensation") for values outside their domain.
  void validate(const std::string& name) const {
    if (actuator_model) actuator.validate(name + ".actuator");
    for (const auto& [value, key] : {std::pair{measurement_delay, "measurement_delay"},
                                     std::pair{input_delay, "input_delay"}}) {
      require(std::isfinite(value) && value >= 0.0 && value <= 1.0,
              name + "." + key + ": expected a delay in [0, 1] s, got " + std::to_string(value));
    }
    require(std::isfinite(observer_lag) && observer_lag <= 10.0,
            name +
                ".observer_lag: expected a time constant in [0, 10] s (or negative: the "
                "actuator's), got " +
                std::to_string(observer_lag));
    require(std::isfinite(lead_step) && lead_step > 0.0 && lead_step <= 0.1,
            name + ".lead_step: expected a step in (0, 0.1] s, got " + std::to_string(lead_step));
    require(std::isfinite(prediction_step) && prediction_step > 0.0 && prediction_step <= 0.1,
            name + ".prediction_step: expected a step in (0, 0.1] s, got " +
                std::to_string(prediction_step));
  }
};

class CompensatedController {
 public:
  /// Throws Error for invalid options; the observer is used by fb_dob and ff_dob only.
  CompensatedController(FlatnessController law, DisturbanceObserver observer,
                        const CompensationOptions& options)
      : law_(std::move(law)),
        observer_(std::move(observer)),
        options_(options),
        rotors_(options.actuator_model ? options.actuator : RotorOptions{},
                "track.compensation.actuator"),
        observer_rotors_(rotors_.options()) {
    options.validate("track.compensation");
    if (options.observer_lag >= 0.0) {
      observer_rotors_.lag_up = observer_rotors_.lag_down = options.observer_lag;
    }
  }

  const FlatnessController& law() const { return law_; }
  const DisturbanceObserver& observer() const { return observer_; }
  const CompensationOptions& options() const { return options_; }
  const RotorAllocation& rotors() const { return rotors_; }

  /// Forgets the history: the next step starts the observer and the actuator model afresh.
  void reset() noexcept { started_ = false; }

  /// One control tick at t [s] with the measurement taken measurement_delay before it and the
  /// reference jet as a function of time. Allocates nothing, throws nothing (if jet_at does not).
  template <class JetAt>
  ControlOutput step(double t, const State& measured, const JetAt& jet_at) noexcept {
    ControlOutput failed;
    failed.status = ControlStatus::kNonFinite;
    if (!std::isfinite(t) || !measured.allFinite() || (started_ && !(t > last_t_))) return failed;
    const double tm = t - options_.measurement_delay;
    const double ta = t + options_.input_delay;
    const bool first = !started_;
    if (first) start(tm, measured);
    if (!first && !update_observer(tm, measured)) return failed;
    last_t_ = t;
    last_tm_ = tm;
    last_measured_ = measured;

    const DisturbanceEstimate w = estimate();
    // (P1); on the first tick there is no history: the vehicle is where it was measured.
    State X = measured;
    if (!first && !predict(tm, ta, w, X)) return failed;
    const DisturbanceEstimate wa = shifted(w, ta - tm);
    ControlOutput out = evaluate(jet_at(ta), X, wa);
    if (out.status != ControlStatus::kOk) {
      if (first)
        started_ = false;
      else
        push_command(ta, segments_[last_index()].command);  // the rotors hold what they had
      return out;
    }
    const RotorThrusts f_des = rotors_.thrusts(to_wrench(body_inputs(X, out.u)));
    RotorThrusts command = f_des;
    if (!first && options_.actuator_model && options_.actuator.has_lag() && options_.lead) {
      // The derivative along the flow under the thrust the rotors have (not f_des): then
      // (f - f_des)' = -(f - f_des) / tau whatever the law's gains.
      const double h = options_.lead_step;
      const RotorThrusts now = thrust_at(ta);
      const Wrench acting = rotors_.wrench(now);
      State X2 = X;
      rk4(X2, ta, h, w, tm, [&](double) { return acting; });
      const ControlOutput next = evaluate(jet_at(ta + h), X2, shifted(w, ta + h - tm));
      if (next.status == ControlStatus::kOk && next.u.allFinite()) {
        RotorThrusts rate = (rotors_.thrusts(to_wrench(body_inputs(X2, next.u))) - f_des) / h;
        if (!options_.lead_collective) {
          rate -= rotors_.inverse().col(0) * rotors_.wrench(rate)[0];
        }
        command = lead_command(f_des, rate, now);
      }
    }
    if (options_.actuator_model) {  // rotors always have limits (thrust_min 0: they cannot pull)
      command = rotors_.saturated_thrusts(rotors_.wrench(command));
    }
    if (first) {
      // The rotors were already turning at the first command (the plant's convention).
      segments_[0] = {-std::numeric_limits<double>::infinity(), command, command, command};
      count_ = 1;
      head_ = 0;
    } else {
      push_command(ta, command);
    }
    // Without an actuator model or a rigid body the command is the law's, to the bit.
    if (options_.actuator_model || options_.rigid_body) out.u = rotors_.wrench(command).head<3>();
    out.disturbance_estimate << w.translational.col(0), w.rotational;
    return out;
  }

  /// The same with only the reference jet at t: the jets at later times are its Taylor series
  /// (exact for a polynomial of degree <= 6 in t, the spline piece's leading terms otherwise).
  ControlOutput step(double t, const State& measured, const ReferenceJet& Fd) noexcept {
    return step(t, measured, [&](double s) { return shift_jet(Fd, s - t); });
  }

  /// The estimate at the last measurement (zero for the laws without an observer).
  DisturbanceEstimate estimate() const noexcept {
    return law_.observer() ? observer_.estimate(z_) : DisturbanceEstimate{};
  }

  /// The modelled rotor thrusts at time s [s] (after the first step).
  RotorThrusts thrust_at(double s) const noexcept {
    const int j = segment_at(s);
    const Segment& g = segments_[j];
    return rotor_step(rotors_.options(), g.thrust, g.command, std::max(s - g.start, 0.0));
  }

  /// The jet Fd shifted by dt [s] along its Taylor series.
  static ReferenceJet shift_jet(const ReferenceJet& Fd, double dt) noexcept {
    ReferenceJet J = Fd;
    if (dt == 0.0) return J;
    for (int k = 0; k <= 6; ++k) {
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      double p = 1.0;
      for (int j = k; j <= 6; ++j) {
        c += Fd.col(j) * p;
        p *= dt / static_cast<double>(j - k + 1);
      }
      J.col(k) = c;
    }
    return J;
  }

 private:
  struct Segment {
    double start = 0.0;  ///< when the command starts to act [s]
    RotorThrusts command = RotorThrusts::Zero();
    RotorThrusts thrust = RotorThrusts::Zero();    ///< the rotors' thrust at `start`
    RotorThrusts observed = RotorThrusts::Zero();  ///< the observer model's thrust there
  };

  static Wrench to_wrench(const Input& u) noexcept { return Wrench(u[0], u[1], u[2], 0.0); }

  /// The law's inputs as the vehicle's (E3), and back (E4); the identity on the paper's plant.
  Input body_inputs(const State& X, const Input& u) const noexcept {
    return options_.rigid_body ? to_body_inputs(law_.vehicle(), X, u) : u;
  }
  Input paper_inputs(const State& X, const Input& b) const noexcept {
    return options_.rigid_body ? to_paper_inputs(law_.vehicle(), X, b) : b;
  }

  ControlOutput evaluate(const ReferenceJet& Fd, const State& X,
                         const DisturbanceEstimate& w) const noexcept {
    if (!law_.observer()) return law_(Fd, X);
    if (options_.estimate_derivatives) return law_(Fd, X, w);
    DisturbanceEstimate w0 = w;
    w0.translational.rightCols<2>().setZero();
    return law_(Fd, X, w0);
  }

  void start(double tm, const State& measured) noexcept {
    z_ = observer_.consistent_state(measured);
    start_tm_ = tm;
    discretization_ = ObserverDiscretization{};
    started_ = true;
    count_ = 0;
    head_ = 0;
  }

  /// Step 1: the observer from last_tm_ to tm under the modelled mean input, then corrected.
  bool update_observer(double tm, const State& measured) noexcept {
    if (!law_.observer()) return true;
    const double dt = tm - last_tm_;
    if (!(dt > 0.0)) return false;
    if (!(std::abs(dt - discretization_.period()) <= 1e-12 * dt)) {
      discretization_ = observer_.discretize(dt);
    }
    if (!discretization_.valid()) return false;
    const Input u = paper_inputs(last_measured_, mean_input(last_tm_, tm));
    const ObserverState predicted = observer_.predict(z_, last_measured_, u, discretization_,
                                                      observer_.full_after(last_tm_ - start_tm_));
    z_ = observer_.correct(predicted, measured, discretization_,
                           observer_.full_after(tm - start_tm_));
    return z_.allFinite();
  }

  /// The estimate dt [s] later along its Taylor series (the derivatives the design carries).
  static DisturbanceEstimate shifted(const DisturbanceEstimate& w, double dt) noexcept {
    DisturbanceEstimate s = w;
    s.translational.col(0) +=
        w.translational.col(1) * dt + w.translational.col(2) * (0.5 * dt * dt);
    s.translational.col(1) += w.translational.col(2) * dt;
    return s;
  }

  /// The disturbance of (63)-(67) that gives the estimated accelerations w.
  Disturbance disturbance_of(const DisturbanceEstimate& w) const noexcept {
    return w.in_disturbance_units(law_.vehicle());
  }

  template <class InputAt>
  void rk4(State& X, double t, double h, const DisturbanceEstimate& w, double tw,
           const InputAt& input_at) const noexcept {
    const VehicleParameters& v = law_.vehicle();
    auto f = [&](const State& x, double s) {
      const Input u = paper_inputs(x, input_at(s).template head<3>());
      return quadrotor_dynamics(x, u, v, 0.0, disturbance_of(shifted(w, s - tw)));
    };
    const State k1 = f(X, t);
    const State k2 = f(X + 0.5 * h * k1, t + 0.5 * h);
    const State k3 = f(X + 0.5 * h * k2, t + 0.5 * h);
    const State k4 = f(X + h * k3, t + h);
    X += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }

  /// Step 2 (P1): X from tm to ta under the modelled applied inputs.
  bool predict(double tm, double ta, const DisturbanceEstimate& w, State& X) const noexcept {
    double s = tm;
    while (s < ta - 1e-12) {
      // The next break: a command's activation after s, or ta.
      double next = ta;
      for (int n = 0; n < count_; ++n) {
        const double a = segments_[index(n)].start;
        if (a > s + 1e-12 && a < next) next = a;
      }
      const int pieces =
          std::max(1, static_cast<int>(std::ceil((next - s) / options_.prediction_step - 1e-9)));
      const double h = (next - s) / pieces;
      const int j = segment_at(0.5 * (s + next));
      const Segment& g = segments_[j];
      auto input_at = [&](double r) {
        return rotors_.wrench(
            rotor_step(rotors_.options(), g.thrust, g.command, std::max(r - g.start, 0.0)));
      };
      for (int p = 0; p < pieces; ++p) rk4(X, s + p * h, h, w, tm, input_at);
      s = next;
    }
    return X.allFinite();
  }

  /// The mean applied (u1, u2, u3) over [a, b] by the actuator model.
  Input mean_input(double a, double b) const noexcept {
    Eigen::Vector4d sum = Eigen::Vector4d::Zero();
    double s = a;
    while (s < b) {
      const int j = segment_at(s);
      double next = b;
      for (int n = 0; n < count_; ++n) {
        const double st = segments_[index(n)].start;
        if (st > s && st < next) next = st;
      }
      const Segment& g = segments_[j];
      RotorThrusts mean;
      const RotorThrusts at_s =
          rotor_step(observer_rotors_, g.observed, g.command, std::max(s - g.start, 0.0));
      rotor_step(observer_rotors_, at_s, g.command, next - s, &mean);
      sum += (next - s) * mean;
      s = next;
    }
    return rotors_.wrench(sum / (b - a)).head<3>();
  }

  /// (P2) per rotor: c = f + tau f' with tau by the direction the command takes from the
  /// modelled thrust `now`; where neither direction is consistent, the command holds `now`.
  RotorThrusts lead_command(const RotorThrusts& f, const RotorThrusts& rate,
                            const RotorThrusts& now) const noexcept {
    const RotorOptions& o = rotors_.options();
    RotorThrusts c;
    for (int i = 0; i < 4; ++i) {
      const double up = f[i] + options_.lead_gain * o.lag_up * rate[i];
      const double down = f[i] + options_.lead_gain * o.lag_down * rate[i];
      c[i] = up > now[i] ? up : (down <= now[i] ? down : now[i]);
    }
    return c;
  }

  int index(int n) const noexcept { return (head_ + n) % kCompensationHistory; }
  int last_index() const noexcept { return index(count_ - 1); }

  /// The segment acting at s: the last one that starts at or before s (the first if none).
  int segment_at(double s) const noexcept {
    int j = index(0);
    for (int n = 1; n < count_; ++n) {
      const int k = index(n);
      if (segments_[k].start <= s) j = k;
    }
    return j;
  }

  /// Appends the command acting from ta; drops segments no prediction or observer interval
  /// reaches (they end before the last measurement's time).
  void push_command(double ta, const RotorThrusts& command) noexcept {
    const RotorThrusts thrust = thrust_at(ta);
    const Segment& last = segments_[last_index()];
    const RotorThrusts observed =
        rotor_step(observer_rotors_, last.observed, last.command, std::max(ta - last.start, 0.0));
    while (count_ >= 2 && segments_[index(1)].start <= last_tm_) {
      head_ = (head_ + 1) % kCompensationHistory;
      --count_;
    }
    if (count_ == kCompensationHistory) {  // delays beyond the ring: keep the newest
      head_ = (head_ + 1) % kCompensationHistory;
      --count_;
    }
    segments_[index(count_)] = {ta, command, thrust, observed};
    ++count_;
  }

  FlatnessController law_;
  DisturbanceObserver observer_;
  CompensationOptions options_;
  RotorAllocation rotors_;
  RotorOptions observer_rotors_;  ///< the rotors as the observer's input model sees them
  ObserverDiscretization discretization_;
  ObserverState z_ = ObserverState::Zero();
  State last_measured_ = State::Zero();
  double last_t_ = 0.0, last_tm_ = 0.0, start_tm_ = 0.0;
  bool started_ = false;
  std::array<Segment, kCompensationHistory> segments_{};
  int head_ = 0, count_ = 0;
};

/// A CompensatedController bound to a reference trajectory (as ObserverTracker binds an
/// ObserverController): step(t, measured) reads the reference's jet wherever the law needs it
/// (at t + input_delay, and h later for the lead).
template <class Reference = FlatTrajectory>
class CompensatedTracker {
 public:
  CompensatedTracker(Reference reference, FlatnessController law, DisturbanceObserver observer,
                     const CompensationOptions& options)
      : tracker_(std::move(reference), law),
        controller_(std::move(law), std::move(observer), options) {}

  const Reference& reference() const { return tracker_.reference(); }
  const TrajectoryTracker<Reference>& tracker() const { return tracker_; }
  const CompensatedController& controller() const { return controller_; }
  void reset() noexcept { controller_.reset(); }

  /// One control tick at t [s] with the (delayed) measurement. Allocates nothing.
  ControlOutput step(double t, const State& measured) noexcept {
    return controller_.step(t, measured, [this](double s) { return tracker_.reference_jet(s); });
  }

  /// The same with a held jet before `until` (a hover before the mission).
  ControlOutput step(double t, const State& measured, double until,
                     const ReferenceJet& held) noexcept {
    return controller_.step(t, measured,
                            [&](double s) { return s < until ? held : tracker_.reference_jet(s); });
  }

 private:
  TrajectoryTracker<Reference> tracker_;
  CompensatedController controller_;
};

}  // namespace flatquad

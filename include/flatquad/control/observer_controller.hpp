// ObserverController: fb_dob or ff_dob with the disturbance observer's state, the stateful step
// an autopilot calls at every control tick with its own reference jet,
//
//   controller.reset(t0, measured);                   // observer consistent with the measurement
//   u = controller.step(t, measured, reference_jet).u; // every tick: observer update, then the law
//
// Between two steps the observer is propagated exactly for the elapsed time under the input the
// last step returned (zero-order hold), then corrected with the new measurement ((O3)-(O4) of
// extended_state_observer.hpp); the law runs on the corrected estimate. The period may vary from
// tick to tick: the matrices are recomputed (without allocating) when it changes. If the
// actuators applied something else (saturation, a safety override), say so with
// set_applied_input() before the next step, so the observer does not take it for a disturbance.
// ObserverTracker (observer_tracker.hpp) binds one to a reference trajectory.
//
// For simulation in continuous time the observer state is integrated with the plant instead:
// law() evaluates the controller at an explicit state, DisturbanceObserver::rate() gives its
// derivative (simulation/closed_loop.hpp does this).
#pragma once

#include <cmath>
#include <string>
#include <utility>

#include "flatquad/control/control_status.hpp"
#include "flatquad/control/disturbance_observer.hpp"
#include "flatquad/control/feedback_law.hpp"
#include "flatquad/control/flatness_controllers.hpp"
#include "flatquad/core/error.hpp"
#include "flatquad/core/state.hpp"

namespace flatquad {

class ObserverController {
 public:
  /// Throws Error unless the controller is an observer kind (fb_dob, ff_dob).
  ObserverController(FlatnessController controller, DisturbanceObserver observer)
      : controller_(std::move(controller)), observer_(std::move(observer)) {
    require(controller_.observer(),
            std::string("ObserverController: expected the controller fb_dob or ff_dob, got ") +
                to_string(controller_.kind()));
  }

  const FlatnessController& controller() const { return controller_; }
  const DisturbanceObserver& observer() const { return observer_; }

  /// The law with the observer at state z (continuous-time use). Allocates nothing.
  ControlOutput law(const ReferenceJet& Fd, const State& measured,
                    const ObserverState& z) const noexcept {
    return controller_(Fd, measured, observer_.estimate(z));
  }

  /// Starts the observer at time t consistent with the measurement (no innovation) and with the
  /// given disturbance estimate (zero by default; a previous flight's or hover's estimate warms
  /// it up). step() does this by itself on its first call.
  void reset(double t, const State& measured,
             const DisturbanceEstimate& initial = DisturbanceEstimate{}) noexcept {
    predicted_ = observer_.consistent_state(measured, initial);
    corrected_ = predicted_;
    last_measured_ = measured;
    last_t_ = t;
    start_t_ = t;
    started_ = true;
    has_input_ = false;
  }

  /// One control tick: propagate the observer from the last tick under the input applied since,
  /// correct it with `measured`, run the law on the reference jet Fd. Allocates nothing, throws
  /// nothing. A time that goes backwards or is not finite, or a non-finite measurement, gives
  /// kNonFinite and leaves the observer as it was.
  ControlOutput step(double t, const State& measured, const ReferenceJet& Fd) noexcept {
    if (!std::isfinite(t) || !measured.allFinite() || (started_ && !(t >= last_t_))) {
      ControlOutput out;
      out.status = ControlStatus::kNonFinite;
      return out;
    }
    if (!started_) reset(t, measured);
    if (t > last_t_ && has_input_) {
      const double dt = t - last_t_;
      if (!(std::abs(dt - discretization_.period()) <= 1e-12 * dt)) {
        discretization_ = observer_.discretize(dt);
      }
      if (!discretization_.valid()) {
        ControlOutput out;
        out.status = ControlStatus::kNonFinite;
        return out;
      }
      // The phase at the interval's start decides the model of the prediction.
      predicted_ = observer_.predict(corrected_, last_measured_, applied_, discretization_,
                                     observer_.full_after(last_t_ - start_t_));
    }
    // The first tick after a reset has a zero innovation, whatever the gains.
    corrected_ = discretization_.valid() ? observer_.correct(predicted_, measured, discretization_,
                                                             observer_.full_after(t - start_t_))
                                         : predicted_;
    last_t_ = t;
    last_measured_ = measured;
    const ControlOutput out = law(Fd, measured, corrected_);
    // A failed step returns zero inputs; the actuators then hold what they had, so the observer
    // keeps the last valid input unless told otherwise.
    if (out.status == ControlStatus::kOk) {
      applied_ = out.u;
      has_input_ = true;
    }
    return out;
  }

  /// The input the actuators really applied since the last step (for the next prediction).
  void set_applied_input(const Input& u) noexcept {
    applied_ = u;
    has_input_ = true;
  }

  /// The observer state after the last correction, and the estimates in it.
  const ObserverState& state() const noexcept { return corrected_; }
  DisturbanceEstimate estimate() const noexcept { return observer_.estimate(corrected_); }
  /// When the observer was last reset [s].
  double start_time() const noexcept { return start_t_; }

 private:
  FlatnessController controller_;
  DisturbanceObserver observer_;
  ObserverDiscretization discretization_;
  ObserverState predicted_ = ObserverState::Zero();
  ObserverState corrected_ = ObserverState::Zero();
  State last_measured_ = State::Zero();
  Input applied_ = Input::Zero();
  double last_t_ = 0.0;
  double start_t_ = 0.0;
  bool started_ = false;
  bool has_input_ = false;
};

}  // namespace flatquad

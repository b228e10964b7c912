// ObserverTracker: an ObserverController (fb_dob or ff_dob with its disturbance observer) bound to
// a reference trajectory, the object an autopilot calls at every control tick:
//
//   tracker.reset(t0, measured);          // observer consistent with the first measurement
//   u = tracker.step(t, measured).u;      // every tick: observer update, then the law
//
// See observer_controller.hpp for what a step does; the reference jet comes from the trajectory
// (derivatives 0..4, as TrajectoryTracker reads them).
#pragma once

#include <utility>

#include "flatquad/control/observer_controller.hpp"
#include "flatquad/control/trajectory_tracker.hpp"

namespace flatquad {

template <class Reference = FlatTrajectory>
class ObserverTracker {
 public:
  /// Throws Error unless the controller is an observer kind (fb_dob, ff_dob).
  ObserverTracker(Reference reference, FlatnessController controller, DisturbanceObserver observer)
      : tracker_(std::move(reference), controller),
        observer_controller_(std::move(controller), std::move(observer)) {}

  const Reference& reference() const { return tracker_.reference(); }
  const FlatnessController& controller() const { return tracker_.controller(); }
  const DisturbanceObserver& observer() const { return observer_controller_.observer(); }
  const ObserverController& observer_controller() const { return observer_controller_; }
  /// The reference and the law without the observer (the loop reads the reference through it).
  const TrajectoryTracker<Reference>& tracker() const { return tracker_; }

  /// The law at time t with the observer at state z (continuous-time use). Allocates nothing.
  ControlOutput law(double t, const State& measured, const ObserverState& z) const noexcept {
    return observer_controller_.law(tracker_.reference_jet(t), measured, z);
  }

  void reset(double t, const State& measured,
             const DisturbanceEstimate& initial = DisturbanceEstimate{}) noexcept {
    observer_controller_.reset(t, measured, initial);
  }

  /// One control tick at time t [s]. Allocates nothing, throws nothing.
  ControlOutput step(double t, const State& measured) noexcept {
    return observer_controller_.step(t, measured, tracker_.reference_jet(t));
  }

  /// The same with another reference jet for this tick (a hold, a splice).
  ControlOutput step(double t, const State& measured, const ReferenceJet& Fd) noexcept {
    return observer_controller_.step(t, measured, Fd);
  }

  void set_applied_input(const Input& u) noexcept { observer_controller_.set_applied_input(u); }
  const ObserverState& state() const noexcept { return observer_controller_.state(); }
  DisturbanceEstimate estimate() const noexcept { return observer_controller_.estimate(); }

 private:
  TrajectoryTracker<Reference> tracker_;
  ObserverController observer_controller_;
};

}  // namespace flatquad

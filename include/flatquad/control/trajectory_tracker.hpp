// TrajectoryTracker: a controller bound to a reference trajectory, the object an autopilot calls
// at every control tick: u = tracker(t, measured_state).
//
// The reference is any type with
//   double t0() const;  double tf() const;
//   template <int K> FlatJetN<K> jet(double t) const;   // column k = k-th derivative
// such as FlatTrajectory (the planner's output; held at its end value outside [t0, tf]).
#pragma once

#include <utility>

#include "flatquad/control/control_status.hpp"
#include "flatquad/control/flatness_controllers.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/planning/flat_trajectory.hpp"

namespace flatquad {

template <class Reference = FlatTrajectory>
class TrajectoryTracker {
 public:
  TrajectoryTracker(Reference reference, FlatnessController controller)
      : reference_(std::move(reference)), controller_(std::move(controller)) {}

  const Reference& reference() const { return reference_; }
  const FlatnessController& controller() const { return controller_; }

  /// Reference jet at t with the derivatives the controller reads (higher ones zero).
  ReferenceJet reference_jet(double t) const noexcept {
    if (controller_.reference_order() > 4) return reference_.template jet<6>(t);
    ReferenceJet Fd;
    Fd.leftCols<5>() = reference_.template jet<4>(t);
    Fd.rightCols<2>().setZero();
    return Fd;
  }

  /// One step at time t [s] from the measured state. Allocates nothing, throws nothing.
  ControlOutput operator()(double t, const State& measured) const noexcept {
    return controller_(reference_jet(t), measured);
  }

 private:
  Reference reference_;
  FlatnessController controller_;
};

}  // namespace flatquad

// TrajectoryTracker: a controller bound to a reference trajectory, the object an autopilot calls
// at every control tick: u = tracker(t, measured_state).
//
// The reference is any type with
//   double t0() const;  double tf() const;
//   template <int K> FlatJetN<K> jet(double t) const;   // column k = k-th derivative
// such as FlatTrajectory (the planner's output; held at its end value outside [t0, tf]).
#pragma once

#include <algorithm>
#include <array>
#include <type_traits>
#include <utility>

#include "flatquad/control/control_status.hpp"
#include "flatquad/control/flatness_controllers.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/spline/bspline.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"

namespace flatquad {

/// The jet of a FlatTrajectory, derivatives 0..max_derivative (<= 6, the rest zero). A thin
/// wrapper over FlatTrajectory::jet (one basis evaluation for the three axes), so it equals
/// FlatTrajectory::jet bit for bit.
inline ReferenceJet flat_trajectory_jet(const FlatTrajectory& trajectory, double t,
                                        int max_derivative) noexcept {
  ReferenceJet J;
  const int m = std::clamp(max_derivative, 0, 6);
  trajectory.jet(t, m, J.data(), 3);
  for (int k = m + 1; k <= 6; ++k) J.col(k).setZero();
  return J;
}

template <class Reference = FlatTrajectory>
class TrajectoryTracker {
 public:
  TrajectoryTracker(Reference reference, FlatnessController controller)
      : reference_(std::move(reference)), controller_(std::move(controller)) {}

  const Reference& reference() const { return reference_; }
  const FlatnessController& controller() const { return controller_; }

  /// Reference jet at t with the derivatives the controller reads (higher ones zero).
  ReferenceJet reference_jet(double t) const noexcept {
    if constexpr (std::is_same_v<Reference, FlatTrajectory>) {
      return flat_trajectory_jet(reference_, t, controller_.reference_order());
    }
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

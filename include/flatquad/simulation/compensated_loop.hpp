// The closed loop of a CompensatedTracker (control/compensated_controller.hpp): the laws that model
// the rotors and the delays, run as an autopilot runs them, sampled at the control rate. The law
// receives what the plant's sampled loop gives every law (the paper's 10-state taken
// measurement_delay before the tick, plus the noise) and nothing more; its actuator model and its
// prediction are its own.
//
// Needs the flatquad::cvode target.
#pragma once

#include <limits>
#include <string>

#include "flatquad/control/compensated_controller.hpp"
#include "flatquad/core/error.hpp"
#include "flatquad/simulation/closed_loop.hpp"

namespace flatquad {

namespace detail {

/// The Loop (closed_loop.hpp) of a CompensatedTracker: sampled only, no ODE states of its own.
template <class Reference>
class CompensatedLoop {
 public:
  explicit CompensatedLoop(const CompensatedTracker<Reference>& tracker) : tracker_(tracker) {}
  const TrajectoryTracker<Reference>& tracker() const { return tracker_.tracker(); }
  int ode_states(bool /*sampled*/) const { return 0; }
  void hold(double until, const ReferenceJet& held) {
    hold_until_ = until;
    held_ = held;
  }
  void start(double /*t0*/, const State& /*measured*/, double* /*z*/) { tracker_.reset(); }
  /// Never called: simulate_closed_loop refuses the continuous mode for these laws.
  ControlOutput continuous(double, const State&, const double*, double*) const noexcept {
    ControlOutput out;
    out.status = ControlStatus::kNonFinite;
    return out;
  }
  ControlOutput sampled(double t, const State& measured) noexcept {
    return tracker_.step(t, measured, hold_until_, held_);
  }
  double switch_time() const { return -std::numeric_limits<double>::infinity(); }

 private:
  CompensatedTracker<Reference> tracker_;  // a copy: the run owns its law's state
  double hold_until_ = -std::numeric_limits<double>::infinity();
  ReferenceJet held_ = ReferenceJet::Zero();
};

}  // namespace detail

/// Runs the closed loop of a law that models the vehicle (CompensatedTracker). The loop must be
/// sampled (SimulationOptions::control_rate > 0): a law with a model of delays and lagging rotors
/// is a discrete-time law. Throws Error otherwise, or for invalid options; every failure during
/// the run is reported in the result.
template <class Reference>
SimulationResult simulate_closed_loop(const CompensatedTracker<Reference>& tracker,
                                      const PlantOptions& plant, const SimulationOptions& sim) {
  require(sim.control_rate > 0.0,
          "track.compensation: needs a sampled loop (integrator.control_rate a rate in Hz, not "
          "continuous): the law models delays and rotors tick by tick");
  detail::CompensatedLoop<Reference> loop(tracker);
  return detail::run_closed_loop(loop, plant, sim);
}

}  // namespace flatquad

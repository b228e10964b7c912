// A small fixed-step closed loop for the control tests, independent of simulation/: the paper's
// plant (63)-(67) (RK4 at 0.1 ms) behind rotors with first-order lag (model/actuator.hpp, clamped
// to their limits) and a measurement delay (the state interpolated linearly between its 0.1 ms
// samples), driven at a fixed control rate by any step function (t, measured) -> ControlOutput.
#pragma once

#include <cmath>
#include <deque>
#include <functional>
#include <utility>

#include <Eigen/Core>

#include "flatquad/control/control_status.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/model/actuator.hpp"
#include "flatquad/model/quadrotor_model.hpp"

namespace flatquad::testing {

struct SampledVehicle {
  VehicleParameters vehicle;
  RotorOptions rotors;                             ///< the true rotors (lag, limits, layout)
  double measurement_delay = 0.0;                  ///< the true delay [s]
  double arm_length_error = 0.0;                   ///< Delta_l / l
  std::function<Disturbance(double)> disturbance;  ///< empty: none
  double control_rate = 500.0;                     ///< [Hz]
  double substep = 1e-4;                           ///< plant RK4 step [s]
};

struct SampledRun {
  bool ok = true;
  double failure_time = 0.0;
  std::vector<double> t;             ///< tick times [s]
  std::vector<State> state;          ///< true state at each tick
  std::vector<Input> command;        ///< what the law returned at each tick
  std::vector<RotorThrusts> thrust;  ///< the true rotor thrusts at each tick
};

/// Runs the loop from X0 over [0, duration]; `step(t, measured)` is called at every tick.
template <class Step>
SampledRun run_sampled_vehicle(const SampledVehicle& v, const State& X0, double duration,
                               Step&& step) {
  SampledRun run;
  const RotorAllocation rotors(v.rotors);
  const double dt = 1.0 / v.control_rate;
  const int substeps = static_cast<int>(std::lround(dt / v.substep));
  const double h = dt / substeps;
  const double delta_l = v.arm_length_error * v.vehicle.arm_length;
  State X = X0;
  RotorThrusts f = RotorThrusts::Zero();
  bool started = false;
  std::deque<std::pair<double, State>> history{{0.0, X0}};
  auto measured_at = [&](double s) {
    if (s <= history.front().first) return history.front().second;
    for (std::size_t i = history.size(); i-- > 1;) {
      if (history[i - 1].first <= s) {
        const double a = (s - history[i - 1].first) / (history[i].first - history[i - 1].first);
        return State(history[i - 1].second + a * (history[i].second - history[i - 1].second));
      }
    }
    return history.back().second;
  };
  auto rhs = [&](const State& x, const RotorThrusts& thrust, double t) {
    const Disturbance d = v.disturbance ? v.disturbance(t) : Disturbance::Zero();
    return quadrotor_dynamics(x, rotors.wrench(thrust).head<3>(), v.vehicle, delta_l, d);
  };
  const int ticks = static_cast<int>(std::lround(duration * v.control_rate));
  for (int k = 0; k <= ticks; ++k) {
    const double t = k * dt;
    const ControlOutput o = step(t, measured_at(t - v.measurement_delay));
    if (o.status != ControlStatus::kOk || !X.allFinite() || X.cwiseAbs().maxCoeff() > 1e3) {
      run.ok = false;
      run.failure_time = t;
      return run;
    }
    const RotorThrusts command =
        rotors.clamped(rotors.thrusts(Wrench(o.u[0], o.u[1], o.u[2], 0.0)));
    if (!started) f = command;  // the rotors already turn at the first command
    started = true;
    run.t.push_back(t);
    run.state.push_back(X);
    run.command.push_back(o.u);
    run.thrust.push_back(f);
    for (int s = 0; s < substeps; ++s) {
      const double ts = t + s * h;
      const RotorThrusts f_mid = rotor_step(v.rotors, f, command, 0.5 * h);
      const RotorThrusts f_end = rotor_step(v.rotors, f, command, h);
      const State k1 = rhs(X, f, ts);
      const State k2 = rhs(X + 0.5 * h * k1, f_mid, ts + 0.5 * h);
      const State k3 = rhs(X + 0.5 * h * k2, f_mid, ts + 0.5 * h);
      const State k4 = rhs(X + h * k3, f_end, ts + h);
      X += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      f = f_end;
      history.emplace_back(ts + h, X);
    }
    while (history.size() > 2 && history[1].first < t - v.measurement_delay - 2.0 * dt) {
      history.pop_front();
    }
  }
  return run;
}

}  // namespace flatquad::testing

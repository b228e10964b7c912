// autopilot_loop: a flatness-based tracking controller in a 500 Hz discrete loop, as an
// autopilot runs it.
//
// The controller object is built once (vehicle parameters, gains, robust options, reference
// trajectory); each tick reads the measured state, calls the step (noexcept, no allocation) and
// holds the inputs for 2 ms. The four laws of the paper are stateless: tracker(t, X). fb_dob and
// ff_dob carry a disturbance observer, so their tracker has a state: reset(t0, X) once, then
// step(t, X) at every tick, which propagates the observer over the elapsed time under the input
// it returned last, corrects it with the measurement and runs the law (an autopilot whose
// actuators saturate would also call set_applied_input). The "plant" here is the uncertain model
// (63)-(67) integrated by fixed-step RK4 between ticks, with a 20 % arm-length error, a wind
// force with a steady part, a torque disturbance and measurement noise, so the example needs
// nothing but the header-only library.
//
//   autopilot_loop [controller]     controller: fb, ff, rfb (default), rff, fb_dob, ff_dob
//
// Exit code 0 when the run completes with every step ok and the final position error is below
// 0.1 m.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <random>
#include <vector>

#include <flatquad/control/flatness_controllers.hpp>
#include <flatquad/control/observer_tracker.hpp>
#include <flatquad/control/trajectory_tracker.hpp>
#include <flatquad/flatness/flatness_map.hpp>
#include <flatquad/model/quadrotor_model.hpp>
#include <flatquad/trajectory/flat_trajectory.hpp>

namespace {

using namespace flatquad;

/// A rest-to-rest reference from (0, 0, 1) to (4, 3, 2) m in 6 s: one B-spline interval of order
/// 12 whose first and last five control points coincide (derivatives 1..4 vanish at both ends).
FlatTrajectory make_reference() {
  const KnotVector knots = KnotVector::clamped_uniform(1, 12, 11);
  const double start[3] = {0.0, 0.0, 1.0}, goal[3] = {4.0, 3.0, 2.0};
  const double bend[3] = {1.5, -1.0, 0.5};  // a sideways excursion through the middle points
  std::array<Eigen::VectorXd, 3> cp;
  for (int a = 0; a < 3; ++a) {
    cp[static_cast<std::size_t>(a)].resize(12);
    for (int i = 0; i < 12; ++i) {
      const double s = i < 5 ? 0.0 : (i > 6 ? 1.0 : (i == 5 ? 0.4 : 0.6));
      const double middle = (i == 5 || i == 6) ? bend[a] : 0.0;
      cp[static_cast<std::size_t>(a)][i] = start[a] + s * (goal[a] - start[a]) + middle;
    }
  }
  return FlatTrajectory(knots, cp, 0.0, 6.0);
}

ControllerKind parse_kind(const char* name) {
  ControllerKind kind = ControllerKind::kRobustFeedback;
  controller_kind_from_string(name, &kind);
  return kind;
}

}  // namespace

int main(int argc, char** argv) {
  const ControllerKind kind = parse_kind(argc > 1 ? argv[1] : "rfb");
  const VehicleParameters vehicle;  // the paper's AR-Drone
  ControllerOptions options;        // the paper's Simulation 1 gains
  options.robust.alpha = 0.2;
  options.robust.beta = 1.0;
  options.robust.epsilon = 0.1;

  // Built once, before the loop (this is where anything is allocated or thrown).
  const TrajectoryTracker<> tracker(make_reference(), FlatnessController(kind, vehicle, options));
  // fb_dob, ff_dob: the same law with the disturbance observer (track.observer's defaults).
  const bool observer = has_observer(kind);
  std::optional<ObserverTracker<>> observer_tracker;
  if (observer) {
    observer_tracker.emplace(make_reference(), FlatnessController(kind, vehicle, options),
                             DisturbanceObserver(vehicle, ObserverOptions{}));
  }

  const double rate = 500.0, dt = 1.0 / rate;
  const int substeps = 8;
  const double arm_length_error = 0.2 * vehicle.arm_length;  // the true arm is 20 % longer
  auto disturbance = [](double t) {
    Disturbance d = Disturbance::Zero();
    d[0] = 0.05 * std::sin(1.3 * t);  // N
    d[1] = 0.05;
    d[3] = 0.01;  // N at the arm: a steady pitch torque
    return d;
  };
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);

  State X = FlatnessMap(vehicle)(tracker.reference().jet<4>(0.0)).state;
  X[state_index::kX] += 0.05;  // start 5 cm off
  if (observer) observer_tracker->reset(0.0, X);
  const int ticks = static_cast<int>(std::lround(tracker.reference().tf() * rate));
  std::vector<double> step_ns;
  step_ns.reserve(static_cast<std::size_t>(ticks));
  double max_error = 0.0;
  for (int k = 0; k < ticks; ++k) {
    const double t = k * dt;
    State measured = X;
    for (int i : {state_index::kX, state_index::kY, state_index::kZ})
      measured[i] += 1e-4 * noise(rng);

    const auto begin = std::chrono::steady_clock::now();
    const ControlOutput out =  // the real-time step
        observer ? observer_tracker->step(t, measured) : tracker(t, measured);
    const auto end = std::chrono::steady_clock::now();
    step_ns.push_back(std::chrono::duration<double, std::nano>(end - begin).count());

    if (out.status != ControlStatus::kOk) {
      std::printf("t = %.3f s: controller stopped: %s\n", t, to_string(out.status));
      return 1;
    }
    // zero-order hold of u over [t, t + dt]: RK4 on the uncertain plant (63)-(67)
    const double h = dt / substeps;
    for (int s = 0; s < substeps; ++s) {
      const double ts = t + s * h;
      const auto f = [&](double time, const State& x) {
        return quadrotor_dynamics(x, out.u, vehicle, arm_length_error, disturbance(time));
      };
      const State k1 = f(ts, X);
      const State k2 = f(ts + h / 2, X + h / 2 * k1);
      const State k3 = f(ts + h / 2, X + h / 2 * k2);
      const State k4 = f(ts + h, X + h * k3);
      X += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    const auto Fd = tracker.reference().jet<0>(t + dt);
    const Eigen::Vector3d error(X[state_index::kX] - Fd(0, 0), X[state_index::kY] - Fd(1, 0),
                                X[state_index::kZ] - Fd(2, 0));
    max_error = std::max(max_error, error.norm());
  }
  const auto Ff = tracker.reference().jet<0>(tracker.reference().tf());
  const double final_error = std::sqrt(std::pow(X[state_index::kX] - Ff(0, 0), 2) +
                                       std::pow(X[state_index::kY] - Ff(1, 0), 2) +
                                       std::pow(X[state_index::kZ] - Ff(2, 0), 2));
  std::sort(step_ns.begin(), step_ns.end());
  std::printf("controller %s at %.0f Hz for %.1f s: max |error| = %.4f m, final |error| = %.2e m\n",
              to_string(kind), rate, tracker.reference().tf(), max_error, final_error);
  std::printf("step time (incl. clock overhead): median %.0f ns, max %.0f ns over %d steps\n",
              step_ns[step_ns.size() / 2], step_ns.back(), ticks);
  if (observer) {
    const Eigen::Matrix<double, 5, 1> d =
        observer_tracker->estimate().in_disturbance_units(vehicle);
    std::printf(
        "disturbance estimate at the end: d_x %.4f N, d_y %.4f N, d_z %.4f N, "
        "d_theta %.4f N, d_phi %.4f N\n",
        d[0], d[1], d[2], d[3], d[4]);
  }
  return final_error < 0.1 ? 0 : 1;
}

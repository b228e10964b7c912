// autopilot_loop: a flatness-based tracking controller in a 500 Hz discrete loop, as an
// autopilot runs it.
//
// The controller object is built once (vehicle parameters, gains, robust options, reference
// trajectory); each tick reads the measured state, calls tracker(t, X) (noexcept, no allocation)
// and holds the inputs for 2 ms. The "plant" here is the uncertain model (63)-(67) integrated by
// fixed-step RK4 between ticks, with a 20 % arm-length error, a small wind force and measurement
// noise, so the example needs nothing but the header-only library.
//
//   autopilot_loop [controller]     controller: fb, ff, rfb (default), rff
//
// Exit code 0 when the run completes with every step ok and the final position error is below
// 0.1 m.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include <flatquad/control/flatness_controllers.hpp>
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
  if (std::strcmp(name, "fb") == 0) return ControllerKind::kFeedback;
  if (std::strcmp(name, "ff") == 0) return ControllerKind::kFeedforward;
  if (std::strcmp(name, "rff") == 0) return ControllerKind::kRobustFeedforward;
  return ControllerKind::kRobustFeedback;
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

  const double rate = 500.0, dt = 1.0 / rate;
  const int substeps = 8;
  const double arm_length_error = 0.2 * vehicle.arm_length;  // the true arm is 20 % longer
  auto disturbance = [](double t) {
    Disturbance d = Disturbance::Zero();
    d[0] = 0.05 * std::sin(1.3 * t);  // N
    d[1] = 0.05;
    return d;
  };
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);

  State X = FlatnessMap(vehicle)(tracker.reference().jet<4>(0.0)).state;
  X[state_index::kX] += 0.05;  // start 5 cm off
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
    const ControlOutput out = tracker(t, measured);  // the real-time step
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
  return final_error < 0.1 ? 0 : 1;
}

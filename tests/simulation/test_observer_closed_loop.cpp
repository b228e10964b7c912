// fb_dob and ff_dob in closed loop on the uncertain plant (63)-(67), against independent
// results: FB itself (no disturbance: the observer must change nothing), the analytic steady
// offset FB keeps under a constant force, the disturbances the simulation injects (the estimates
// must converge to them: exactly for a constant, for a ramp with order >= 2, and for a sinusoid to
// the amplitude the observer's frequency response predicts), and the designed error dynamics
// exp(H t) e(0) once the estimate is right (the exact inversion with the estimate). Also the
// sampled loop at 500 Hz, and the autopilot API (reset, step, set_applied_input).
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <functional>

#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include "control_test_support.hpp"
#include "flatquad/control/gains.hpp"
#include "flatquad/control/observer_tracker.hpp"
#include "flatquad/simulation/closed_loop.hpp"

namespace {

using namespace flatquad;
using flatquad::testing::PolynomialReference;
using flatquad::testing::random_reference;
namespace si = state_index;

using Hover = flatquad::testing::HoverReference;

template <class Reference>
ObserverTracker<Reference> observer_tracker(const Reference& reference, ControllerKind kind,
                                            const VehicleParameters& vehicle = {},
                                            const ObserverOptions& observer = {},
                                            const ControllerOptions& options = {}) {
  return ObserverTracker<Reference>(reference, FlatnessController(kind, vehicle, options),
                                    DisturbanceObserver(vehicle, observer));
}

PlantOptions constant_disturbance(const Disturbance& d, double arm_length_error = 0.0) {
  PlantOptions p;
  p.arm_length_error = arm_length_error;
  p.disturbance = [d](double) { return d; };
  return p;
}

TEST(ObserverClosedLoop, WithoutDisturbanceTheObserverChangesNothing) {
  // A consistent start and no disturbance: the innovation stays zero, so fb_dob is FB and ff_dob
  // is FF, even from an initial offset, to the integrator's tolerance.
  const auto reference = random_reference(3);
  PlantOptions plant;
  plant.initial_offset << 0.1, -0.05, -0.08, 0.05, 0.04, -0.02, 0.01, 0.0, -0.015, 0.0;
  SimulationOptions sim;
  sim.integrator.relative_tolerance = 1e-10;
  sim.integrator.absolute_tolerance = 1e-12;
  for (const auto& [plain, observed] :
       {std::pair{ControllerKind::kFeedback, ControllerKind::kFeedbackObserver},
        std::pair{ControllerKind::kFeedforward, ControllerKind::kFeedforwardObserver}}) {
    const TrajectoryTracker<PolynomialReference> base(
        reference, FlatnessController(plain, VehicleParameters{}));
    const SimulationResult a = simulate_closed_loop(base, plant, sim);
    const SimulationResult b =
        simulate_closed_loop(observer_tracker(reference, observed), plant, sim);
    ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
    ASSERT_EQ(a.samples.size(), b.samples.size());
    double gap = 0.0, estimate = 0.0;
    for (std::size_t i = 0; i < a.samples.size(); ++i) {
      gap = std::max(gap, (a.samples[i].state - b.samples[i].state).cwiseAbs().maxCoeff());
      estimate = std::max(estimate, b.samples[i].estimate.cwiseAbs().maxCoeff());
    }
    EXPECT_LT(gap, 1e-7) << to_string(observed);
    EXPECT_LT(estimate, 1e-7) << to_string(observed);
    EXPECT_GT(a.metrics.max_error_3d, 0.05);  // the offset really excites the loop
  }
}

TEST(ObserverClosedLoop, ConstantForceAndTorqueLeaveNoSteadyErrorWhileFbKeepsItsOffset) {
  // The vehicle: 1.2 kg, constant side forces and torque disturbances, a 20 % arm error.
  VehicleParameters vehicle;
  vehicle.mass = 1.2;
  Disturbance d;
  d << 0.3, -0.2, 0.4, 0.05, -0.04;  // N, N, N, N at the arm
  const Hover hover{10.0};
  const PlantOptions plant = constant_disturbance(d, 0.2);
  const TrajectoryTracker<Hover> fb(hover, FeedbackController(vehicle));
  const SimulationResult base = simulate_closed_loop(fb, plant, SimulationOptions{});
  ASSERT_TRUE(base.ok()) << base.message;
  EXPECT_GT(base.samples.back().error.norm(), 0.01);  // FB: a permanent offset
  for (const ControllerKind kind :
       {ControllerKind::kFeedbackObserver, ControllerKind::kFeedforwardObserver}) {
    for (int order = 1; order <= kMaxObserverOrder; ++order) {
      ObserverOptions o;
      o.translational.order = o.rotational.order = order;
      const SimulationResult r = simulate_closed_loop(observer_tracker(hover, kind, vehicle, o),
                                                      plant, SimulationOptions{});
      ASSERT_TRUE(r.ok()) << r.message;
      EXPECT_LT(r.samples.back().error.norm(), 1e-6) << to_string(kind) << " order " << order;
      // the translational estimates are the forces / M
      EXPECT_NEAR(r.samples.back().estimate[0], d[0] / vehicle.mass, 1e-8);
      EXPECT_NEAR(r.samples.back().estimate[2], d[2] / vehicle.mass, 1e-8);
    }
  }
}

TEST(ObserverClosedLoop, FbOffsetUnderAConstantForceIsTheAnalyticOne) {
  // FB's reconstruction misses w = d/M: at rest a_x = -w_x, so e1'' = -w_x and v1 = 0 give
  // e1 = K13 w_x / K11 (likewise y). (A vertical force would also bend x: FB's model-based
  // e3'' = v3 is then wrong at rest, which feeds v3' into x'''; test_closed_loop covers z alone.)
  const VehicleParameters vehicle;
  Disturbance d;
  d << 0.3, -0.2, 0.0, 0.0, 0.0;
  const Hover hover{12.0};
  const FeedbackGains K;
  const TrajectoryTracker<Hover> fb(hover, FeedbackController(vehicle));
  const SimulationResult r = simulate_closed_loop(fb, constant_disturbance(d), SimulationOptions{});
  ASSERT_TRUE(r.ok()) << r.message;
  const Eigen::Vector3d w = d.head<3>() / vehicle.mass;
  EXPECT_NEAR(r.samples.back().error[0], K.x[2] * w[0] / K.x[0], 1e-5);
  EXPECT_NEAR(r.samples.back().error[1], K.y[2] * w[1] / K.y[0], 1e-5);
  EXPECT_NEAR(r.samples.back().error[2], 0.0, 1e-9);
}

TEST(ObserverClosedLoop, AHoverBeforeTheMissionStartsItFromWhereTheDisturbanceLeftTheVehicle) {
  // 12 s of hover in a constant side force: FB starts the mission with its analytic offset
  // K13 w / K11, fb_dob with its observer converged and no error; samples and effort cover the
  // mission only.
  const VehicleParameters vehicle;
  Disturbance d;
  d << 0.3, 0.0, 0.0, 0.0, 0.0;
  const Hover hover{3.0};
  SimulationOptions sim;
  sim.hover_before = 12.0;
  const FeedbackGains K;
  const TrajectoryTracker<Hover> fb(hover, FeedbackController(vehicle));
  const SimulationResult a = simulate_closed_loop(fb, constant_disturbance(d), sim);
  ASSERT_TRUE(a.ok()) << a.message;
  EXPECT_DOUBLE_EQ(a.samples.front().t, 0.0);
  EXPECT_EQ(a.samples.size(), 301u);
  EXPECT_NEAR(a.samples.front().error[0], K.x[2] * d[0] / vehicle.mass / K.x[0], 1e-6);
  // the effort is the mission's: hovering with the tilted thrust for 3 s, u1 = M sqrt(g^2 + w^2)
  const double u1 = vehicle.mass * std::hypot(vehicle.gravity, d[0] / vehicle.mass);
  EXPECT_NEAR(a.metrics.control_effort[0], u1 * u1 * 3.0, 1e-4 * u1 * u1 * 3.0);
  for (const bool sampled : {false, true}) {
    sim.control_rate = sampled ? 500.0 : 0.0;
    const SimulationResult b =
        simulate_closed_loop(observer_tracker(hover, ControllerKind::kFeedbackObserver, vehicle),
                             constant_disturbance(d), sim);
    ASSERT_TRUE(b.ok()) << b.message;
    EXPECT_LT(b.metrics.max_error_3d, 1e-6) << (sampled ? "sampled" : "continuous");
    EXPECT_NEAR(b.samples.front().estimate[0], d[0] / vehicle.mass, 1e-8);
  }
}

/// Amplitude of the steady estimation error w - what of the observer `o` for a sinusoid of
/// amplitude 1 at angular frequency omega: the error ODE e' = (A - L C) e + e_m w^(m) in the
/// frequency domain, |[(j omega I - (A - L C))^-1 e_m]_1| omega^m.
double sinusoid_error_gain(const ExtendedStateObserver& o, double omega) {
  const int n = o.dimension();
  Eigen::MatrixXcd M = Eigen::MatrixXcd::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) M(i, i + 1) = 1.0;
  for (int i = 0; i < n; ++i) M(i, 0) -= o.gains()[i];
  Eigen::VectorXcd e_last = Eigen::VectorXcd::Zero(n);
  e_last[n - 1] = 1.0;
  const std::complex<double> jw(0.0, omega);
  const Eigen::VectorXcd x = (jw * Eigen::MatrixXcd::Identity(n, n) - M).fullPivLu().solve(e_last);
  return std::abs(x[1]) * std::pow(omega, o.order());
}

TEST(ObserverClosedLoop, EstimatesConvergeToTheInjectedDisturbances) {
  const VehicleParameters vehicle;
  const Hover hover{8.0};
  auto run = [&](int order, const std::function<Disturbance(double)>& d) {
    ObserverOptions o;
    o.translational.order = o.rotational.order = order;
    PlantOptions plant;
    plant.disturbance = d;
    SimulationOptions sim;
    sim.integrator.relative_tolerance = 1e-10;
    sim.integrator.absolute_tolerance = 1e-12;
    const SimulationResult r = simulate_closed_loop(
        observer_tracker(hover, ControllerKind::kFeedbackObserver, vehicle, o), plant, sim);
    EXPECT_TRUE(r.ok()) << r.message;
    return r;
  };
  // the truth in the estimate's units: d/M and (l/I) d
  auto truth = [&](const Disturbance& d) {
    Eigen::Matrix<double, 5, 1> w;
    w << d.head<3>() / vehicle.mass, vehicle.arm_length / vehicle.inertia_y * d[3],
        vehicle.arm_length / vehicle.inertia_x * d[4];
    return w;
  };
  auto worst_after = [&](const SimulationResult& r, double t_from,
                         const std::function<Disturbance(double)>& d) {
    double worst = 0.0;
    for (const TrackingSample& s : r.samples) {
      if (s.t >= t_from)
        worst = std::max(worst, (s.estimate - truth(d(s.t))).cwiseAbs().maxCoeff());
    }
    return worst;
  };
  Disturbance c;
  c << 0.2, -0.1, 0.3, 0.02, -0.03;
  const auto constant = [c](double) { return c; };
  const auto ramp = [c](double t) { return Disturbance(c * (1.0 + 0.2 * t)); };
  for (int order = 1; order <= 3; ++order) {
    EXPECT_LT(worst_after(run(order, constant), 3.0, constant), 1e-7)
        << "constant, order " << order;
  }
  for (int order = 2; order <= 3; ++order) {
    EXPECT_LT(worst_after(run(order, ramp), 3.0, ramp), 1e-6) << "ramp, order " << order;
  }
  // order 1 lags a ramp by a constant: w - what -> w' L_0 / L_1 (the error ODE's steady state)
  {
    const SimulationResult r = run(1, ramp);
    const ObserverOptions o1 = [] {
      ObserverOptions o;
      o.translational.order = o.rotational.order = 1;
      return o;
    }();
    const ExtendedStateObserver obs(o1.translational);
    const double lag = truth(c * 0.2)[0] * obs.gains()[0] / obs.gains()[1];
    EXPECT_NEAR(truth(ramp(r.samples.back().t))[0] - r.samples.back().estimate[0], lag,
                1e-6 * (1.0 + std::abs(lag)));
  }
  // a sinusoid at 2 rad/s with order 3: the steady error amplitude the frequency response says
  const double omega = 2.0;
  const auto wave = [c, omega](double t) {
    return Disturbance(c * (1.0 + 0.5 * std::cos(omega * t)));
  };
  {
    const SimulationResult r = run(3, wave);
    const ObserverOptions o;
    const ExtendedStateObserver obs(ObserverChannelOptions{3, o.translational.bandwidth});
    const double expected = 0.5 * truth(c)[0] * sinusoid_error_gain(obs, omega);
    double amplitude = 0.0;
    for (const TrackingSample& s : r.samples) {
      if (s.t >= 5.0)
        amplitude = std::max(amplitude, std::abs(truth(wave(s.t))[0] - s.estimate[0]));
    }
    EXPECT_NEAR(amplitude, expected, 0.05 * expected + 1e-9);
    EXPECT_GT(expected, 1e-8);
  }
}

TEST(ObserverClosedLoop, WithTheRightEstimateTheErrorFollowsTheDesignedDynamics) {
  // Constant forces, the observer started at the true estimate, the vehicle level at rest: the
  // acceleration error e'' = w at t = 0 is real (the attitude cannot jump), and from there each
  // horizontal error must follow exp(H t) e(0) of the designed gains exactly; z stays exact.
  const VehicleParameters vehicle;
  Disturbance d;
  d << 0.3, -0.2, 0.4, 0.0, 0.0;
  const Hover hover{5.0};
  DisturbanceEstimate right;
  right.translational.col(0) = d.head<3>() / vehicle.mass;
  SimulationOptions sim;
  sim.integrator.relative_tolerance = 1e-10;
  sim.integrator.absolute_tolerance = 1e-12;
  const FeedbackGains K;
  const Eigen::Matrix4d Hx = companion_matrix(K.x);
  for (const ControllerKind kind :
       {ControllerKind::kFeedbackObserver, ControllerKind::kFeedforwardObserver}) {
    const SimulationResult r = simulate_closed_loop(observer_tracker(hover, kind, vehicle),
                                                    constant_disturbance(d), sim, right);
    ASSERT_TRUE(r.ok()) << r.message;
    double worst = 0.0;
    for (const TrackingSample& s : r.samples) {
      for (int axis = 0; axis < 2; ++axis) {
        const Eigen::Vector4d e0(0.0, 0.0, right.translational(axis, 0), 0.0);
        const double analytic = ((Hx * s.t).exp() * e0)[0];
        worst = std::max(worst, std::abs(s.error[axis] - analytic));
      }
      worst = std::max(worst, std::abs(s.error[2]));
    }
    // FB realizes the linear error model exactly; FF only on the reference (here the vehicle's
    // attitude is off it during the transient), so it is close but not exact
    EXPECT_LT(worst, kind == ControllerKind::kFeedbackObserver ? 1e-6 : 2e-2) << to_string(kind);
  }
}

TEST(ObserverClosedLoop, StartupPhaseKeepsTheUnknownInitialForceToTheDesignedResponse) {
  // Simulation 1's start: level and at rest while d = cos(2t) + 1 N acts on x, y, z. The best an
  // exact law can do is the designed response to the real initial acceleration error w(0):
  // exp(H t) (0, 0, w(0), 0) per horizontal axis. With the start-up phase fb_dob stays within
  // 25 % of that; started as a full order-3 observer from zero, the derivative states' phantom
  // transient reaches the attitude and the error is several times larger.
  const VehicleParameters vehicle;
  const FlatTrajectory reference = flatquad::testing::rest_to_rest_trajectory(
      Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(5, 11, 0), 5.0);
  PlantOptions plant = flatquad::testing::simulation_one_plant();
  const FeedbackGains K;
  const Eigen::Matrix4d Hx = companion_matrix(K.x);
  double bound = 0.0;  // the designed response's 3-D peak (x and y alike)
  for (int k = 0; k <= 5000; ++k) {
    const Eigen::Vector4d e0(0.0, 0.0, 2.0 / vehicle.mass, 0.0);
    bound = std::max(bound, std::sqrt(2.0) * std::abs(((Hx * (k * 1e-3)).exp() * e0)[0]));
  }
  auto peak = [&](double startup) {
    ObserverOptions o;
    o.startup = startup;
    const SimulationResult r = simulate_closed_loop(
        observer_tracker(reference, ControllerKind::kFeedbackObserver, vehicle, o), plant,
        SimulationOptions{});
    EXPECT_TRUE(r.ok()) << r.message;
    return r.metrics.max_error_3d;
  };
  const double with = peak(-1.0), without = peak(0.0);
  std::printf("designed response %.3f m, fb_dob with start-up %.3f m, without %.3f m\n", bound,
              with, without);
  EXPECT_LT(with, 1.25 * bound);
  EXPECT_GT(without, 3.0 * bound);
}

TEST(ObserverClosedLoop, SampledAt500HzTheDiscreteObserverRejectsLikeTheContinuousOne) {
  // The case: 1.2 kg, a constant 0.3 N side force plus a 0.5 N sinusoid, 500 Hz with a
  // zero-order hold. FB keeps a permanent offset; fb_dob's error after the transient is small and
  // within twice the continuous loop's.
  VehicleParameters vehicle;
  vehicle.mass = 1.2;
  PlantOptions plant;
  plant.disturbance = [](double t) {
    Disturbance d = Disturbance::Zero();
    d[1] = 0.3 + 0.5 * std::sin(3.0 * t);
    return d;
  };
  const auto reference = random_reference(5, 8.0, 0.5);
  SimulationOptions sampled;
  sampled.control_rate = 500.0;
  auto late_rms = [](const SimulationResult& r) {
    double s = 0.0;
    int n = 0;
    for (const TrackingSample& x : r.samples) {
      if (x.t >= 3.0) s += x.error.squaredNorm(), ++n;
    }
    return std::sqrt(s / n);
  };
  const TrajectoryTracker<PolynomialReference> fb(reference, FeedbackController(vehicle));
  const SimulationResult base = simulate_closed_loop(fb, plant, sampled);
  ASSERT_TRUE(base.ok()) << base.message;
  const auto tracker = observer_tracker(reference, ControllerKind::kFeedbackObserver, vehicle);
  const SimulationResult discrete = simulate_closed_loop(tracker, plant, sampled);
  const SimulationResult continuous = simulate_closed_loop(tracker, plant, SimulationOptions{});
  ASSERT_TRUE(discrete.ok() && continuous.ok()) << discrete.message << continuous.message;
  std::printf("late RMS: FB %.3g m, fb_dob sampled %.3g m, continuous %.3g m\n", late_rms(base),
              late_rms(discrete), late_rms(continuous));
  EXPECT_GT(late_rms(base), 0.03);
  EXPECT_LT(late_rms(discrete), late_rms(base) / 20.0);
  EXPECT_LT(late_rms(discrete), 2.0 * late_rms(continuous) + 1e-6);
}

TEST(ObserverClosedLoop, AutopilotApiCorrectsPredictsAndTakesTheAppliedInput) {
  // The observer alone, stepped as an autopilot would: the plant integrated here between ticks
  // under the held input (exactly, by small RK4 steps), a constant force; the thrust the
  // actuators apply is 10 % below the command. Told the applied input, the observer estimates the
  // true force; not told, it takes the missing thrust for a disturbance.
  const VehicleParameters vehicle;
  Disturbance d;
  d << 0.25, 0.0, 0.0, 0.0, 0.0;
  const Hover hover{6.0};
  auto fly = [&](bool tell) {
    auto tracker = observer_tracker(hover, ControllerKind::kFeedbackObserver, vehicle);
    const FlatnessMap map(vehicle);
    State X = map(hover.jet<4>(0.0)).state;
    tracker.reset(0.0, X);
    const double T = 0.002;
    for (int k = 0; k <= 2500; ++k) {
      const double t = k * T;
      const ControlOutput o = tracker.step(t, X);
      EXPECT_EQ(o.status, ControlStatus::kOk);
      Input applied = o.u;
      applied[0] *= 0.9;
      if (tell) tracker.set_applied_input(applied);
      for (int i = 0; i < 10; ++i) {
        const double h = T / 10;
        auto f = [&](const State& s) { return quadrotor_dynamics(s, applied, vehicle, 0.0, d); };
        const State k1 = f(X), k2 = f(X + h / 2 * k1), k3 = f(X + h / 2 * k2), k4 = f(X + h * k3);
        X += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      }
    }
    return tracker.estimate();
  };
  const DisturbanceEstimate told = fly(true), untold = fly(false);
  EXPECT_NEAR(told.translational(0, 0), d[0] / vehicle.mass, 1e-6);
  EXPECT_NEAR(told.translational(2, 0), 0.0, 1e-6);
  // untold: the vertical channel sees the missing 10 % of the thrust as a downward force
  EXPECT_LT(untold.translational(2, 0), -0.5);
  // time going backwards is refused and leaves the state alone
  auto tracker = observer_tracker(hover, ControllerKind::kFeedbackObserver, vehicle);
  const State X0 = FlatnessMap(vehicle)(hover.jet<4>(0.0)).state;
  EXPECT_EQ(tracker.step(1.0, X0).status, ControlStatus::kOk);
  const ObserverState before = tracker.state();
  EXPECT_EQ(tracker.step(0.5, X0).status, ControlStatus::kNonFinite);
  EXPECT_EQ(tracker.state(), before);
}

}  // namespace

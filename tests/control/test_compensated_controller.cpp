// CompensatedController (control/compensated_controller.hpp): the laws with a model of the rotors
// and the delays. What is shown:
//  - with nothing modelled, the plain laws to the bit and the observer laws' ObserverController
//    step to round-off;
//  - the Taylor shift of a jet is exact for polynomials of degree <= 6;
//  - a modelled measurement delay is undone by the prediction (P1): the delayed loop flies the
//    undelayed loop's path, while the same law without the model is a vehicle-speed-times-delay
//    off;
//  - a modelled rotor lag is led (P2): the lagged loop flies close to the loop with ideal rotors,
//    much closer than without the lead, and the observer does not take the lag for a disturbance;
//  - commands stay within the modelled rotor limits (thrust priority), steps allocate nothing,
//    and the thrust floor of the observer laws saturates instead of failing.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "control_test_support.hpp"
#include "flatquad/control/compensated_controller.hpp"
#include "flatquad/control/observer_controller.hpp"
#include "flatquad/control/trajectory_tracker.hpp"
#include "flatquad/flatness/flatness_map.hpp"
#include "sampled_vehicle_loop.hpp"

namespace {

using namespace flatquad;
using flatquad::testing::heap_allocations;
using flatquad::testing::run_sampled_vehicle;
using flatquad::testing::SampledRun;
using flatquad::testing::SampledVehicle;

FeedbackGains gains_at(double p) {
  FeedbackGains K;
  K.x = {p * p * p * p, 4 * p * p * p, 6 * p * p, 4 * p};
  K.y = K.x;
  K.z = {p * p, 2 * p};
  return K;
}

const FlatTrajectory& reference() {
  static const FlatTrajectory r = flatquad::testing::rest_to_rest_trajectory(
      Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(3, 4, 2), 4.0);
  return r;
}

ReferenceJet jet_at(double t) { return flat_trajectory_jet(reference(), t, 6); }

State initial_state() { return FlatnessMap(VehicleParameters{})(reference().jet<4>(0.0)).state; }

/// The largest distance between the positions of two runs over their common ticks [m].
double path_difference(const SampledRun& a, const SampledRun& b) {
  double worst = 0.0;
  for (std::size_t k = 0; k < std::min(a.state.size(), b.state.size()); ++k) {
    const State d = a.state[k] - b.state[k];
    worst = std::max(worst, Eigen::Vector3d(d[0], d[2], d[4]).norm());
  }
  return worst;
}

TEST(CompensatedController, NothingModelledIsThePlainLawToTheBit) {
  const VehicleParameters v;
  for (const ControllerKind kind :
       {ControllerKind::kFeedback, ControllerKind::kFeedforward, ControllerKind::kRobustFeedback,
        ControllerKind::kRobustFeedforward}) {
    const FlatnessController law(kind, v);
    CompensatedController c(law, DisturbanceObserver(v, ObserverOptions{}), CompensationOptions{});
    for (int k = 0; k < 200; ++k) {
      const double t = 0.02 * k;
      State X = FlatnessMap(v)(reference().jet<4>(t)).state;
      X[0] += 0.05 * std::sin(3.0 * t);
      X[7] += 0.1 * std::cos(2.0 * t);
      const ControlOutput a = c.step(t, X, [](double s) { return jet_at(s); });
      const ControlOutput b = law(jet_at(t), X);
      ASSERT_EQ(a.status, b.status);
      for (int i = 0; i < 3; ++i) ASSERT_EQ(a.u[i], b.u[i]) << to_string(kind) << " t " << t;
    }
  }
}

TEST(CompensatedController, NothingModelledIsTheObserverControllerStep) {
  const VehicleParameters v;
  for (const ControllerKind kind :
       {ControllerKind::kFeedbackObserver, ControllerKind::kFeedforwardObserver}) {
    const FlatnessController law(kind, v);
    const DisturbanceObserver observer(v, ObserverOptions{});
    CompensatedController c(law, observer, CompensationOptions{});
    ObserverController plain(law, observer);
    double worst = 0.0;
    for (int k = 0; k < 1000; ++k) {
      const double t = 0.002 * k;
      State X = FlatnessMap(v)(reference().jet<4>(t)).state;
      X[1] += 0.2 * std::sin(5.0 * t);  // a velocity the observer must explain
      X[9] += 0.3 * std::cos(4.0 * t);
      const ControlOutput a = c.step(t, X, [](double s) { return jet_at(s); });
      const ControlOutput b = plain.step(t, X, jet_at(t));
      ASSERT_EQ(a.status, ControlStatus::kOk);
      ASSERT_EQ(b.status, ControlStatus::kOk);
      worst = std::max(worst, (a.u - b.u).cwiseAbs().maxCoeff() / (1.0 + b.u.norm()));
    }
    // The observer's input goes through the rotor allocation and back: round-off only.
    EXPECT_LT(worst, 1e-12) << to_string(kind);
  }
}

TEST(CompensatedController, ShiftedJetIsExactForPolynomialsOfDegreeSix) {
  // F(t) = sum_i c_i t^i, i <= 6, per axis.
  const double c[3][7] = {{1, -2, 0.5, 0.3, -0.1, 0.02, -0.003},
                          {0, 1, -1, 0.2, 0.05, -0.01, 0.001},
                          {2, 0, 0.1, -0.2, 0.03, 0.004, 0.0005}};
  auto jet = [&](double t) {
    ReferenceJet J = ReferenceJet::Zero();
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k <= 6; ++k) {
        double s = 0.0;
        for (int i = k; i <= 6; ++i) {
          double f = 1.0;
          for (int m = 0; m < k; ++m) f *= i - m;
          s += c[a][i] * f * std::pow(t, i - k);
        }
        J(a, k) = s;
      }
    }
    return J;
  };
  for (double dt : {-0.3, 0.01, 0.04, 0.7}) {
    const ReferenceJet shifted = CompensatedController::shift_jet(jet(1.3), dt);
    EXPECT_LT((shifted - jet(1.3 + dt)).cwiseAbs().maxCoeff(), 1e-12) << dt;
  }
}

// (P1): the same law on a vehicle whose state arrives 20 ms late, with and without the model.
TEST(CompensatedController, ModelledDelayIsUndoneByThePrediction) {
  const VehicleParameters v;
  ControllerOptions o;
  o.gains = gains_at(8.0);
  const FlatnessController law(ControllerKind::kFeedback, v, o);
  SampledVehicle ideal;
  SampledVehicle late = ideal;
  late.measurement_delay = 0.02;
  const double T = 4.0;
  const SampledRun reference_run = run_sampled_vehicle(
      ideal, initial_state(), T, [&](double t, const State& X) { return law(jet_at(t), X); });
  const SampledRun plain = run_sampled_vehicle(
      late, initial_state(), T, [&](double t, const State& X) { return law(jet_at(t), X); });
  CompensationOptions co;
  co.measurement_delay = 0.02;
  CompensatedController c(law, DisturbanceObserver(v, ObserverOptions{}), co);
  const SampledRun compensated = run_sampled_vehicle(
      late, initial_state(), T,
      [&](double t, const State& X) { return c.step(t, X, [](double s) { return jet_at(s); }); });
  ASSERT_TRUE(reference_run.ok && plain.ok && compensated.ok);
  const double off_plain = path_difference(plain, reference_run);
  const double off_compensated = path_difference(compensated, reference_run);
  // The vehicle flies at up to 2.5 m/s: 20 ms of delay is centimetres.
  EXPECT_GT(off_plain, 1e-2);
  // The prediction integrates the same model under the same inputs (RK4 at 2 ms; the loop's
  // measurement is interpolated between 0.1 ms samples).
  EXPECT_LT(off_compensated, 1e-5);
}

// (P2): rotors with a 30 ms lag, the law with and without the model of them.
TEST(CompensatedController, ModelledLagIsLedAndTheObserverDoesNotFightIt) {
  const VehicleParameters v;
  ControllerOptions o;
  o.gains = gains_at(8.0);
  for (const ControllerKind kind : {ControllerKind::kFeedback, ControllerKind::kFeedbackObserver}) {
    const FlatnessController law(kind, v, o);
    const DisturbanceObserver observer(v, ObserverOptions{});
    SampledVehicle ideal;
    SampledVehicle lagged = ideal;
    lagged.rotors.lag_up = lagged.rotors.lag_down = 0.03;
    const double T = 4.0;
    CompensatedController plain_ideal(law, observer, CompensationOptions{});
    CompensatedController plain_lagged(law, observer, CompensationOptions{});
    CompensationOptions co;
    co.actuator_model = true;
    co.actuator = lagged.rotors;
    CompensatedController led(law, observer, co);
    auto with = [](CompensatedController& c) {
      return [&c](double t, const State& X) {
        return c.step(t, X, [](double s) { return jet_at(s); });
      };
    };
    const SampledRun a = run_sampled_vehicle(ideal, initial_state(), T, with(plain_ideal));
    const SampledRun b = run_sampled_vehicle(lagged, initial_state(), T, with(plain_lagged));
    const SampledRun c = run_sampled_vehicle(lagged, initial_state(), T, with(led));
    ASSERT_TRUE(a.ok && c.ok) << to_string(kind);
    const double off_led = path_difference(c, a);
    if (b.ok) {
      EXPECT_LT(off_led, 0.1 * path_difference(b, a)) << to_string(kind);
    }
    EXPECT_LT(off_led, 5e-4) << to_string(kind);
    if (kind == ControllerKind::kFeedbackObserver) {
      // No disturbance acts: the estimate of the led law stays near zero (the modelled rotors
      // are what acts), where the plain law's observer reads the lag as one.
      const DisturbanceEstimate w = led.estimate();
      EXPECT_LT(w.translational.col(0).norm(), 0.05);
      EXPECT_LT(w.rotational.norm(), 0.5);
    }
  }
}

TEST(CompensatedController, CommandsStayWithinTheModelledRotorLimits) {
  const VehicleParameters v;
  ControllerOptions o;
  o.gains = gains_at(10.0);
  const FlatnessController law(ControllerKind::kFeedbackObserver, v, o);
  CompensationOptions co;
  co.actuator_model = true;
  co.actuator.lag_up = 0.02;
  co.actuator.lag_down = 0.04;
  co.actuator.thrust_min = 0.2;
  co.actuator.thrust_max = 1.3;  // hover needs 1.23 N per rotor: little room to tilt
  co.measurement_delay = 0.01;
  CompensatedController c(law, DisturbanceObserver(v, ObserverOptions{}), co);
  SampledVehicle vehicle;
  vehicle.rotors = co.actuator;
  vehicle.measurement_delay = 0.01;
  const RotorAllocation rotors(co.actuator);
  int saturated = 0;
  const SampledRun run =
      run_sampled_vehicle(vehicle, initial_state(), 4.0, [&](double t, const State& X) {
        const ControlOutput out = c.step(t, X, [](double s) { return jet_at(s); });
        const RotorThrusts f = rotors.thrusts(Wrench(out.u[0], out.u[1], out.u[2], 0.0));
        EXPECT_TRUE((f.array() >= co.actuator.thrust_min - 1e-9).all() &&
                    (f.array() <= co.actuator.thrust_max + 1e-9).all())
            << f.transpose() << " at " << t;
        if ((f.array() >= co.actuator.thrust_max - 1e-9).any()) ++saturated;
        return out;
      });
  EXPECT_TRUE(run.ok);
  EXPECT_GT(saturated, 0);  // the limits did bind
}

TEST(CompensatedController, StepAllocatesNothing) {
  const VehicleParameters v;
  const FlatnessController law(ControllerKind::kFeedforwardObserver, v);
  CompensationOptions co;
  co.actuator_model = true;
  co.actuator.lag_up = 0.0125;
  co.actuator.lag_down = 0.025;
  co.actuator.thrust_max = 4.0;
  co.measurement_delay = 0.012;
  co.input_delay = 0.005;
  CompensatedController c(law, DisturbanceObserver(v, ObserverOptions{}), co);
  SampledVehicle vehicle;
  vehicle.rotors = co.actuator;
  vehicle.measurement_delay = co.measurement_delay;
  vehicle.arm_length_error = 0.2;
  vehicle.disturbance = [](double t) {
    Disturbance d;
    d << 0.5 * std::sin(t), 0.3, -0.2, 0.01, 0.0;
    return d;
  };
  long allocations = 0;
  int steps = 0;
  const SampledRun run =
      run_sampled_vehicle(vehicle, initial_state(), 4.0, [&](double t, const State& X) {
        const long before = heap_allocations();
        const ControlOutput out = c.step(t, X, [](double s) { return jet_at(s); });
        if (steps++ > 0) allocations += heap_allocations() - before;
        return out;
      });
  EXPECT_TRUE(run.ok);
  EXPECT_GT(steps, 1900);
  EXPECT_EQ(allocations, 0);
}

TEST(CompensatedController, TimeThatDoesNotAdvanceIsRefused) {
  const VehicleParameters v;
  CompensatedController c(FlatnessController(ControllerKind::kFeedback, v),
                          DisturbanceObserver(v, ObserverOptions{}), CompensationOptions{});
  const State X = initial_state();
  EXPECT_EQ(c.step(1.0, X, jet_at(1.0)).status, ControlStatus::kOk);
  EXPECT_EQ(c.step(1.0, X, jet_at(1.0)).status, ControlStatus::kNonFinite);
  EXPECT_EQ(c.step(0.5, X, jet_at(0.5)).status, ControlStatus::kNonFinite);
  State bad = X;
  bad[3] = std::nan("");
  EXPECT_EQ(c.step(2.0, bad, jet_at(2.0)).status, ControlStatus::kNonFinite);
  EXPECT_EQ(c.step(2.0, X, jet_at(2.0)).status, ControlStatus::kOk);
}

TEST(CompensatedController, InvalidOptionsNameTheKey) {
  const VehicleParameters v;
  const FlatnessController law(ControllerKind::kFeedback, v);
  const DisturbanceObserver observer(v, ObserverOptions{});
  CompensationOptions co;
  co.measurement_delay = -0.01;
  try {
    CompensatedController c(law, observer, co);
    FAIL() << "accepted a negative delay";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("track.compensation.measurement_delay"), std::string::npos)
        << e.what();
  }
  co = CompensationOptions{};
  co.actuator_model = true;
  co.actuator.lag_up = std::nan("");
  EXPECT_THROW(CompensatedController(law, observer, co), Error);
}

TEST(ThrustFloor, SaturatesTheVerticalChannelInsteadOfFailing) {
  const VehicleParameters v;
  ControllerOptions o;
  const State X = FlatnessMap(v)(reference().jet<4>(0.0)).state;
  DisturbanceEstimate w;
  w.translational(2, 0) = 12.0;  // an upward push above g: the thrust would have to point down
  const FlatnessController plain(ControllerKind::kFeedbackObserver, v, o);
  EXPECT_EQ(plain(jet_at(0.0), X, w).status, ControlStatus::kThrustNotUpward);
  o.min_thrust_acceleration = 1.0;
  const FlatnessController floored(ControllerKind::kFeedbackObserver, v, o);
  const ControlOutput out = floored(jet_at(0.0), X, w);
  ASSERT_EQ(out.status, ControlStatus::kOk);
  EXPECT_NEAR(out.u[0], v.mass * 1.0, 1e-9);  // level: u1 = M (g + v3 - w_z) at the floor
  // Above the floor nothing changes.
  w.translational(2, 0) = 1.0;
  const ControlOutput a = plain(jet_at(0.0), X, w), b = floored(jet_at(0.0), X, w);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(a.u[i], b.u[i]);
  o.min_thrust_acceleration = 20.0;
  EXPECT_THROW(FlatnessController(ControllerKind::kFeedbackObserver, v, o), Error);
}

}  // namespace

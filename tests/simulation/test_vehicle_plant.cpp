// The plant as vehicles are, in the closed loop (closed_loop.hpp, vehicle_plant.hpp): rotor lag
// against the exact exponential with the up and down constants, saturation, ideal rotors acting
// as ideal inputs; the measurement delay gives the controller the plant state at t_k - delay
// (checked against an independent run), an input delay shifts an open-loop response exactly by
// the delay; the rigid body's yaw loop; the options' validation. A scripted Loop (commands as a
// function of time, the measurements it receives recorded) drives the plant open loop.
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "control_test_support.hpp"
#include "flatquad/control/flatness_controllers.hpp"
#include "flatquad/control/observer_tracker.hpp"
#include "flatquad/control/trajectory_tracker.hpp"
#include "flatquad/simulation/closed_loop.hpp"

namespace {

using namespace flatquad;
using flatquad::testing::PolynomialReference;
using flatquad::testing::random_reference;
using Hover = flatquad::testing::HoverReference;
namespace si = state_index;

/// A Loop (closed_loop.hpp) whose commands are a function of time; it records what it receives.
class ScriptedLoop {
 public:
  ScriptedLoop(const TrajectoryTracker<Hover>& tracker, std::function<Input(double)> command)
      : tracker_(tracker), command_(std::move(command)) {}
  const TrajectoryTracker<Hover>& tracker() const { return tracker_; }
  int ode_states(bool) const { return 0; }
  void hold(double, const ReferenceJet&) {}
  void start(double, const State&, double*) {}
  ControlOutput continuous(double t, const State&, const double*, double*) const noexcept {
    ControlOutput o;
    o.u = command_(t);
    return o;
  }
  ControlOutput sampled(double t, const State& measured) noexcept {
    seen.emplace_back(t, measured);
    return continuous(t, measured, nullptr, nullptr);
  }
  double switch_time() const { return -std::numeric_limits<double>::infinity(); }
  std::vector<std::pair<double, State>> seen;

 private:
  const TrajectoryTracker<Hover>& tracker_;
  std::function<Input(double)> command_;
};

const VehicleParameters kVehicle;
const double kHoverThrust = kVehicle.mass * kVehicle.gravity;

TrajectoryTracker<Hover> hover_tracker() {
  return TrajectoryTracker<Hover>(Hover{}, FeedbackController(kVehicle));
}

SimulationResult run(ScriptedLoop& loop, const PlantOptions& plant, const SimulationOptions& sim) {
  return detail::run_closed_loop(loop, plant, sim);
}

SimulationOptions sampled_options(double control_rate, double output_rate, double duration) {
  SimulationOptions sim;
  sim.control_rate = control_rate;
  sim.output_rate = output_rate;
  sim.duration = duration;
  sim.integrator.relative_tolerance = 1e-10;
  sim.integrator.absolute_tolerance = 1e-12;
  return sim;
}

TEST(VehiclePlant, RotorStepFollowsTheExactExponentialUpAndDown) {
  // u1 steps from hover to 1.4 hover at 0.1 s and back to 0.8 hover at 0.3 s (ticks at 100 Hz):
  // every rotor command is u1 / 4, the thrust c + (f - c) exp(-(t - t_step) / tau).
  const auto tracker = hover_tracker();
  auto u1_of = [](double t) {
    return t < 0.1 - 1e-9 ? kHoverThrust
                          : (t < 0.3 - 1e-9 ? 1.4 * kHoverThrust : 0.8 * kHoverThrust);
  };
  ScriptedLoop loop(tracker, [&](double t) { return Input(u1_of(t), 0.0, 0.0); });
  PlantOptions plant;
  plant.has_actuator = true;
  plant.actuator.lag_up = 0.02;
  plant.actuator.lag_down = 0.05;
  const SimulationResult r = run(loop, plant, sampled_options(100.0, 1000.0, 0.6));
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(r.actuator);
  const double f0 = kHoverThrust / 4, c1 = 1.4 * kHoverThrust / 4, c2 = 0.8 * kHoverThrust / 4;
  const double f_at_03 = c1 + (f0 - c1) * std::exp(-0.2 / 0.02);
  for (const TrackingSample& s : r.samples) {
    double expected = f0;
    if (s.t >= 0.1 - 1e-9 && s.t < 0.3 - 1e-9) {
      expected = c1 + (f0 - c1) * std::exp(-(s.t - 0.1) / 0.02);
    } else if (s.t >= 0.3 - 1e-9) {
      expected = c2 + (f_at_03 - c2) * std::exp(-(s.t - 0.3) / 0.05);
    }
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(s.rotor_thrusts[i], expected, 1e-9) << s.t;
    EXPECT_NEAR(s.input[0], 4 * expected, 4e-9) << s.t;  // the applied thrust
    EXPECT_NEAR(s.command[0], u1_of(s.t), 1e-12) << s.t;
    EXPECT_NEAR(s.input[1], 0.0, 1e-12);
    EXPECT_NEAR(s.input[2], 0.0, 1e-12);
  }
  // the altitude follows the applied thrust: z'' = (4 f - M g) / M, integrated exactly
  const TrackingSample& mid = r.samples[300];  // t = 0.3
  ASSERT_NEAR(mid.t, 0.3, 1e-12);
  const double a = 4 * (c1 - f0) / kVehicle.mass, tau = 0.02, T = 0.2;
  const double z = a * (0.5 * T * T - tau * T + tau * tau * (1.0 - std::exp(-T / tau)));
  EXPECT_NEAR(mid.error[2], z, 1e-8);
  // the effort integral is of the applied input
  double effort = 0.0;
  for (std::size_t i = 1; i < r.samples.size(); ++i) {
    const double dt = r.samples[i].t - r.samples[i - 1].t;
    effort +=
        0.5 * dt * (std::pow(r.samples[i].input[0], 2) + std::pow(r.samples[i - 1].input[0], 2));
  }
  EXPECT_NEAR(r.metrics.control_effort[0], effort, 1e-4 * effort);
}

TEST(VehiclePlant, SaturationClampsEachRotorCommand) {
  // x layout: u2 > 0 raises the rear rotors (at -x) and lowers the front ones; with a thrust
  // limit the rear pair saturates, the applied u1 and u2 are those of the clamped rotors.
  const auto tracker = hover_tracker();
  ScriptedLoop loop(tracker, [](double) { return Input(kHoverThrust, 0.6, 0.0); });
  PlantOptions plant;
  plant.has_actuator = true;
  plant.actuator.thrust_max = 1.35;
  const RotorAllocation allocation(plant.actuator);
  Wrench w;
  w << kHoverThrust, 0.6, 0.0, 0.0;
  const RotorThrusts raw = allocation.thrusts(w);
  ASSERT_GT(raw.maxCoeff(), 1.35);
  const RotorThrusts clamped = raw.cwiseMin(1.35);
  const Wrench applied = allocation.wrench(clamped);
  const SimulationResult r = run(loop, plant, sampled_options(100.0, 100.0, 0.05));
  ASSERT_TRUE(r.ok()) << r.message;
  for (const TrackingSample& s : r.samples) {
    EXPECT_LT((s.rotor_thrusts - clamped).norm(), 1e-12);
    EXPECT_LE(s.rotor_thrusts.maxCoeff(), 1.35);
    EXPECT_LT((s.input - applied.head<3>()).norm(), 1e-12);
    EXPECT_LT((s.command - w.head<3>()).norm(), 1e-12);
  }
  EXPECT_LT(r.samples.back().input[0], kHoverThrust - 0.1);  // the lost thrust is lost
}

TEST(VehiclePlant, IdealRotorsActAsTheIdealInputs) {
  // No lag, no limits: the rotors give the command back (A A^-1 = I to round-off), continuous
  // and sampled.
  for (double control_rate : {0.0, 200.0}) {
    const auto tracker = TrajectoryTracker<PolynomialReference>(random_reference(3, 3.0),
                                                                FeedbackController(kVehicle));
    SimulationOptions sim;
    sim.control_rate = control_rate;
    sim.duration = 2.0;
    PlantOptions plant;
    plant.arm_length_error = 0.2;
    const SimulationResult ideal = simulate_closed_loop(tracker, plant, sim);
    plant.has_actuator = true;
    plant.actuator.layout = RotorLayout::kPlus;
    const SimulationResult rotors = simulate_closed_loop(tracker, plant, sim);
    ASSERT_TRUE(ideal.ok() && rotors.ok()) << ideal.message << rotors.message;
    ASSERT_EQ(ideal.samples.size(), rotors.samples.size());
    EXPECT_FALSE(ideal.actuator);
    for (std::size_t i = 0; i < ideal.samples.size(); ++i) {
      EXPECT_LT((ideal.samples[i].state - rotors.samples[i].state).norm(), 1e-6) << i;
      EXPECT_LT((rotors.samples[i].input - rotors.samples[i].command).norm(), 1e-12) << i;
    }
  }
}

// Commands that move the vehicle open loop: a thrust and torque pulse after 50 ms of hover.
Input pulse(double t) {
  if (t < 0.05 - 1e-9) return Input(kHoverThrust, 0.0, 0.0);
  return Input(kHoverThrust * (1.0 + 0.3 * std::sin(7.0 * t)), 0.01 * std::cos(5.0 * t),
               -0.008 * std::sin(3.0 * t));
}

TEST(VehiclePlant, MeasurementDelayGivesThePlantStateAtTheCaptureTime) {
  // Open loop, so the delay does not change the flight: the measurement of tick t_k equals the
  // plant state at t_k - delay of a run without delay (output samples every 0.5 ms; the delay
  // 12.5 ms is not a multiple of the 10 ms tick). The rigid body's yaw loop is off: it would
  // close the loop on the delayed yaw.
  for (PlantModel model : {PlantModel::kPaper, PlantModel::kRigidBody}) {
    const auto tracker = hover_tracker();
    PlantOptions plant;
    plant.model = model;
    plant.rigid_body.yaw_loop.bandwidth = 0.0;
    plant.arm_length_error = 0.3;
    plant.has_actuator = true;
    plant.actuator.lag_up = 0.015;
    plant.actuator.lag_down = 0.03;
    ScriptedLoop reference_loop(tracker, pulse);
    const SimulationResult truth = run(reference_loop, plant, sampled_options(100.0, 2000.0, 0.5));
    ASSERT_TRUE(truth.ok()) << truth.message;
    const double delay = 0.0125;
    plant.measurement_delay = delay;
    for (SampledIntegrator method :
         {SampledIntegrator::kDormandPrince, SampledIntegrator::kCvode}) {
      ScriptedLoop delayed(tracker, pulse);
      SimulationOptions sim = sampled_options(100.0, 100.0, 0.5);
      sim.sampled_integrator = method;
      const SimulationResult r = run(delayed, plant, sim);
      ASSERT_TRUE(r.ok()) << r.message;
      ASSERT_GE(delayed.seen.size(), 50u);  // the ticks 0, 10, ..., 490 ms (and 500 at the end)
      const double tol = method == SampledIntegrator::kCvode ? 1e-7 : 1e-8;
      for (const auto& [t, measured] : delayed.seen) {
        const double tc = t - delay;
        State expected = truth.samples.front().state;  // before the start: the initial state
        if (tc > 0.0) {
          const auto i = static_cast<std::size_t>(std::lround(tc * 2000.0));
          ASSERT_NEAR(truth.samples[i].t, tc, 1e-12);
          expected = truth.samples[i].state;
        }
        EXPECT_LT((measured - expected).norm(), tol) << to_string(model) << " t = " << t;
      }
      // the flight itself is the same with and without the delay
      EXPECT_LT((r.samples.back().state - truth.samples.back().state).norm(), tol);
    }
    // and the state moved enough for the comparison to mean something
    EXPECT_GT((truth.samples.back().state - truth.samples.front().state).norm(), 0.05);
  }
}

TEST(VehiclePlant, InputDelayShiftsTheResponseExactlyByTheDelay) {
  // The vehicle hovers under the first command until the delayed commands arrive: the response
  // with an input delay of 13 ms is the undelayed one 13 ms later (not a multiple of the tick).
  // The rigid body's yaw loop is off (a feedback sampled at the ticks would not shift).
  for (PlantModel model : {PlantModel::kPaper, PlantModel::kRigidBody}) {
    const auto tracker = hover_tracker();
    PlantOptions plant;
    plant.model = model;
    plant.rigid_body.yaw_loop.bandwidth = 0.0;
    plant.has_actuator = true;
    plant.actuator.lag_up = 0.02;
    plant.actuator.lag_down = 0.02;
    ScriptedLoop now(tracker, pulse);
    const SimulationResult a = run(now, plant, sampled_options(100.0, 1000.0, 0.4));
    plant.input_delay = 0.013;
    ScriptedLoop later(tracker, pulse);
    const SimulationResult b = run(later, plant, sampled_options(100.0, 1000.0, 0.4));
    ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
    ASSERT_EQ(a.samples.size(), b.samples.size());
    for (std::size_t i = 0; i + 13 < a.samples.size(); ++i) {
      const TrackingSample& sa = a.samples[i];
      const TrackingSample& sb = b.samples[i + 13];
      ASSERT_NEAR(sb.t - sa.t, 0.013, 1e-12);
      EXPECT_LT((sb.state - sa.state).norm(), 1e-8) << to_string(model) << " t = " << sa.t;
      EXPECT_LT((sb.input - sa.input).norm(), 1e-8) << sa.t;
      EXPECT_LT((sb.rotor_thrusts - sa.rotor_thrusts).norm(), 1e-8) << sa.t;
    }
    EXPECT_GT((a.samples.back().state - a.samples.front().state).norm(), 0.05);
  }
}

TEST(VehiclePlant, RigidBodyHoldsYawWithTheDesignedDecayInTheClosedLoop) {
  // FB holds a hover on the rigid body after a yaw kick; psi(t) = psi0 (1 + w t) exp(-w t).
  for (double control_rate : {0.0, 1000.0}) {
    const auto tracker = hover_tracker();
    PlantOptions plant;
    plant.model = PlantModel::kRigidBody;
    plant.rigid_body.initial_yaw = 0.2;
    plant.rigid_body.yaw_loop.bandwidth = 10.0;
    SimulationOptions sim;
    sim.control_rate = control_rate;
    sim.duration = 1.5;
    sim.output_rate = 50.0;
    const SimulationResult r = simulate_closed_loop(tracker, plant, sim);
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_TRUE(r.rigid_body);
    // sampled at 1 kHz the yaw loop holds its torque for 1 ms: a hold of w T = 0.01
    const double tol = control_rate > 0.0 ? 3e-3 : 1e-7;
    for (const TrackingSample& s : r.samples) {
      EXPECT_NEAR(s.psi, 0.2 * (1.0 + 10.0 * s.t) * std::exp(-10.0 * s.t), tol) << s.t;
      EXPECT_LT(s.error.norm(), 1e-6) << s.t;
    }
  }
}

TEST(VehiclePlant, RigidBodyTracksLikeThePaperPlantOnAGentleReference) {
  const auto tracker = TrajectoryTracker<PolynomialReference>(random_reference(2, 5.0),
                                                              FeedbackController(kVehicle));
  SimulationOptions sim;
  sim.duration = 2.0;
  PlantOptions plant;
  plant.initial_offset[si::kX] = 0.1;
  const SimulationResult paper = simulate_closed_loop(tracker, plant, sim);
  plant.model = PlantModel::kRigidBody;
  const SimulationResult rigid = simulate_closed_loop(tracker, plant, sim);
  ASSERT_TRUE(paper.ok() && rigid.ok()) << paper.message << rigid.message;
  double gap = 0.0, largest = 0.0;
  for (std::size_t i = 0; i < paper.samples.size(); ++i) {
    gap = std::max(gap, (paper.samples[i].error - rigid.samples[i].error).norm());
    largest = std::max(largest, paper.samples[i].error.norm());
  }
  std::printf("rigid body vs paper: largest error %.3g m, largest gap %.3g m\n", largest, gap);
  EXPECT_GT(largest, 0.05);
  EXPECT_LT(gap, 1e-3 * largest);  // second-order coupling terms only (4.6e-5 measured)
  EXPECT_GT(gap, 0.0);
}

TEST(VehiclePlant, OptionsAreValidatedNamingTheKey) {
  const auto tracker = hover_tracker();
  auto message = [&](const PlantOptions& plant, double control_rate) {
    SimulationOptions sim;
    sim.control_rate = control_rate;
    sim.duration = 0.1;
    try {
      (void)simulate_closed_loop(tracker, plant, sim);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  PlantOptions p;
  p.measurement_delay = 0.01;
  EXPECT_NE(message(p, 0.0).find("plant.measurement_delay: a delay needs the sampled loop"),
            std::string::npos)
      << message(p, 0.0);
  EXPECT_EQ(message(p, 500.0), "no error");
  p = PlantOptions{};
  p.input_delay = -0.01;
  EXPECT_NE(message(p, 500.0).find("plant.input_delay: expected a delay"), std::string::npos);
  p = PlantOptions{};
  p.has_actuator = true;
  p.actuator.lag_up = -1.0;
  EXPECT_NE(message(p, 0.0).find("plant.actuator.lag_up"), std::string::npos) << message(p, 0.0);
  p.actuator.lag_up = 0.02;  // lag_down 0: only in the sampled loop
  EXPECT_NE(message(p, 0.0).find("plant.actuator.lag_down"), std::string::npos);
  EXPECT_EQ(message(p, 500.0), "no error");
  p = PlantOptions{};
  p.model = PlantModel::kRigidBody;
  p.rigid_body.inertia_products << 0.0, 0.0035, 0.0;
  EXPECT_NE(message(p, 0.0).find("plant.inertia_products"), std::string::npos) << message(p, 0.0);
}

}  // namespace

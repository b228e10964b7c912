// The closed-loop simulation: sampled mode converging to the continuous one, disturbances against
// an analytic steady state, noise determinism, metrics against the samples, and every failure
// path (domain guards at start and mid-run, integrator failure, disturbance failure, divergence).
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "control_test_support.hpp"
#include "flatquad/control/flatness_controllers.hpp"
#include "flatquad/control/trajectory_tracker.hpp"
#include "flatquad/simulation/closed_loop.hpp"

namespace {

using namespace flatquad;
using flatquad::testing::PolynomialReference;
using flatquad::testing::random_reference;
namespace si = state_index;

TrajectoryTracker<PolynomialReference> tracker_of(ControllerKind kind, unsigned seed = 2,
                                                  const ControllerOptions& o = {},
                                                  double duration = 5.0) {
  return TrajectoryTracker<PolynomialReference>(random_reference(seed, duration),
                                                FlatnessController(kind, VehicleParameters{}, o));
}

PlantOptions offset_plant() {
  PlantOptions p;
  p.initial_offset << 0.2, -0.1, -0.1, 0.1, 0.05, -0.05, 0.02, 0.0, -0.02, 0.0;
  return p;
}

using Hover = flatquad::testing::HoverReference;

TEST(ClosedLoop, SampledModeConvergesToContinuousAsTheControlRateGrows) {
  for (ControllerKind kind : {ControllerKind::kFeedback, ControllerKind::kRobustFeedforward}) {
    const auto tracker = tracker_of(kind, 2);
    SimulationOptions sim;
    sim.output_rate = 50.0;
    sim.duration = 2.0;
    const SimulationResult continuous = simulate_closed_loop(tracker, offset_plant(), sim);
    ASSERT_TRUE(continuous.ok()) << continuous.message;
    double previous = 1e9;
    double first = 0.0;
    for (double rate : {100.0, 200.0, 400.0, 800.0, 1600.0}) {
      sim.control_rate = rate;
      const SimulationResult sampled = simulate_closed_loop(tracker, offset_plant(), sim);
      ASSERT_TRUE(sampled.ok()) << rate << ": " << sampled.message;
      ASSERT_EQ(sampled.samples.size(), continuous.samples.size());
      double gap = 0.0;
      for (std::size_t i = 0; i < sampled.samples.size(); ++i) {
        ASSERT_DOUBLE_EQ(sampled.samples[i].t, continuous.samples[i].t);
        gap = std::max(gap, (sampled.samples[i].error - continuous.samples[i].error).norm());
      }
      EXPECT_LT(gap, previous) << "rate " << rate;
      if (rate == 100.0) first = gap;
      previous = gap;
      EXPECT_GE(sampled.statistics.resets, static_cast<long>(2.0 * rate) - 1);
    }
    // zero-order hold is first order in the sample period: 16x the rate, >= 8x smaller gap
    EXPECT_LT(previous, first / 8.0) << to_string(kind);
    EXPECT_GT(first, 1e-6);  // the hold really matters at 100 Hz
  }
}

TEST(ClosedLoop, MatchedVerticalForceGivesTheAnalyticSteadyOffset) {
  // FB: z'' = vbar3 + d_z / M exactly, so e3'' + K32 e3' + K31 e3 = d_z / M, and a constant d_z
  // settles at e3 = d_z / (M K31). Hover reference, x and y stay exact.
  const VehicleParameters vehicle;
  const TrajectoryTracker<Hover> tracker(Hover{}, FeedbackController(vehicle));
  PlantOptions plant;
  plant.disturbance = [](double) {
    Disturbance d = Disturbance::Zero();
    d[2] = 1.0;  // N
    return d;
  };
  const SimulationResult r = simulate_closed_loop(tracker, plant, SimulationOptions{});
  ASSERT_TRUE(r.ok()) << r.message;
  const double expected = 1.0 / (vehicle.mass * 25.0);
  // analytic: e3(t) = expected (1 - e^{-5t} (1 + 5t)) for the double pole at -5
  for (const TrackingSample& s : r.samples) {
    const double e3 = expected * (1.0 - std::exp(-5.0 * s.t) * (1.0 + 5.0 * s.t));
    EXPECT_NEAR(s.error[2], e3, 1e-6) << s.t;
    EXPECT_NEAR(s.error[0], 0.0, 1e-9);
    EXPECT_NEAR(s.error[1], 0.0, 1e-9);
  }
}

TEST(ClosedLoop, MetricsAreThoseOfTheSamplesAndEffortIsTheIntegral) {
  const auto tracker = tracker_of(ControllerKind::kFeedforward);
  SimulationOptions sim;
  sim.output_rate = 400.0;
  const SimulationResult r = simulate_closed_loop(tracker, offset_plant(), sim);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.samples.size(), 2001u);
  EXPECT_DOUBLE_EQ(r.samples.front().t, 0.0);
  EXPECT_NEAR(r.samples.back().t, 5.0, 1e-12);
  Eigen::Vector3d sq = Eigen::Vector3d::Zero(), mx = Eigen::Vector3d::Zero(),
                  effort = Eigen::Vector3d::Zero();
  double sqv = 0.0;
  for (std::size_t i = 0; i < r.samples.size(); ++i) {
    const TrackingSample& s = r.samples[i];
    const auto Fd = tracker.reference().jet<1>(s.t);
    const Eigen::Vector3d e(s.state[si::kX] - Fd(0, 0), s.state[si::kY] - Fd(1, 0),
                            s.state[si::kZ] - Fd(2, 0));
    EXPECT_LT((e - s.error).norm(), 1e-15);
    sq += e.cwiseAbs2();
    mx = mx.cwiseMax(e.cwiseAbs());
    const Eigen::Vector3d v(s.state[si::kVx], s.state[si::kVy], s.state[si::kVz]);
    sqv += (v - Fd.col(1)).squaredNorm();
    if (i > 0) {
      const double dt = s.t - r.samples[i - 1].t;
      effort += 0.5 * dt * (s.input.cwiseAbs2() + r.samples[i - 1].input.cwiseAbs2());
    }
  }
  const double n = static_cast<double>(r.samples.size());
  EXPECT_LT((r.metrics.rms_error - (sq / n).cwiseSqrt()).norm(), 1e-14);
  EXPECT_LT((r.metrics.max_abs_error - mx).norm(), 1e-15);
  EXPECT_NEAR(r.metrics.rms_error_3d, std::sqrt(sq.sum() / n), 1e-14);
  EXPECT_NEAR(r.metrics.rms_velocity_error, std::sqrt(sqv / n), 1e-14);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.metrics.control_effort[i], effort[i], 2e-3 * effort[i]) << i;  // trapezoid
  }
  EXPECT_NEAR(r.metrics.control_effort_total, r.metrics.control_effort.sum(), 1e-12);
  EXPECT_GT(r.metrics.max_abs_input[0], 4.0);  // about M g
  EXPECT_GT(r.statistics.steps, 10);
}

TEST(ClosedLoop, NoiseIsSeededHeldAndOnlyInTheMeasurement) {
  PlantOptions plant = offset_plant();
  plant.noise.position = 0.01;
  plant.noise.velocity = 0.01;
  plant.noise.attitude = 0.002;
  plant.noise.rates = 0.005;
  plant.noise.seed = 42;
  for (double control_rate : {0.0, 500.0}) {
    const auto tracker = tracker_of(ControllerKind::kRobustFeedforward, 2);
    SimulationOptions sim;
    sim.control_rate = control_rate;
    sim.duration = 1.0;
    const SimulationResult a = simulate_closed_loop(tracker, plant, sim);
    const SimulationResult b = simulate_closed_loop(tracker, plant, sim);
    ASSERT_TRUE(a.ok()) << a.message;
    ASSERT_EQ(a.samples.size(), b.samples.size());
    for (std::size_t i = 0; i < a.samples.size(); ++i) {
      ASSERT_EQ(a.samples[i].state, b.samples[i].state);  // bitwise: deterministic
      ASSERT_EQ(a.samples[i].input, b.samples[i].input);
    }
    PlantOptions other = plant;
    other.noise.seed = 43;
    const SimulationResult c = simulate_closed_loop(tracker, other, sim);
    ASSERT_TRUE(c.ok());
    EXPECT_GT((a.samples.back().state - c.samples.back().state).norm(), 1e-6);
    const SimulationResult clean = simulate_closed_loop(tracker, offset_plant(), sim);
    // the noisy run's plant state stays near the clean one (noise enters only the controller)
    EXPECT_LT((a.samples.back().error - clean.samples.back().error).norm(), 0.1);
    // the plant state is continuous: positions change by at most a bounded velocity
    for (std::size_t i = 1; i < a.samples.size(); ++i) {
      const double dt = a.samples[i].t - a.samples[i - 1].t;
      EXPECT_LT(std::abs(a.samples[i].state[si::kX] - a.samples[i - 1].state[si::kX]), 5.0 * dt);
    }
    // reinitialized at each held-noise change (1000 Hz continuous) or control sample (500 Hz)
    EXPECT_GE(a.statistics.resets, control_rate > 0 ? 499 : 999);
  }
}

TEST(ClosedLoop, GuardAtTheStartStopsWithTimeStateAndCause) {
  const auto tracker = tracker_of(ControllerKind::kFeedback);
  PlantOptions plant;
  plant.initial_offset[si::kVz] = 1.5;  // K32 * 1.5 = 15 > g (ERRATA item 24)
  const SimulationResult r = simulate_closed_loop(tracker, plant, SimulationOptions{});
  EXPECT_EQ(r.status, SimulationStatus::kControllerFailure);
  EXPECT_EQ(r.control_status, ControlStatus::kThrustNotUpward);
  EXPECT_DOUBLE_EQ(r.failure_time, 0.0);
  EXPECT_NEAR(r.failure_state[si::kVz], tracker.reference().jet<1>(0.0)(2, 1) + 1.5, 1e-12);
  EXPECT_TRUE(r.samples.empty());
  EXPECT_NE(r.message.find("g + v3"), std::string::npos) << r.message;
}

TEST(ClosedLoop, SaturatingScenarioStopsAtTheAttitudeGuardMidRun) {
  // A 6 m initial y error with the paper's gains commands y'''' of thousands of m/s^4: the roll
  // angle runs to the limit within a fraction of a second.
  ControllerOptions o;
  o.attitude_limit = 1.0;  // rad
  for (double control_rate : {0.0, 500.0}) {
    const auto tracker = tracker_of(ControllerKind::kFeedback, 2, o);
    PlantOptions plant;
    plant.initial_offset[si::kY] = 6.0;
    SimulationOptions sim;
    sim.control_rate = control_rate;
    const SimulationResult r = simulate_closed_loop(tracker, plant, sim);
    ASSERT_EQ(r.status, SimulationStatus::kControllerFailure) << r.message;
    EXPECT_EQ(r.control_status, ControlStatus::kAttitudeSingular) << r.message;
    EXPECT_GT(r.failure_time, 0.0);
    EXPECT_LT(r.failure_time, 1.0);
    EXPECT_TRUE(r.failure_state.allFinite());
    const double tilt =
        std::max(std::abs(r.failure_state[si::kTheta]), std::abs(r.failure_state[si::kPhi]));
    EXPECT_GT(tilt, 0.9);
    EXPECT_LT(tilt, 1.0 + (control_rate > 0 ? 0.2 : 1e-3));
    for (const TrackingSample& s : r.samples)
      EXPECT_TRUE(s.state.allFinite() && s.input.allFinite());
  }
  // A reference that falls faster than gravity from t = 0.545 s on (z'' = -18 t) asks for
  // g + v3 <= 0: the run stops there with the cause, in both modes.
  PolynomialReference falling = random_reference(2);
  falling.polynomial.c[0] = {1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};  // x, y at rest: the
  falling.polynomial.c[1] = {2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};  // attitude stays level
  falling.polynomial.c[2] = {1.0, 0.0, 0.0, -3.0, 0.0, 0.0, 0.0, 0.0};
  for (double control_rate : {0.0, 500.0}) {
    const TrajectoryTracker<PolynomialReference> tracker(falling,
                                                         FeedbackController(VehicleParameters{}));
    SimulationOptions sim;
    sim.control_rate = control_rate;
    const SimulationResult r = simulate_closed_loop(tracker, PlantOptions{}, sim);
    ASSERT_EQ(r.status, SimulationStatus::kControllerFailure) << r.message;
    EXPECT_EQ(r.control_status, ControlStatus::kThrustNotUpward) << r.message;
    EXPECT_NEAR(r.failure_time, 9.81 / 18.0, control_rate > 0 ? 2.1e-3 : 1e-4);
    EXPECT_TRUE(r.failure_state.allFinite());
    EXPECT_FALSE(r.message.empty());
  }
}

TEST(ClosedLoop, IntegratorDisturbanceAndDivergenceFailuresAreReported) {
  const auto tracker = tracker_of(ControllerKind::kRobustFeedback);
  SimulationOptions sim;
  sim.integrator.max_steps = 3;
  SimulationResult r = simulate_closed_loop(tracker, offset_plant(), sim);
  EXPECT_EQ(r.status, SimulationStatus::kIntegratorFailure);
  EXPECT_EQ(r.integrator_status, IntegratorStatus::kTooMuchWork);
  EXPECT_TRUE(r.failure_state.allFinite());
  EXPECT_GE(r.failure_time, 0.0);
  EXPECT_LT(r.failure_time, 0.01 + 1e-12);

  PlantOptions plant;
  plant.disturbance = [](double t) -> Disturbance {
    if (t > 1.0) throw std::runtime_error("wind table exhausted");
    return Disturbance::Zero();
  };
  r = simulate_closed_loop(tracker, plant, SimulationOptions{});
  EXPECT_EQ(r.status, SimulationStatus::kDisturbanceFailure);
  EXPECT_NE(r.message.find("wind table exhausted"), std::string::npos) << r.message;
  EXPECT_NEAR(r.failure_time, 1.0, 1e-6);
  plant.disturbance = [](double t) {
    Disturbance d = Disturbance::Zero();
    d[0] = t > 0.5 ? std::numeric_limits<double>::quiet_NaN() : 0.0;
    return d;
  };
  r = simulate_closed_loop(tracker, plant, SimulationOptions{});
  EXPECT_EQ(r.status, SimulationStatus::kDisturbanceFailure);
  EXPECT_NE(r.message.find("non-finite"), std::string::npos) << r.message;

  plant.disturbance = [](double) {
    Disturbance d = Disturbance::Zero();
    d[0] = 2.0;  // unmatched for the realisable error: a steady offset appears
    return d;
  };
  sim = SimulationOptions{};
  sim.divergence_limit = 1e-3;
  r = simulate_closed_loop(tracker, plant, sim);
  EXPECT_EQ(r.status, SimulationStatus::kDiverged);
  EXPECT_GT(r.failure_time, 0.0);
  EXPECT_GT(r.samples.back().error.norm(), 1e-3);

  sim = SimulationOptions{};
  sim.output_rate = 0.0;
  EXPECT_THROW(simulate_closed_loop(tracker, plant, sim), Error);
  PlantOptions bad;
  bad.noise.position = -1.0;
  EXPECT_THROW(simulate_closed_loop(tracker, bad, SimulationOptions{}), Error);
}

}  // namespace

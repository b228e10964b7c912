// Closed-loop and integrator failure paths, checked against independent facts: CVODE's too-much-
// work and convergence failures against analytic solutions (exponential decay, the finite-time
// blow-up of y' = k y^2), the state reported at a failure against a run that ends there, a
// reference that turns non-finite against the time it was built to fail at, the guards at the
// start; and runs that go on past the end of the reference (simulation duration beyond tf),
// where the held reference jumps.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "flatquad/control/flatness_controllers.hpp"
#include "flatquad/control/trajectory_tracker.hpp"
#include "flatquad/simulation/closed_loop.hpp"
#include "flatquad/simulation/cvode_integrator.hpp"
#include "flatquad/spline/knot_vector.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"

namespace {

using namespace flatquad;
namespace si = state_index;

// ---- CvodeIntegrator on ODEs with known solutions ----------------------------------------------

TEST(IntegratorFailures, TooMuchWorkStopsOnTheExactSolution) {
  // y' = -y: with 20 steps per call CVODE cannot reach t = 1000; where it stops, y = exp(-t).
  auto rhs = [](double, const double* y, double* ydot) {
    ydot[0] = -y[0];
    return 0;
  };
  IntegratorOptions o;
  o.max_steps = 20;
  CvodeIntegrator integrator(1, rhs, o);
  Eigen::VectorXd y0(1);
  y0 << 1.0;
  integrator.reset(0.0, y0);
  EXPECT_EQ(integrator.advance_to(1000.0), IntegratorStatus::kTooMuchWork);
  const double t = integrator.time();
  EXPECT_GT(t, 0.0);
  EXPECT_LT(t, 1000.0);
  EXPECT_NEAR(integrator.state()[0], std::exp(-t), 1e-6);
  EXPECT_NE(integrator.message().find("mxstep"), std::string::npos) << integrator.message();
  // the integrator stays usable: a reset and a reachable target succeed
  integrator.reset(0.0, y0);
  EXPECT_EQ(integrator.advance_to(1e-3), IntegratorStatus::kOk);
  EXPECT_NEAR(integrator.state()[0], std::exp(-1e-3), 1e-8);
}

TEST(IntegratorFailures, FiniteTimeBlowUpIsAConvergenceFailureJustBeforeTheSingularity) {
  // y' = k y^2, y(0) = 1 has y = 1 / (1 - k t), which blows up at t* = 1 / k. Newton's iteration
  // cannot converge there, whatever the step.
  const double k = 1e8, t_star = 1.0 / k;
  auto rhs = [k](double, const double* y, double* ydot) {
    ydot[0] = k * y[0] * y[0];
    return 0;
  };
  CvodeIntegrator integrator(1, rhs);
  Eigen::VectorXd y0(1);
  y0 << 1.0;
  integrator.reset(0.0, y0);
  const IntegratorStatus status = integrator.advance_to(1.0);
  EXPECT_EQ(status, IntegratorStatus::kConvergenceFailure) << integrator.message();
  const double t = integrator.time();
  EXPECT_LE(t, t_star * (1 + 1e-9));
  EXPECT_GT(t, 0.999 * t_star);
  EXPECT_NE(integrator.message().find("corrector convergence"), std::string::npos)
      << integrator.message();
}

TEST(IntegratorFailures, RightHandSideThatThrowsIsReportedNotPropagated) {
  auto rhs = [](double t, const double* y, double* ydot) -> int {
    if (t > 0.5) throw std::runtime_error("table lookup out of range");
    ydot[0] = -y[0];
    return 0;
  };
  CvodeIntegrator integrator(1, rhs);
  Eigen::VectorXd y0(1);
  y0 << 1.0;
  integrator.reset(0.0, y0);
  IntegratorStatus status = IntegratorStatus::kOk;
  EXPECT_NO_THROW(status = integrator.advance_to(1.0));
  EXPECT_EQ(status, IntegratorStatus::kRhsFailure);
  EXPECT_NE(integrator.message().find("table lookup out of range"), std::string::npos)
      << integrator.message();
  EXPECT_LE(integrator.time(), 0.5 + 1e-12);
  EXPECT_NEAR(integrator.state()[0], std::exp(-integrator.time()), 1e-6);
}

// ---- closed loop -------------------------------------------------------------------------------

/// Hover at (1, 2, 3) m, or a reference that becomes NaN from t = nan_from on.
struct HoverReference {
  double nan_from = std::numeric_limits<double>::infinity();
  double t0() const { return 0.0; }
  double tf() const { return 3.0; }
  template <int K>
  FlatJetN<K> jet(double t) const {
    FlatJetN<K> J = FlatJetN<K>::Zero();
    J(0, 0) = 1.0;
    J(1, 0) = 2.0;
    J(2, 0) = t >= nan_from ? std::numeric_limits<double>::quiet_NaN() : 3.0;
    return J;
  }
};

TrajectoryTracker<HoverReference> hover_tracker(ControllerKind kind, HoverReference ref = {}) {
  ControllerOptions o;
  o.robust.beta = 1.0;
  return TrajectoryTracker<HoverReference>(ref, FlatnessController(kind, VehicleParameters{}, o));
}

constexpr std::array<ControllerKind, 4> kAllKinds{
    ControllerKind::kFeedback, ControllerKind::kFeedforward, ControllerKind::kRobustFeedback,
    ControllerKind::kRobustFeedforward};

TEST(ClosedLoopFailures, IntegratorFailureReportsTheTrueStateWhereItStopped) {
  // A CVODE step limit stops an offset start mid-interval. The reported time and state must be
  // those of the trajectory itself: a second run that simply ends at that time agrees.
  const auto tracker = hover_tracker(ControllerKind::kRobustFeedforward);
  PlantOptions plant;
  plant.initial_offset << 0.3, -0.2, -0.2, 0.1, 0.1, 0.0, 0.02, 0.0, -0.03, 0.0;
  SimulationOptions sim;
  sim.integrator.max_steps = 40;
  const SimulationResult r = simulate_closed_loop(tracker, plant, sim);
  ASSERT_EQ(r.status, SimulationStatus::kIntegratorFailure) << r.message;
  EXPECT_EQ(r.integrator_status, IntegratorStatus::kTooMuchWork);
  EXPECT_NE(r.message.find("too much work"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("at t = "), std::string::npos) << r.message;
  ASSERT_GT(r.failure_time, 0.0);
  EXPECT_LT(r.failure_time, 3.0);
  EXPECT_EQ(r.end_time, r.failure_time);

  SimulationOptions to_there;
  to_there.duration = r.failure_time;
  const SimulationResult reference = simulate_closed_loop(tracker, plant, to_there);
  ASSERT_TRUE(reference.ok()) << reference.message;
  ASSERT_DOUBLE_EQ(reference.samples.back().t, r.failure_time);
  for (int i = 0; i < 10; ++i) {
    EXPECT_NEAR(r.failure_state[i], reference.samples.back().state[i], 1e-6) << "state " << i;
  }
  // samples before the failure are kept and agree with the reference run
  ASSERT_FALSE(r.samples.empty());
  EXPECT_LE(r.samples.back().t, r.failure_time);
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    EXPECT_NEAR((r.samples[k].state - reference.samples[k].state).cwiseAbs().maxCoeff(), 0.0, 1e-6);
  }
}

TEST(ClosedLoopFailures, NonFiniteReferenceStopsTheRunWhereItTurnsNaN) {
  for (const double control_rate : {0.0, 200.0}) {
    for (const ControllerKind kind : kAllKinds) {
      SCOPED_TRACE(std::string(to_string(kind)) + (control_rate > 0 ? " sampled" : " continuous"));
      HoverReference ref;
      ref.nan_from = 1.2;
      const auto tracker = hover_tracker(kind, ref);
      SimulationOptions sim;
      sim.control_rate = control_rate;
      const SimulationResult r = simulate_closed_loop(tracker, PlantOptions{}, sim);
      ASSERT_EQ(r.status, SimulationStatus::kControllerFailure) << r.message;
      EXPECT_EQ(r.control_status, ControlStatus::kNonFinite) << r.message;
      EXPECT_NEAR(r.failure_time, 1.2, 1e-6) << r.message;
      EXPECT_TRUE(r.failure_state.allFinite());
      EXPECT_NEAR(r.failure_state[si::kZ], 3.0, 1e-8);  // still hovering when it stopped
      EXPECT_NE(r.message.find("non-finite"), std::string::npos) << r.message;
      for (const TrackingSample& s : r.samples) EXPECT_TRUE(s.state.allFinite());
    }
  }
}

TEST(ClosedLoopFailures, AttitudeAtNinetyDegreesStopsAtTheStartInBothModes) {
  for (const double control_rate : {0.0, 500.0}) {
    for (const ControllerKind kind : kAllKinds) {
      for (const int axis : {si::kTheta, si::kPhi}) {
        SCOPED_TRACE(std::string(to_string(kind)) + " axis " + std::to_string(axis));
        PlantOptions plant;
        plant.initial_offset[axis] = 0.5 * M_PI;
        SimulationOptions sim;
        sim.control_rate = control_rate;
        const SimulationResult r = simulate_closed_loop(hover_tracker(kind), plant, sim);
        ASSERT_EQ(r.status, SimulationStatus::kControllerFailure) << r.message;
        EXPECT_EQ(r.control_status, ControlStatus::kAttitudeSingular);
        EXPECT_EQ(r.failure_time, 0.0);
        EXPECT_EQ(r.failure_state[axis], 0.5 * M_PI);
        EXPECT_NE(r.message.find("90 deg"), std::string::npos) << r.message;
        EXPECT_TRUE(r.samples.empty());
      }
    }
  }
}

TEST(ClosedLoopFailures, ThrustGuardsHoldForEveryController) {
  // Rising at 3 m/s: v3 = -K32 e3' = -30 m/s^2 < -g asks for a downward thrust (g + v3 <= 0).
  // u1 = M sqrt(x''^2 + y''^2 + (g + v3)^2) >= M (g + v3), so u1 <= 0 cannot come first.
  for (const ControllerKind kind : kAllKinds) {
    SCOPED_TRACE(to_string(kind));
    PlantOptions plant;
    plant.initial_offset[si::kVz] = 3.0;
    const SimulationResult r =
        simulate_closed_loop(hover_tracker(kind), plant, SimulationOptions{});
    ASSERT_EQ(r.status, SimulationStatus::kControllerFailure) << r.message;
    EXPECT_EQ(r.control_status, ControlStatus::kThrustNotUpward);
    EXPECT_EQ(r.failure_time, 0.0);
    EXPECT_EQ(r.failure_state[si::kVz], 3.0);
  }
}

// ---- beyond the end of the reference -----------------------------------------------------------

/// One interval of order 12 (a Bezier curve of degree 11) over [0, 4] s from rest at
/// (0, 0, 1) to rest at (3, -2, 2) with a level attitude and zero body rates at both ends, but
/// x'''' != 0 and z'' != 0 at tf: held with zero derivatives after tf, the reference jumps
/// there. (Derivative k at an end depends on the k + 1 end control points.)
FlatTrajectory goal_with_free_derivatives() {
  const KnotVector knots = KnotVector::clamped_uniform(1, 12, 11);
  std::array<Eigen::VectorXd, 3> cp;
  cp[0].resize(12);
  cp[1].resize(12);
  cp[2].resize(12);
  cp[0] << 0, 0, 0, 0, 0, 0.8, 1.8, 2.6, 3, 3, 3, 3;  // x', x'', x''' = 0 at tf, x'''' != 0
  cp[1] << 0, 0, 0, 0, 0, -0.6, -1.2, -1.7, -2, -2, -2, -2;
  cp[2] << 1, 1, 1, 1, 1, 1.4, 1.7, 1.9, 2.0, 2.1, 2, 2;  // z' = 0 at tf, z'' != 0
  return FlatTrajectory(knots, cp, 0.0, 4.0);
}

TEST(BeyondTheReference, TheReferenceJumpsAtTfAsDesigned) {
  // the premise of the next test: the held reference is discontinuous in z'' and x'''' at tf
  const FlatTrajectory ref = goal_with_free_derivatives();
  const FlatJet end = ref.jet<4>(4.0), after = ref.jet<4>(4.0 + 1e-9);
  EXPECT_GT(std::abs(end(2, 2)), 0.1);
  EXPECT_GT(std::abs(end(0, 4)), 0.1);
  EXPECT_NEAR(end(0, 2), 0.0, 1e-12);
  EXPECT_NEAR(end(0, 3), 0.0, 1e-12);
  EXPECT_EQ(after(2, 2), 0.0);
  EXPECT_EQ(after(0, 4), 0.0);
  EXPECT_EQ(after(0, 0), 3.0);
}

TEST(BeyondTheReference, EveryControllerTracksOnToTheEndOfTheRunInBothModes) {
  // Nominal plant, zero initial error: the exact linearization keeps the error at the
  // integrator's tolerance before and after tf, and the vehicle ends hovering at the goal.
  const FlatTrajectory ref = goal_with_free_derivatives();
  for (const double control_rate : {0.0, 500.0}) {
    for (const ControllerKind kind : kAllKinds) {
      SCOPED_TRACE(std::string(to_string(kind)) + (control_rate > 0 ? " sampled" : " continuous"));
      ControllerOptions o;
      o.robust.beta = 1.0;
      const TrajectoryTracker<FlatTrajectory> tracker(
          ref, FlatnessController(kind, VehicleParameters{}, o));
      SimulationOptions sim;
      sim.duration = 7.0;  // 3 s past tf
      sim.control_rate = control_rate;
      const SimulationResult r = simulate_closed_loop(tracker, PlantOptions{}, sim);
      ASSERT_EQ(r.status, SimulationStatus::kOk) << r.message;
      EXPECT_DOUBLE_EQ(r.end_time, 7.0);
      ASSERT_EQ(r.samples.size(), 701u);
      EXPECT_DOUBLE_EQ(r.samples.back().t, 7.0);
      const double tolerance = control_rate > 0 ? 5e-4 : 1e-7;  // ZOH at 500 Hz: ~6e-5
      EXPECT_LT(r.metrics.max_error_3d, tolerance);
      const State& X = r.samples.back().state;
      EXPECT_NEAR(X[si::kX], 3.0, tolerance);
      EXPECT_NEAR(X[si::kY], -2.0, tolerance);
      EXPECT_NEAR(X[si::kZ], 2.0, tolerance);
      for (const int i : {si::kVx, si::kVy, si::kVz, si::kTheta, si::kPhi}) {
        EXPECT_NEAR(X[i], 0.0, tolerance) << "state " << i;
      }
    }
  }
}

}  // namespace

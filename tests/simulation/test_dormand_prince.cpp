// DormandPrinceIntegrator (the sampled closed loop's default ODE solver, issue 6) against
// analytic solutions, against CVODE at tight tolerances, on its failure paths, and without heap
// allocations per step; and the sampled closed loop with it against CVODE.
#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "allocation_counter.hpp"
#include "control_test_support.hpp"
#include "flatquad/control/flatness_controllers.hpp"
#include "flatquad/control/trajectory_tracker.hpp"
#include "flatquad/simulation/closed_loop.hpp"
#include "flatquad/simulation/cvode_integrator.hpp"
#include "flatquad/simulation/dormand_prince_integrator.hpp"

namespace {

using namespace flatquad;

/// Damped oscillator y'' + 2 zeta w y' + w^2 y = 0 as a first-order system, exact solution known.
struct DampedOscillator {
  double w = 7.0, zeta = 0.1;
  int operator()(double, const double* y, double* ydot) const {
    ydot[0] = y[1];
    ydot[1] = -2.0 * zeta * w * y[1] - w * w * y[0];
    return 0;
  }
  /// From y(0) = 1, y'(0) = 0.
  Eigen::Vector2d exact(double t) const {
    const double wd = w * std::sqrt(1.0 - zeta * zeta), s = zeta * w;
    const double e = std::exp(-s * t);
    const double y = e * (std::cos(wd * t) + s / wd * std::sin(wd * t));
    const double yd = -e * (w * w / wd) * std::sin(wd * t);
    return {y, yd};
  }
};

TEST(DormandPrince, MatchesTheAnalyticSolutionAtEveryOutputTime) {
  DampedOscillator f;
  for (double rtol : {1e-6, 1e-9}) {
    IntegratorOptions o;
    o.relative_tolerance = rtol;
    o.absolute_tolerance = rtol * 1e-2;
    DormandPrinceIntegrator integrator(2, f, o);
    integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
    double worst = 0.0;
    for (int i = 1; i <= 300; ++i) {
      const double t = 0.01 * i;
      ASSERT_EQ(integrator.advance_to(t), IntegratorStatus::kOk);
      ASSERT_EQ(integrator.time(), t);  // exactly at the output time
      worst = std::max(worst, (integrator.state() - f.exact(t)).cwiseAbs().maxCoeff());
    }
    // global error of a few hundred tolerance-controlled steps
    EXPECT_LT(worst, 100.0 * rtol) << rtol;
    EXPECT_GT(worst, 0.0);
    EXPECT_GT(integrator.statistics().steps, 0);
  }
}

/// A nonlinear pendulum with a time-varying torque: DormandPrince against CVODE (BDF), both tight.
struct ForcedPendulum {
  int operator()(double t, const double* y, double* ydot) const {
    ydot[0] = y[1];
    ydot[1] = -9.81 * std::sin(y[0]) - 0.3 * y[1] + std::cos(3.0 * t);
    return 0;
  }
};

TEST(DormandPrince, AgreesWithCvodeOnANonlinearProblem) {
  ForcedPendulum f;
  IntegratorOptions tight;
  tight.relative_tolerance = 1e-11;
  tight.absolute_tolerance = 1e-13;
  DormandPrinceIntegrator rk(2, f, tight);
  CvodeIntegrator bdf(2, f, tight);
  const Eigen::Vector2d y0(2.5, 0.0);
  rk.reset(0.0, y0);
  bdf.reset(0.0, y0);
  for (int i = 1; i <= 100; ++i) {
    const double t = 0.1 * i;
    ASSERT_EQ(rk.advance_to(t), IntegratorStatus::kOk);
    ASSERT_EQ(bdf.advance_to(t), IntegratorStatus::kOk);
    ASSERT_LT((rk.state() - bdf.state()).cwiseAbs().maxCoeff(), 1e-7) << t;
  }
}

TEST(DormandPrince, RestartsExactlyOnPiecewiseConstantInputs) {
  // y' = u (held), y'' = 0: the method is exact on polynomials, so a zero-order hold integrates
  // to rounding error at any step size.
  double u = 0.0;
  auto f = [&u](double, const double* y, double* ydot) {
    ydot[0] = u;
    ydot[1] = y[0];  // integral of y: piecewise quadratic
    return 0;
  };
  DormandPrinceIntegrator integrator(2, f);
  Eigen::Vector2d y(0.0, 0.0), exact(0.0, 0.0);
  const double dt = 0.002;
  for (int k = 0; k < 500; ++k) {
    u = std::sin(0.37 * k) * 3.0;
    integrator.reset(k * dt, y);
    ASSERT_EQ(integrator.advance_to((k + 1) * dt), IntegratorStatus::kOk);
    exact[1] += exact[0] * dt + 0.5 * u * dt * dt;
    exact[0] += u * dt;
    y = integrator.state();
  }
  EXPECT_LT((y - exact).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(integrator.statistics().resets, 499);
}

TEST(DormandPrince, FailurePaths) {
  DampedOscillator f;
  {
    DormandPrinceIntegrator integrator(2, f);
    EXPECT_EQ(integrator.advance_to(1.0), IntegratorStatus::kOther);  // before reset
    EXPECT_THROW(integrator.reset(0.0, Eigen::Vector3d::Zero()), Error);
    EXPECT_THROW(integrator.reset(0.0, Eigen::Vector2d(NAN, 0.0)), Error);
    integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
    EXPECT_EQ(integrator.advance_to(-1.0), IntegratorStatus::kOther);  // backwards
  }
  {
    IntegratorOptions few;
    few.max_steps = 3;
    DormandPrinceIntegrator integrator(2, f, few);
    integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
    EXPECT_EQ(integrator.advance_to(100.0), IntegratorStatus::kTooMuchWork);
    EXPECT_GT(integrator.time(), 0.0);
    EXPECT_LT(integrator.time(), 100.0);
    EXPECT_LT((integrator.state() - f.exact(integrator.time())).cwiseAbs().maxCoeff(), 1e-6);
  }
  // stop (< 0) past t = 0.5: the state is the last accepted point before it
  auto stops = [&f](double t, const double* y, double* ydot) {
    return t > 0.5 ? -1 : f(t, y, ydot);
  };
  {
    DormandPrinceIntegrator integrator(2, stops);
    integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
    EXPECT_EQ(integrator.advance_to(1.0), IntegratorStatus::kRhsFailure);
    EXPECT_LE(integrator.time(), 0.5);
    EXPECT_LT((integrator.state() - f.exact(integrator.time())).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_FALSE(integrator.message().empty());
  }
  // recoverable failures (> 0) past t = 0.5 forever: retried smaller, then reported
  auto refuses = [&f](double t, const double* y, double* ydot) {
    return t > 0.5 ? 1 : f(t, y, ydot);
  };
  {
    DormandPrinceIntegrator integrator(2, refuses);
    integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
    EXPECT_EQ(integrator.advance_to(1.0), IntegratorStatus::kRhsFailure);
    EXPECT_LE(integrator.time(), 0.5);
    EXPECT_GT(integrator.time(), 0.49);
  }
  // a throwing right-hand side is caught, named in the message
  auto throws = [](double t, const double*, double* ydot) {
    if (t > 0.25) throw std::runtime_error("boom");
    ydot[0] = 1.0;
    return 0;
  };
  {
    DormandPrinceIntegrator integrator(1, throws);
    integrator.reset(0.0, Eigen::VectorXd::Zero(1));
    EXPECT_EQ(integrator.advance_to(1.0), IntegratorStatus::kRhsFailure);
    EXPECT_NE(integrator.message().find("boom"), std::string::npos) << integrator.message();
    EXPECT_NEAR(integrator.state()[0], integrator.time(), 1e-12);
  }
}

TEST(DormandPrince, StepsAllocateNothing) {
  DampedOscillator f;
  DormandPrinceIntegrator integrator(2, f);
  integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
  ASSERT_EQ(integrator.advance_to(0.01), IntegratorStatus::kOk);
  const long before = flatquad::testing::heap_allocations();
  for (int i = 2; i <= 1000; ++i) {
    if (i % 10 == 0) integrator.reset(integrator.time(), integrator.state());
    ASSERT_EQ(integrator.advance_to(0.01 * i), IntegratorStatus::kOk);
  }
  EXPECT_EQ(flatquad::testing::heap_allocations() - before, 0);
}

TEST(DormandPrince, SampledClosedLoopAgreesWithATightCvodeRun) {
  // Simulation 1's uncertain plant (40 % arm-length error, cos(2t) + 1 N forces) under RFF at
  // 500 Hz on a curved reference: the default (Dormand-Prince, rtol 1e-8) against CVODE at
  // rtol 1e-12, the independent reference.
  const VehicleParameters vehicle;
  ControllerOptions options;
  options.robust.alpha = 0.4;
  const TrajectoryTracker<> tracker(
      flatquad::testing::curved_trajectory(5.0),
      FlatnessController(ControllerKind::kRobustFeedforward, vehicle, options));
  PlantOptions plant = flatquad::testing::simulation_one_plant();
  SimulationOptions sim;
  sim.control_rate = 500.0;
  const SimulationResult fast = simulate_closed_loop(tracker, plant, sim);
  sim.sampled_integrator = SampledIntegrator::kCvode;
  sim.integrator.relative_tolerance = 1e-12;
  sim.integrator.absolute_tolerance = 1e-14;
  const SimulationResult reference = simulate_closed_loop(tracker, plant, sim);
  ASSERT_TRUE(fast.ok()) << fast.message;
  ASSERT_TRUE(reference.ok()) << reference.message;
  ASSERT_EQ(fast.samples.size(), reference.samples.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < fast.samples.size(); ++i) {
    ASSERT_EQ(fast.samples[i].t, reference.samples[i].t);
    worst =
        std::max(worst, (fast.samples[i].state - reference.samples[i].state).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_EQ(fast.controller_calls, reference.controller_calls);
  EXPECT_NEAR(fast.metrics.control_effort_total, reference.metrics.control_effort_total,
              1e-6 * reference.metrics.control_effort_total);
  EXPECT_EQ(fast.statistics.linear_solver_setups, 0);  // it really ran the explicit method
  EXPECT_GT(reference.statistics.linear_solver_setups, 0);
}

}  // namespace

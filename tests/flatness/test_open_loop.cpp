// Integrating model (7)-(11) open loop with u(t) from the exact flatness map reproduces the flat
// output trajectory (CVODE, tight tolerances). Also exercises the CvodeIntegrator wrapper.
#include <cmath>

#include <gtest/gtest.h>

#include "flat_test_trajectories.hpp"
#include "flatquad/flatness/flatness_map.hpp"
#include "flatquad/model/quadrotor_model.hpp"
#include "flatquad/simulation/cvode_integrator.hpp"

namespace {

using namespace flatquad;
using flatquad::testing::PolynomialTrajectory;

TEST(OpenLoop, FlatInputsReproduceThePolynomialTrajectoryOverFiveSeconds) {
  const VehicleParameters vehicle{};
  const FlatnessMap map(vehicle);
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto traj = PolynomialTrajectory::random(seed);
    bool domain_ok = true;
    auto rhs = [&](double t, const double* y, double* ydot) {
      const FlatStateInput xu = map(traj.jet(t));
      if (xu.status != FlatnessStatus::kOk) {
        domain_ok = false;
        return -1;
      }
      const Eigen::Map<const State> X(y);
      Eigen::Map<State> Xdot(ydot);
      Xdot = quadrotor_dynamics(X, xu.input, vehicle);
      return 0;
    };
    IntegratorOptions options;
    options.relative_tolerance = 1e-12;
    options.absolute_tolerance = 1e-13;
    options.use_bdf = false;  // non-stiff open loop: Adams is the accurate choice
    CvodeIntegrator integrator(10, rhs, options);
    integrator.reset(0.0, map(traj.jet(0.0)).state);
    double worst = 0.0;
    for (int i = 1; i <= 50; ++i) {
      const double t = 0.1 * i;
      ASSERT_EQ(integrator.advance_to(t), IntegratorStatus::kOk) << integrator.message();
      const State expected = map(traj.jet(t)).state;
      const auto X = integrator.state();
      for (int k : {state_index::kX, state_index::kY, state_index::kZ}) {
        worst = std::max(worst, std::abs(X[k] - expected[k]));
      }
    }
    EXPECT_TRUE(domain_ok);
    EXPECT_LT(worst, 1e-6) << "seed " << seed;
    const IntegratorStatistics stats = integrator.statistics();
    EXPECT_GT(stats.steps, 0);
    EXPECT_GT(stats.rhs_evaluations, stats.steps);
  }
}

TEST(CvodeIntegrator, StiffLinearSystemAndReinitialization) {
  // y' = A y with eigenvalues -1 and -1000: BDF handles it; exact solution known.
  auto rhs = [](double, const double* y, double* ydot) {
    ydot[0] = -y[0];
    ydot[1] = -1000.0 * (y[1] - y[0]) - y[0];
    return 0;
  };
  CvodeIntegrator integrator(2, rhs);
  integrator.reset(0.0, Eigen::Vector2d(1.0, 1.0));
  ASSERT_EQ(integrator.advance_to(2.0), IntegratorStatus::kOk);
  EXPECT_NEAR(integrator.time(), 2.0, 0.0);
  EXPECT_NEAR(integrator.state()[0], std::exp(-2.0), 1e-7);
  EXPECT_LT(integrator.statistics().steps, 2000);  // stiff solver: no tiny steps
  integrator.reset(2.0, Eigen::Vector2d(2.0, 2.0));
  ASSERT_EQ(integrator.advance_to(3.0), IntegratorStatus::kOk);
  EXPECT_NEAR(integrator.state()[0], 2.0 * std::exp(-1.0), 2e-7);
  EXPECT_EQ(integrator.statistics().resets, 1);
}

TEST(CvodeIntegrator, FailingAndThrowingRightHandSidesAreReportedNotPropagated) {
  auto failing = [](double t, const double*, double* ydot) {
    ydot[0] = 1.0;
    return t > 0.5 ? -1 : 0;
  };
  CvodeIntegrator a(1, failing);
  a.reset(0.0, Eigen::VectorXd::Zero(1));
  EXPECT_EQ(a.advance_to(1.0), IntegratorStatus::kRhsFailure);
  EXPECT_LE(a.time(), 0.5 + 1e-9);

  auto throwing = [](double t, const double*, double* ydot) -> int {
    if (t > 0.25) throw std::runtime_error("boom");
    ydot[0] = 0.0;
    return 0;
  };
  CvodeIntegrator b(1, throwing);
  b.reset(0.0, Eigen::VectorXd::Zero(1));
  EXPECT_EQ(b.advance_to(1.0), IntegratorStatus::kRhsFailure);
  EXPECT_NE(b.message().find("boom"), std::string::npos) << b.message();

  auto exploding = [](double, const double* y, double* ydot) {
    ydot[0] = y[0] * y[0];  // blows up at t = 1
    return 0;
  };
  IntegratorOptions options;
  options.max_steps = 200;
  CvodeIntegrator c(1, exploding, options);
  c.reset(0.0, Eigen::VectorXd::Ones(1));
  const IntegratorStatus s = c.advance_to(2.0);
  EXPECT_NE(s, IntegratorStatus::kOk);
  EXPECT_LT(c.time(), 1.0 + 1e-6);
}

}  // namespace

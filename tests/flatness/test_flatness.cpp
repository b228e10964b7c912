// The exact flatness maps (docs/flatness.md (F1)-(F8), (Q1)-(Q4)) against independent checks:
// the model equations (7)-(11), time finite differences along trajectories, and Dual2 gradients
// against finite differences of the double-precision formulas.
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#include <cmath>

#include <gtest/gtest.h>

#include "flat_test_trajectories.hpp"
#include "flatquad/detail/autodiff/dual2.hpp"
#include "flatquad/flatness/brunovsky_map.hpp"
#include "flatquad/flatness/flatness_map.hpp"
#include "flatquad/model/quadrotor_model.hpp"

namespace {

using namespace flatquad;
using flatquad::testing::PolynomialTrajectory;
using namespace flatquad::state_index;

const VehicleParameters kVehicle{};  // the paper's AR-Drone

TEST(FlatnessMap, ModelEquationsReproduceTheFlatAccelerations) {
  const FlatnessMap map(kVehicle);
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const auto traj = PolynomialTrajectory::random(seed);
    for (double t = 0.0; t <= 5.0; t += 0.25) {
      const FlatJet F = traj.jet(t);
      const FlatStateInput xu = map(F);
      ASSERT_EQ(xu.status, FlatnessStatus::kOk);
      const State Xdot = quadrotor_dynamics(xu.state, xu.input, kVehicle);
      // (7)-(9) with the mapped attitude and thrust give back x'', y'', z''
      EXPECT_NEAR(Xdot[kVx], F(0, 2), 1e-12);
      EXPECT_NEAR(Xdot[kVy], F(1, 2), 1e-12);
      EXPECT_NEAR(Xdot[kVz], F(2, 2), 1e-12);
      EXPECT_NEAR(Xdot[kX], F(0, 1), 0.0);
      EXPECT_GT(xu.input[0], 0.0);
    }
  }
}

TEST(FlatnessMap, RatesAndTorquesMatchTimeDerivativesAlongTrajectories) {
  // theta'(t), phi'(t) must be the time derivatives of theta(t), phi(t); and the angular
  // accelerations that (10)-(11) produce from u2, u3 must be the time derivatives of the rates.
  const FlatnessMap map(kVehicle);
  const double h = 1e-5;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const auto traj = PolynomialTrajectory::random(seed);
    for (double t = 0.1; t <= 4.9; t += 0.4) {
      const FlatStateInput c = map(traj.jet(t));
      const FlatStateInput p = map(traj.jet(t + h));
      const FlatStateInput m = map(traj.jet(t - h));
      const State Xdot = quadrotor_dynamics(c.state, c.input, kVehicle);
      for (int i : {kTheta, kPhi, kThetaDot, kPhiDot}) {
        const double fd = (p.state[i] - m.state[i]) / (2 * h);
        EXPECT_NEAR(Xdot[i], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "state " << i << " t=" << t;
      }
    }
  }
}

TEST(FlatnessMap, BrunovskyMapInvertsTheFlatnessMap) {
  // F -> X by (F1)-(F5), then X -> (x'', x''', y'', y''') by (Q1)-(Q4) with v3 = z'', v3' = z'''.
  const FlatnessMap map(kVehicle);
  int checked = 0;
  for (unsigned seed = 1; seed <= 30; ++seed) {
    const auto traj = PolynomialTrajectory::random(seed, 5.0, 1.5);
    for (double t = 0.0; t <= 5.0; t += 0.5) {
      const FlatJet F = traj.jet(t);
      const FlatStateInput xu = map(F);
      if (xu.status != FlatnessStatus::kOk) continue;  // aggressive samples may point thrust down
      ++checked;
      FlatnessStatus status{};
      const GeneralizedState xhat =
          brunovsky_state(xu.state, F(2, 2), F(2, 3), kVehicle.gravity, &status);
      ASSERT_EQ(status, FlatnessStatus::kOk);
      GeneralizedState expected;
      expected << F(0, 0), F(0, 1), F(0, 2), F(0, 3), F(1, 0), F(1, 1), F(1, 2), F(1, 3), F(2, 0),
          F(2, 1);
      for (int i = 0; i < 10; ++i)
        EXPECT_NEAR(xhat[i], expected[i], 1e-11 * (1 + std::abs(expected[i])));
    }
  }
  EXPECT_GT(checked, 200);
}

TEST(FlatnessMap, Dual2GradientsOfTheInputMapsMatchFiniteDifferences) {
  using D = autodiff::Dual2<9>;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const auto traj = PolynomialTrajectory::random(seed);
    const FlatJet F = traj.jet(1.7);
    // inputs ordered x2 x3 x4 y2 y3 y4 z2 z3 z4
    std::array<double, 9> a{F(0, 2), F(0, 3), F(0, 4), F(1, 2), F(1, 3),
                            F(1, 4), F(2, 2), F(2, 3), F(2, 4)};
    const auto u3 = [&](const auto& v) {
      return flat::roll_torque(kVehicle, v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8]);
    };
    const auto u2 = [&](const auto& v) {
      return flat::pitch_torque(kVehicle, v[0], v[1], v[2], v[6], v[7], v[8]);
    };
    std::array<D, 9> ad;
    for (int i = 0; i < 9; ++i) ad[i] = D::variable(a[i], i);
    const D r3 = u3(ad), r2 = u2(ad);
    EXPECT_NEAR(r3.v, u3(a), 1e-15);
    for (int i = 0; i < 9; ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(a[i]));
      auto ap = a, am = a;
      ap[i] += h;
      am[i] -= h;
      EXPECT_NEAR(r3.g[i], (u3(ap) - u3(am)) / (2 * h), 1e-7);
      EXPECT_NEAR(r2.g[i], (u2(ap) - u2(am)) / (2 * h), 1e-7);
    }
  }
}

TEST(FlatnessMap, PaperSmallAngleFormulaDiffersFromTheExactPitchAcceleration) {
  // ERRATA item 2: the printed bracket of (45) is d^2/dt^2 tan(theta), not theta''. At 20 deg of
  // pitch the two differ by about 1 - cos^2(theta) = 12 %, which the exact map must not show.
  FlatJet F = FlatJet::Zero();
  const double g = kVehicle.gravity;
  F(0, 2) = g * std::tan(20.0 * M_PI / 180.0);
  F(0, 4) = 3.0;
  const double exact =
      flat::pitch_acceleration(F(0, 2), F(0, 3), F(0, 4), F(2, 2), F(2, 3), F(2, 4), g);
  const double tan_dd = F(0, 4) / g;  // bracket of (45) with v3 = v3' = v3'' = 0
  const double c = std::cos(20.0 * M_PI / 180.0);
  EXPECT_NEAR(exact, tan_dd * c * c, 1e-12);
  EXPECT_GT(std::abs(tan_dd - exact) / std::abs(exact), 0.10);
}

TEST(FlatnessMap, ReportsDomainFailuresInsteadOfNaN) {
  const FlatnessMap map(kVehicle);
  FlatJet F = FlatJet::Zero();
  F(2, 2) = -kVehicle.gravity;  // free fall: no thrust direction
  EXPECT_EQ(map(F).status, FlatnessStatus::kThrustNotUpward);
  F(2, 2) = -kVehicle.gravity - 1.0;
  const FlatStateInput down = map(F);
  EXPECT_EQ(down.status, FlatnessStatus::kThrustNotUpward);
  EXPECT_TRUE(down.state.allFinite());
  F(2, 2) = 0.0;
  F(0, 3) = std::nan("");
  EXPECT_EQ(map(F).status, FlatnessStatus::kNonFinite);

  State X = State::Zero();
  FlatnessStatus status{};
  X[kTheta] = M_PI / 2;
  brunovsky_state(X, 0.0, 0.0, kVehicle.gravity, &status);
  EXPECT_EQ(status, FlatnessStatus::kAttitudeSingular);
  X[kTheta] = 0.0;
  X[kPhi] = -M_PI / 2;
  brunovsky_state(X, 0.0, 0.0, kVehicle.gravity, &status);
  EXPECT_EQ(status, FlatnessStatus::kAttitudeSingular);
  X[kPhi] = 0.0;
  const GeneralizedState xhat = brunovsky_state(X, -20.0, 0.0, kVehicle.gravity, &status);
  EXPECT_EQ(status, FlatnessStatus::kThrustNotUpward);
  EXPECT_TRUE(xhat.allFinite());
}

}  // namespace

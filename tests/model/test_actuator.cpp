// model/actuator.hpp: the allocation (A1) against the torques of each rotor written out, its
// inverse, thrust-priority saturation, and the rotor lag (A2) against a fine numerical
// integration of its ODE, with the exact mean against quadrature.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "flatquad/model/actuator.hpp"

namespace {

using namespace flatquad;

/// The wrench of the thrusts by the rotors' positions and spins, independently of (A1)'s matrix:
/// r_i x (0, 0, f_i) about the centre of mass, drag c s_i f_i about +z; divided by l as the paper's
/// inputs are.
Wrench wrench_from_geometry(const RotorOptions& o, const RotorThrusts& f) {
  const double pi = 3.14159265358979323846;
  const double offset = o.layout == RotorLayout::kX ? pi / 4 : 0.0;
  Eigen::Vector3d tau = Eigen::Vector3d::Zero();
  double collective = 0.0, yaw = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double a = offset + i * pi / 2;
    const Eigen::Vector3d r(std::cos(a), std::sin(a), 0.0);  // arm length 1: torque / l
    tau += r.cross(Eigen::Vector3d(0, 0, f[i]));
    collective += f[i];
    yaw += o.torque_ratio * (i % 2 == 0 ? 1.0 : -1.0) * f[i];
  }
  return Wrench(collective, tau.y(), tau.x(), yaw);  // (u1, tau_y / l, tau_x / l, tau_z)
}

TEST(RotorAllocation, MatchesTheRotorGeometryAndInvertsExactly) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 3.0);
  for (const RotorLayout layout : {RotorLayout::kPlus, RotorLayout::kX}) {
    RotorOptions o;
    o.layout = layout;
    const RotorAllocation a(o);
    EXPECT_LT((a.matrix() * a.inverse() - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(),
              1e-14);
    for (int k = 0; k < 50; ++k) {
      const RotorThrusts f(u(rng), u(rng), u(rng), u(rng));
      EXPECT_LT((a.wrench(f) - wrench_from_geometry(o, f)).cwiseAbs().maxCoeff(), 1e-14);
      EXPECT_LT((a.thrusts(a.wrench(f)) - f).cwiseAbs().maxCoeff(), 1e-13);
    }
  }
  // Plus layout, the signs of (7)-(11): the rotor at -x raises theta, the one at +y raises phi.
  RotorOptions plus;
  plus.layout = RotorLayout::kPlus;
  const RotorAllocation a(plus);
  EXPECT_GT(a.wrench(RotorThrusts(0, 0, 1, 0))[1], 0.0);
  EXPECT_GT(a.wrench(RotorThrusts(0, 1, 0, 0))[2], 0.0);
}

TEST(RotorAllocation, SaturationKeepsTheCollectiveFirstThenTheTilt) {
  RotorOptions o;
  o.thrust_min = 0.1;
  o.thrust_max = 2.0;
  const RotorAllocation a(o);
  // Within the limits: untouched.
  const Wrench inside(4.0, 0.2, -0.1, 0.01);
  EXPECT_LT((a.saturated_thrusts(inside) - a.thrusts(inside)).cwiseAbs().maxCoeff(), 1e-15);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 500; ++k) {
    const Wrench w(4.0 + 4.0 * u(rng), 3.0 * u(rng), 3.0 * u(rng), 0.2 * u(rng));
    const RotorThrusts f = a.saturated_thrusts(w);
    ASSERT_TRUE(a.within_limits(f)) << f.transpose();
    const Wrench got = a.wrench(f);
    // The collective is kept whenever it is feasible at all.
    EXPECT_NEAR(got[0], std::clamp(w[0], 4 * o.thrust_min, 4 * o.thrust_max), 1e-12);
    // Pitch and roll are scaled together by one factor in [0, 1]: same direction.
    const Eigen::Vector2d want(w[1], w[2]), have(got[1], got[2]);
    if (have.norm() > 1e-9) {
      EXPECT_NEAR(want.normalized().dot(have.normalized()), 1.0, 1e-9);
      EXPECT_LE(have.norm(), want.norm() + 1e-12);
    }
  }
}

TEST(RotorLag, ExactStepAndMeanAgainstTheOde) {
  RotorOptions o;
  o.lag_up = 0.0125;
  o.lag_down = 0.025;
  const RotorThrusts f0(1.0, 2.0, 0.5, 1.5);
  const RotorThrusts c(2.0, 1.0, 0.5, 0.2);  // up, down, equal, down
  const double T = 0.03;
  // RK4 on (A2) with small steps, and the trapezoidal mean.
  const int n = 30000;
  const double h = T / n;
  RotorThrusts f = f0, integral = RotorThrusts::Zero();
  for (int k = 0; k < n; ++k) {
    const RotorThrusts k1 = rotor_rate(o, f, c);
    const RotorThrusts k2 = rotor_rate(o, f + 0.5 * h * k1, c);
    const RotorThrusts k3 = rotor_rate(o, f + 0.5 * h * k2, c);
    const RotorThrusts k4 = rotor_rate(o, f + h * k3, c);
    const RotorThrusts next = f + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4);
    integral += 0.5 * h * (f + next);
    f = next;
  }
  RotorThrusts mean;
  const RotorThrusts exact = rotor_step(o, f0, c, T, &mean);
  EXPECT_LT((exact - f).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((mean - integral / T).cwiseAbs().maxCoeff(), 1e-8);
  // The up and down constants: after one time constant 1 - 1/e of the gap is closed.
  const RotorThrusts one_up = rotor_step(o, f0, c, o.lag_up);
  EXPECT_NEAR(one_up[0], 2.0 - std::exp(-1.0), 1e-14);
  const RotorThrusts one_down = rotor_step(o, f0, c, o.lag_down);
  EXPECT_NEAR(one_down[1], 1.0 + std::exp(-1.0), 1e-14);
  // An ideal rotor is its command; a short interval's mean is the thrust itself.
  const RotorThrusts ideal = rotor_step(RotorOptions{}, f0, c, T, &mean);
  EXPECT_EQ(ideal, c);
  rotor_step(o, f0, c, 1e-9, &mean);
  EXPECT_LT((mean - f0).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(RotorOptions, InvalidValuesNameTheKey) {
  RotorOptions o;
  o.lag_up = -0.01;
  try {
    o.validate("track.plant.actuator");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("track.plant.actuator.lag_up"), std::string::npos);
  }
  o = RotorOptions{};
  o.thrust_max = 0.0;
  EXPECT_THROW(o.validate("a"), Error);
  // Reversible rotors push down: a negative lower limit is a limit like any other.
  o.thrust_min = -2.0;
  o.thrust_max = 3.0;
  EXPECT_NO_THROW(o.validate("a"));
  const RotorAllocation reversible(o);
  EXPECT_LT(reversible.saturated_thrusts(Wrench(-4.0, 0.0, 0.0, 0.0))[0], -0.99);
  o = RotorOptions{};
  o.torque_ratio = 0.0;
  EXPECT_THROW(RotorAllocation{o}, Error);
}

}  // namespace

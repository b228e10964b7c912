// The 6-DOF rigid body (model/rigid_body.hpp): hover is an equilibrium; the right-hand side
// against finite differences of a closed-form rotation; torque-free rotation conserves the world
// angular momentum and the kinetic energy to the integrator's tolerance; at psi = 0 and small
// angles and rates the Euler accelerations equal the paper's (63)-(67) with a residual that
// scales as eps^2; the Euler conversions invert each other; the inertia must be positive definite.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "flatquad/model/quadrotor_model.hpp"
#include "flatquad/model/rigid_body.hpp"
#include "flatquad/simulation/dormand_prince_integrator.hpp"

namespace {

using namespace flatquad;
namespace ri = rigid_index;
namespace si = state_index;

TEST(RigidBody, HoverIsAnEquilibrium) {
  const VehicleParameters v;
  RigidBodyOptions o;
  o.inertia_products << 1e-4, -2e-4, 3e-4;
  const RigidBodyModel model(v, o, 0.4 * v.arm_length);
  State X = State::Zero();
  X[si::kX] = 1.0;
  X[si::kZ] = 2.0;
  const RigidState s = rigid_from_paper_state(X);
  Wrench w;
  w << v.mass * v.gravity, 0.0, 0.0, 0.0;
  const RigidState ds = model.rate(s, w, Disturbance::Zero());
  EXPECT_LT(ds.norm(), 1e-15) << ds.transpose();
  EXPECT_EQ(model.yaw_torque(s, w.head<3>()), 0.0);
}

TEST(RigidBody, RhsMatchesFiniteDifferencesOfAClosedFormRotation) {
  // Spin r about the principal axis z at a fixed tilt: omega stays constant (omega x J omega = 0),
  // q(t) = q0 (x) (cos(r t / 2), 0, 0, sin(r t / 2)), and under u1 the velocity changes by
  // (u1 / M) R(t) e3 - g e3 with R(t) e3 = R0 e3 (the spin is about the thrust axis).
  const VehicleParameters v;
  const RigidBodyModel model(v, RigidBodyOptions{});
  const double r = 1.7, theta = 0.3, phi = -0.2, psi = 0.4, u1 = 6.0;
  const Eigen::Quaterniond q0(rotation_from_euler(psi, theta, phi));
  auto state_at = [&](double t) {
    const Eigen::Quaterniond qt =
        q0 * Eigen::Quaterniond(std::cos(0.5 * r * t), 0.0, 0.0, std::sin(0.5 * r * t));
    RigidState s = RigidState::Zero();
    const Eigen::Vector3d a =
        (u1 / v.mass) * (q0 * Eigen::Vector3d::UnitZ()) - v.gravity * Eigen::Vector3d::UnitZ();
    s.segment<3>(ri::kPosition) = 0.5 * a * t * t;
    s.segment<3>(ri::kVelocity) = a * t;
    s.segment<4>(ri::kQuaternion) << qt.w(), qt.x(), qt.y(), qt.z();
    s.segment<3>(ri::kRates) << 0.0, 0.0, r;
    return s;
  };
  Wrench w;
  w << u1, 0.0, 0.0, 0.0;
  const double h = 1e-5;
  for (double t : {0.0, 0.3, 1.1}) {
    const RigidState fd = (state_at(t + h) - state_at(t - h)) / (2.0 * h);
    const RigidState ds = model.rate(state_at(t), w, Disturbance::Zero());
    EXPECT_LT((fd - ds).cwiseAbs().maxCoeff(), 1e-8) << "t = " << t << "\n"
                                                     << (fd - ds).transpose();
  }
}

TEST(RigidBody, TorqueFreeRotationConservesAngularMomentumAndEnergy) {
  const VehicleParameters v;
  RigidBodyOptions o;
  o.inertia_products << 2e-4, -1e-4, 3e-4;
  const RigidBodyModel model(v, o);
  const Eigen::Matrix3d J = model.inertia();
  RigidState s0 = rigid_from_paper_state(State::Zero());
  s0.segment<3>(ri::kRates) << 3.0, -2.0, 5.0;  // tumbling about no principal axis
  auto rhs = [&](double, const double* y, double* ydot) {
    const Eigen::Map<const RigidState> s(y);
    Eigen::Map<RigidState> out(ydot);
    out = model.rate(s, Wrench::Zero(), Disturbance::Zero());
    return 0;
  };
  IntegratorOptions io;
  io.relative_tolerance = 1e-11;
  io.absolute_tolerance = 1e-13;
  DormandPrinceIntegrator integrator(13, rhs, io);
  integrator.reset(0.0, s0);
  auto momentum = [&](const RigidState& s) {
    return (rigid_attitude(s) * (J * s.segment<3>(ri::kRates))).eval();
  };
  auto energy = [&](const RigidState& s) {
    const Eigen::Vector3d w = s.segment<3>(ri::kRates);
    return 0.5 * w.dot(J * w);
  };
  const Eigen::Vector3d L0 = momentum(s0);
  const double E0 = energy(s0);
  for (double t = 0.5; t <= 5.0; t += 0.5) {
    ASSERT_EQ(integrator.advance_to(t), IntegratorStatus::kOk);
    const RigidState s = integrator.state();
    EXPECT_LT((momentum(s) - L0).norm(), 1e-8 * L0.norm()) << t;
    EXPECT_NEAR(energy(s), E0, 1e-8 * E0) << t;
    EXPECT_NEAR(s.segment<4>(ri::kQuaternion).norm(), 1.0, 1e-8) << t;
    // the body rates really change (the test is not trivial)
    if (t == 0.5) {
      EXPECT_GT((s.segment<3>(ri::kRates) - s0.segment<3>(ri::kRates)).norm(), 0.1);
    }
  }
}

// theta'' and phi'' of the rigid body (central differences along its flow) minus the paper's.
double euler_acceleration_residual(double eps, const VehicleParameters& v, double delta_l) {
  const RigidBodyModel model(v, RigidBodyOptions{}, delta_l);
  State X = State::Zero();
  X[si::kX] = 0.3;
  X[si::kVx] = 0.5;
  X[si::kVz] = -0.2;
  X[si::kTheta] = 0.8 * eps;
  X[si::kThetaDot] = -1.3 * eps;
  X[si::kPhi] = -0.6 * eps;
  X[si::kPhiDot] = 1.1 * eps;
  const RigidState s = rigid_from_paper_state(X, 0.0, 0.7 * eps);
  Wrench w;
  w << 6.0, 0.02, -0.015, 0.0;
  w[3] = model.yaw_torque(s, w.head<3>());
  Disturbance d;
  d << 0.3, -0.2, 0.1, 0.01, -0.02;
  const RigidState ds = model.rate(s, w, d);
  const double h = 1e-5;
  const State Xp = paper_state_from_rigid(s + h * ds), Xm = paper_state_from_rigid(s - h * ds);
  const double theta_dd = (Xp[si::kThetaDot] - Xm[si::kThetaDot]) / (2.0 * h);
  const double phi_dd = (Xp[si::kPhiDot] - Xm[si::kPhiDot]) / (2.0 * h);
  const State paper = quadrotor_dynamics(X, w.head<3>(), v, delta_l, d);
  // The translation is the paper's exactly at psi = 0.
  for (int i : {si::kVx, si::kVy, si::kVz}) {
    EXPECT_NEAR(ds[ri::kVelocity + i / 2], paper[i], 1e-12) << i;
  }
  return std::hypot(theta_dd - paper[si::kThetaDot], phi_dd - paper[si::kPhiDot]);
}

TEST(RigidBody, EulerAccelerationsEqualThePaperModelToSecondOrder) {
  const VehicleParameters v;
  const double delta_l = 0.4 * v.arm_length;
  double previous = euler_acceleration_residual(0.04, v, delta_l);
  EXPECT_GT(previous, 1e-5);  // the models do differ
  for (double eps : {0.02, 0.01, 0.005}) {
    const double r = euler_acceleration_residual(eps, v, delta_l);
    const double ratio = previous / r;
    EXPECT_GT(ratio, 3.5) << "eps " << eps;  // halving eps divides the residual by ~4
    EXPECT_LT(ratio, 4.5) << "eps " << eps;
    EXPECT_LT(r, 50.0 * eps * eps) << "eps " << eps;
    previous = r;
  }
}

TEST(RigidBody, EulerConversionsInvertEachOther) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const double psi = 3.1 * u(rng), theta = 1.5 * u(rng), phi = 3.1 * u(rng);
    const Eigen::Vector3d e = euler_from_rotation(rotation_from_euler(psi, theta, phi));
    EXPECT_NEAR(e[0], psi, 1e-12);
    EXPECT_NEAR(e[1], theta, 1e-12);
    EXPECT_NEAR(e[2], phi, 1e-12);
    const Eigen::Vector3d rates(u(rng), 2.0 * u(rng), 3.0 * u(rng));
    const Eigen::Vector3d omega = body_rates_from_euler_rates(theta, phi, rates);
    EXPECT_LT((euler_rates_from_body_rates(theta, phi, omega) - rates).norm(), 1e-10);
    State X;
    for (int i = 0; i < 10; ++i) X[i] = u(rng);
    X[si::kTheta] = theta;
    X[si::kPhi] = phi;
    double psi_back = 0.0, psi_dot_back = 0.0;
    const State back =
        paper_state_from_rigid(rigid_from_paper_state(X, psi, rates[0]), &psi_back, &psi_dot_back);
    EXPECT_LT((back - X).norm(), 1e-10);
    EXPECT_NEAR(psi_back, psi, 1e-12);
    EXPECT_NEAR(psi_dot_back, rates[0], 1e-10);
  }
  // psi = 0: the thrust axis is the paper's (sin th cos ph, -sin ph, cos th cos ph)
  const double th = 0.3, ph = -0.5;
  const Eigen::Vector3d axis = rotation_from_euler(0.0, th, ph) * Eigen::Vector3d::UnitZ();
  EXPECT_LT((axis - Eigen::Vector3d(std::sin(th) * std::cos(ph), -std::sin(ph),
                                    std::cos(th) * std::cos(ph)))
                .norm(),
            1e-15);
}

TEST(RigidBody, EulerRatesAreTheDerivativesOfTheAnglesAlongTheFlow) {
  // q' = 1/2 q (x) (0, omega): over +-h the attitude is q (x) exp(+-omega h / 2); the angles'
  // central differences must be the Euler rates of omega (and psi' too).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 100; ++k) {
    const double psi = 3.0 * u(rng), theta = 1.2 * u(rng), phi = 3.0 * u(rng);
    const Eigen::Vector3d omega(4.0 * u(rng), 4.0 * u(rng), 4.0 * u(rng));
    const Eigen::Quaterniond q(rotation_from_euler(psi, theta, phi));
    const double h = 1e-6;
    auto angles = [&](double dt) {
      const Eigen::Quaterniond step(Eigen::AngleAxisd(omega.norm() * dt, omega.normalized()));
      return euler_from_rotation((q * step).toRotationMatrix());
    };
    Eigen::Vector3d fd = (angles(h) - angles(-h)) / (2.0 * h);
    fd[0] = std::remainder(fd[0] * 2.0 * h, 2.0 * 3.14159265358979323846) / (2.0 * h);
    fd[2] = std::remainder(fd[2] * 2.0 * h, 2.0 * 3.14159265358979323846) / (2.0 * h);
    const Eigen::Vector3d rates = euler_rates_from_body_rates(theta, phi, omega);
    EXPECT_LT((fd - rates).norm(), 1e-6 * (1.0 + rates.norm()))
        << k << ": " << fd.transpose() << " vs " << rates.transpose();
  }
}

TEST(RigidBody, YawLoopIsTheDesignedCriticallyDampedDecay) {
  // Level attitude, diagonal J, a yaw kick: psi(t) = psi0 (1 + w t) exp(-w t) exactly.
  const VehicleParameters v;
  RigidBodyOptions o;
  o.yaw_loop.bandwidth = 8.0;
  const RigidBodyModel model(v, o);
  const double psi0 = 0.3;
  auto rhs = [&](double, const double* y, double* ydot) {
    const Eigen::Map<const RigidState> s(y);
    Wrench w;
    w << v.mass * v.gravity, 0.0, 0.0, 0.0;
    w[3] = model.yaw_torque(s, w.head<3>());
    Eigen::Map<RigidState> out(ydot);
    out = model.rate(s, w, Disturbance::Zero());
    return 0;
  };
  IntegratorOptions io;
  io.relative_tolerance = 1e-10;
  io.absolute_tolerance = 1e-12;
  DormandPrinceIntegrator integrator(13, rhs, io);
  integrator.reset(0.0, rigid_from_paper_state(State::Zero(), psi0, 0.0));
  for (double t = 0.1; t <= 2.0; t += 0.1) {
    ASSERT_EQ(integrator.advance_to(t), IntegratorStatus::kOk);
    double psi = 0.0, psi_dot = 0.0;
    const State X = paper_state_from_rigid(integrator.state(), &psi, &psi_dot);
    EXPECT_NEAR(psi, psi0 * (1.0 + 8.0 * t) * std::exp(-8.0 * t), 1e-9) << t;
    EXPECT_NEAR(psi_dot, -psi0 * 64.0 * t * std::exp(-8.0 * t), 1e-8) << t;
    EXPECT_LT(X.norm(), 1e-12);
  }
}

TEST(RigidBody, YawLoopHoldsItsDesignAtAnyAttitude) {
  // (Y1) at a large tilt with fast roll and pitch rates, commanded torques and full inertia: the
  // yaw acceleration along the model's flow (central differences of psi') is the designed one.
  const VehicleParameters v;
  RigidBodyOptions o;
  o.yaw_loop.bandwidth = 10.0;
  o.inertia_products << 0.0002, -0.0001, 0.00015;
  const RigidBodyModel model(v, o, 0.4 * v.arm_length);
  for (const double scale : {0.1, 0.5, 0.9}) {
    State X = State::Zero();
    X[si::kTheta] = -0.8 * scale;
    X[si::kPhi] = 0.7 * scale;
    X[si::kThetaDot] = -13.0 * scale;
    X[si::kPhiDot] = 20.0 * scale;
    const double psi0 = 0.2 * scale, psi_dot0 = -1.5 * scale;
    const RigidState s = rigid_from_paper_state(X, psi0, psi_dot0);
    Wrench w;
    w << 4.0, 0.7 * scale, -1.1 * scale, 0.0;
    w[3] = model.yaw_torque(s, w.head<3>());
    const RigidState ds = model.rate(s, w, Disturbance::Zero());
    const double h = 1e-6;
    double psi = 0.0, rate_p = 0.0, rate_m = 0.0;
    (void)paper_state_from_rigid(s, &psi, nullptr);
    (void)paper_state_from_rigid(s + h * ds, nullptr, &rate_p);
    (void)paper_state_from_rigid(s - h * ds, nullptr, &rate_m);
    const double psi_dd = (rate_p - rate_m) / (2.0 * h);
    EXPECT_NEAR(psi, psi0, 1e-12);
    EXPECT_NEAR(psi_dd, -20.0 * psi_dot0 - 100.0 * psi0, 1e-4 * (1.0 + std::abs(psi_dd))) << scale;
  }
}

TEST(RigidBody, InertiaMustBePositiveDefinite) {
  const VehicleParameters v;  // (0.002, 0.002, 0.004)
  RigidBodyOptions o;
  o.inertia_products << 0.0025, 0.0, 0.0;  // Ixy^2 > Ix Iy
  try {
    const RigidBodyModel model(v, o);
    FAIL() << "an indefinite inertia was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("plant.inertia_products"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("positive definite"), std::string::npos) << e.what();
  }
  o.inertia_products << 0.001, 0.0005, -0.001;
  EXPECT_NO_THROW(RigidBodyModel(v, o));
  o.yaw_loop.bandwidth = -1.0;
  EXPECT_THROW(RigidBodyModel(v, o), Error);
}

}  // namespace

// model/euler_torque_map.hpp: (E3) and (E4) invert each other, and on the rigid body of
// model/rigid_body.hpp (diagonal J, the yaw held by its loop (Y1) from psi = psi' = 0) the torques
// of (E3) produce exactly the commanded Euler accelerations theta'' = (l/Iy) u2, phi'' = (l/Ix)
// u3 at any attitude and rates; at small angles and rates both maps are the identity to second
// order.
#include <cmath>

#include <gtest/gtest.h>

#include "flatquad/model/euler_torque_map.hpp"
#include "flatquad/model/rigid_body.hpp"

namespace {

using namespace flatquad;
namespace si = flatquad::state_index;

State tilted(double scale) {
  State X = State::Zero();
  X[si::kX] = 0.4;
  X[si::kVy] = -0.7;
  X[si::kTheta] = -0.8 * scale;
  X[si::kPhi] = 0.6 * scale;
  X[si::kThetaDot] = -9.0 * scale;
  X[si::kPhiDot] = 14.0 * scale;
  return X;
}

TEST(EulerTorqueMap, TheTwoMapsInvertEachOther) {
  const VehicleParameters v;
  for (const double scale : {0.0, 0.3, 1.0}) {
    const State X = tilted(scale);
    const Input u(5.1, 0.8, -1.2);
    const Input back = to_paper_inputs(v, X, to_body_inputs(v, X, u));
    EXPECT_LT((back - u).cwiseAbs().maxCoeff(), 1e-12) << scale;
  }
}

TEST(EulerTorqueMap, TheRigidBodyFliesTheCommandedEulerAccelerations) {
  const VehicleParameters v;
  RigidBodyOptions o;
  o.yaw_loop.bandwidth = 10.0;
  const RigidBodyModel model(v, o);
  for (const double scale : {0.05, 0.5, 1.0}) {
    const State X = tilted(scale);
    const Input u(5.1, 0.8 * scale, -1.2 * scale);
    const Input b = to_body_inputs(v, X, u);
    const RigidState s = rigid_from_paper_state(X, 0.0, 0.0);
    Wrench w;
    w << b[0], b[1], b[2], 0.0;
    w[3] = model.yaw_torque(s, b);
    const RigidState ds = model.rate(s, w, Disturbance::Zero());
    const double h = 1e-6;
    const State Xp = paper_state_from_rigid(s + h * ds), Xm = paper_state_from_rigid(s - h * ds);
    const double th_dd = (Xp[si::kThetaDot] - Xm[si::kThetaDot]) / (2.0 * h);
    const double ph_dd = (Xp[si::kPhiDot] - Xm[si::kPhiDot]) / (2.0 * h);
    const double want_th = v.arm_length / v.inertia_y * u[1];
    const double want_ph = v.arm_length / v.inertia_x * u[2];
    EXPECT_NEAR(th_dd, want_th, 1e-5 * (1.0 + std::abs(want_th))) << scale;
    EXPECT_NEAR(ph_dd, want_ph, 1e-5 * (1.0 + std::abs(want_ph))) << scale;
  }
}

TEST(EulerTorqueMap, IdentityToSecondOrderAtSmallAnglesAndRates) {
  const VehicleParameters v;
  const Input u(4.9, 0.3, -0.2);
  double previous = 0.0;
  for (const double eps : {1e-1, 1e-2, 1e-3}) {
    const double dev = (to_body_inputs(v, tilted(eps), u) - u).cwiseAbs().maxCoeff();
    if (previous > 0.0) {
      // Ten times smaller angles and rates: a hundred times smaller difference.
      EXPECT_LT(dev, 0.02 * previous) << eps;
      EXPECT_GT(dev, 0.005 * previous) << eps;
    }
    previous = dev;
  }
}

}  // namespace

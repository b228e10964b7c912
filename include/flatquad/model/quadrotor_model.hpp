// The quadrotor model: nominal (paper eqs. (7)-(11)) and uncertain (eqs. (63)-(67)).
//
//   x''     = (u1/M) sin(theta) cos(phi) + d_x/M                     (7), (63)
//   y''     = -(u1/M) sin(phi)            + d_y/M                     (8), (64)
//   z''     = (u1/M) cos(theta) cos(phi) - g + d_z/M                  (9), (65)
//   theta'' = ((l + Delta_l)/Iy) u2 + (l/Iy) d_theta                  (10), (66)
//   phi''   = ((l + Delta_l)/Ix) u3 + (l/Ix) d_phi                    (11), (67)
//
// d_x, d_y, d_z are forces [N]; d_theta, d_phi enter like the torque inputs, scaled by l/I, i.e.
// they are forces at the arm [N] (ERRATA item 25). Delta_l [m] is the arm-length error.
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "flatquad/core/state.hpp"
#include "flatquad/core/vehicle.hpp"

namespace flatquad {

/// External disturbances of (63)-(67): (d_x, d_y, d_z, d_theta, d_phi).
using Disturbance = Eigen::Matrix<double, 5, 1>;

/// dX/dt of the uncertain model (63)-(67); with arm_length_error = 0 and d = 0 it is (7)-(11).
template <class DerivedX, class DerivedU, class DerivedD>
State quadrotor_dynamics(const Eigen::MatrixBase<DerivedX>& X, const Eigen::MatrixBase<DerivedU>& u,
                         const VehicleParameters& v, double arm_length_error,
                         const Eigen::MatrixBase<DerivedD>& d) {
  using namespace state_index;
  const double th = X[kTheta], ph = X[kPhi];
  const double cth = std::cos(th), sth = std::sin(th), cph = std::cos(ph), sph = std::sin(ph);
  const double a = u[0] / v.mass;
  const double l_true = v.arm_length + arm_length_error;
  State Xdot;
  Xdot[kX] = X[kVx];
  Xdot[kVx] = a * sth * cph + d[0] / v.mass;
  Xdot[kY] = X[kVy];
  Xdot[kVy] = -a * sph + d[1] / v.mass;
  Xdot[kZ] = X[kVz];
  Xdot[kVz] = a * cth * cph - v.gravity + d[2] / v.mass;
  Xdot[kTheta] = X[kThetaDot];
  Xdot[kThetaDot] = (l_true * u[1] + v.arm_length * d[3]) / v.inertia_y;
  Xdot[kPhi] = X[kPhiDot];
  Xdot[kPhiDot] = (l_true * u[2] + v.arm_length * d[4]) / v.inertia_x;
  return Xdot;
}

/// dX/dt of the nominal model (7)-(11).
template <class DerivedX, class DerivedU>
State quadrotor_dynamics(const Eigen::MatrixBase<DerivedX>& X, const Eigen::MatrixBase<DerivedU>& u,
                         const VehicleParameters& v) {
  return quadrotor_dynamics(X, u, v, 0.0, Disturbance::Zero());
}

}  // namespace flatquad

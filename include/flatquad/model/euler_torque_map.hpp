// The paper's inputs on the rigid body: the exact map between the Euler-angle accelerations the
// psi = 0 laws command and the body torques that produce them on the 6-DOF rigid body
// (model/rigid_body.hpp), with yaw held (psi' = psi'' = 0, what the yaw loop is for).
//
// The paper's model (10)-(11) takes theta'' = (l/Iy) u2 and phi'' = (l/Ix) u3: the Euler angles
// as double integrators of the torques. On the rigid body, with R = Rz(psi) Ry(theta) Rx(phi) and
// psi' = 0, the body rates are (E1)
//
//   p = phi',   q = cos(phi) theta',   r = -sin(phi) theta'
//
// and their rates (E2)
//
//   p' = phi'',   q' = cos(phi) theta'' - sin(phi) phi' theta',   r' = -sin(phi) theta'' - cos(phi)
//   phi' theta'
//
// so Euler's equations J omega' + omega x J omega = tau give the torques for the commanded
// (theta'', phi'') (E3):
//
//   tau_x = Ix phi'' + (omega x J omega)_x,   tau_y = Iy (cos(phi) theta'' - sin(phi) phi' theta')
//   + (omega x J omega)_y
//
// (J = diag(Ix, Iy, Iz), the law's nominal inertia) and, backwards, the Euler accelerations that
// given torques produce (E4):
//
//   phi'' = (tau_x - (omega x J omega)_x) / Ix,   theta'' = ((tau_y - (omega x J omega)_y) / Iy +
//   sin(phi) phi' theta') / cos(phi)
//
// In the paper's units (u2 = tau_y / l, u3 = tau_x / l, l the nominal arm length) to_body_inputs
// is (E3) and to_paper_inputs (E4); they invert each other exactly. At small angles and rates
// both are the identity to second order (tested). The yaw torque (E3) would need,
// tau_z = Iz r' + (omega x J omega)_z, is the yaw loop's to give.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "flatquad/core/state.hpp"
#include "flatquad/core/vehicle.hpp"

namespace flatquad {

namespace detail {

/// omega x J omega for J = diag(Ix, Iy, Iz).
inline Eigen::Vector3d gyroscopic(const VehicleParameters& v, const Eigen::Vector3d& w) noexcept {
  const Eigen::Vector3d Jw(v.inertia_x * w.x(), v.inertia_y * w.y(), v.inertia_z * w.z());
  return w.cross(Jw);
}

/// (E1): the body rates of the paper's state with psi' = 0.
inline Eigen::Vector3d body_rates(const State& X) noexcept {
  using namespace state_index;
  const double ph = X[kPhi];
  return Eigen::Vector3d(X[kPhiDot], std::cos(ph) * X[kThetaDot], -std::sin(ph) * X[kThetaDot]);
}

}  // namespace detail

/// (E3): the paper's inputs (u1, u2, u3) read as commanded Euler accelerations theta'' =
/// (l/Iy) u2, phi'' = (l/Ix) u3, turned into the rigid body's torque inputs (u1, tau_y / l,
/// tau_x / l) at the state X (psi' = 0).
inline Input to_body_inputs(const VehicleParameters& v, const State& X, const Input& u) noexcept {
  using namespace state_index;
  const double ph = X[kPhi], cph = std::cos(ph), sph = std::sin(ph);
  const double th_dd = v.arm_length / v.inertia_y * u[1];
  const double ph_dd = v.arm_length / v.inertia_x * u[2];
  const Eigen::Vector3d g = detail::gyroscopic(v, detail::body_rates(X));
  const double tau_x = v.inertia_x * ph_dd + g.x();
  const double tau_y = v.inertia_y * (cph * th_dd - sph * X[kPhiDot] * X[kThetaDot]) + g.y();
  return Input(u[0], tau_y / v.arm_length, tau_x / v.arm_length);
}

/// (E4): the rigid body's torque inputs (u1, tau_y / l, tau_x / l) at X as the paper's inputs,
/// i.e. (l/Iy) u2 = theta'' and (l/Ix) u3 = phi'' that they produce (psi' = psi'' = 0).
inline Input to_paper_inputs(const VehicleParameters& v, const State& X, const Input& b) noexcept {
  using namespace state_index;
  const double ph = X[kPhi], cph = std::cos(ph), sph = std::sin(ph);
  const Eigen::Vector3d g = detail::gyroscopic(v, detail::body_rates(X));
  const double tau_x = v.arm_length * b[2], tau_y = v.arm_length * b[1];
  const double ph_dd = (tau_x - g.x()) / v.inertia_x;
  const double th_dd = ((tau_y - g.y()) / v.inertia_y + sph * X[kPhiDot] * X[kThetaDot]) / cph;
  return Input(b[0], v.inertia_y / v.arm_length * th_dd, v.inertia_x / v.arm_length * ph_dd);
}

}  // namespace flatquad

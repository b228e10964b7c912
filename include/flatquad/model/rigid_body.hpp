// The 6-DOF rigid-body quadrotor: the plant beside the paper's (63)-(67) (track.plant.model:
// rigid_body), with full inertia, gyroscopic coupling and a yaw channel.
//
// State s (13): position p [m], velocity v [m/s] (world frame, z up), the unit quaternion
// q = (w, x, y, z) that rotates body vectors into the world frame, and the body rates
// omega = (p, q, r) [rad/s] about the body axes x, y, z:
//
//   p'     = v
//   v'     = (u1/M) R(q) e3 - g e3 + (d_x, d_y, d_z)/M
//   q'     = 1/2 q (x) (0, omega)
//   J omega' = tau - omega x J omega + tau_d
//
// with the body torques of the applied inputs tau = (l_true u3, l_true u2, tau_z) (l_true =
// l + Delta_l, the true arm length, as (66)-(67)) and the paper's d_theta, d_phi as forces at
// the nominal arm: tau_d = (l d_phi, l d_theta, 0). J is the full inertia tensor: the diagonal
// (Ix, Iy, Iz) of the vehicle and the products (Ixy, Ixz, Iyz) as its off-diagonal elements
// (J = [[Ix, Ixy, Ixz], [Ixy, Iy, Iyz], [Ixz, Iyz, Iz]], the tensor's entries as URDF writes
// them); it must be positive definite. The right-hand side uses q / |q| (q' keeps |q| in exact
// arithmetic; the integrator's drift never enters R), the closed loop renormalizes q at every
// integrator restart and every conversion normalizes it.
//
// The angles: R = Rz(psi) Ry(theta) Rx(phi) (ZYX), theta pitch about body y tilting the thrust
// to +x, phi roll about body x tilting it to -y: at psi = 0, R e3 = (sin th cos ph, -sin ph,
// cos th cos ph), the paper's (7)-(9). From R: theta = -asin R31, phi = atan2(R32, R33),
// psi = atan2(R21, R11). Euler rates from body rates:
//
//   phi'   = p + sin(phi) tan(theta) q + cos(phi) tan(theta) r
//   theta' = cos(phi) q - sin(phi) r
//   psi'   = (sin(phi) q + cos(phi) r) / cos(theta)
//
// and back: p = phi' - sin(theta) psi', q = cos(phi) theta' + sin(phi) cos(theta) psi',
// r = -sin(phi) theta' + cos(phi) cos(theta) psi'. At psi = 0 and small angles and rates, the
// Euler accelerations equal (63)-(67) to second order (tests/simulation/test_rigid_body.cpp).
//
// The yaw loop: the paper's laws have no yaw input; the vehicle holds psi with a critically
// damped loop on psi and psi' (YawLoopOptions) that feedback-linearizes the yaw: with the
// commanded roll and pitch torques and the current rates, tau_z is the torque that makes (Y1)
//
//   psi'' = -2 w psi' - w^2 psi
//
// exactly at any attitude: psi' = (sin(phi) q + cos(phi) r) / cos(theta), so psi'' = (sin(phi)
// (q' - (E' eta')_q) + cos(phi) (r' - (E' eta')_r)) / cos(theta) with omega' = J^-1 (tau - omega x
// J omega) affine in tau_z (E the map omega = E (phi', theta', psi'), E' its rate). At level
// attitude with diagonal J and no rates it is the PD tau_z = Iz (-2 w psi' - w^2 psi); a yaw kick
// psi0 decays as psi0 (1 + w t) exp(-w t) whatever the roll and pitch do.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "flatquad/core/error.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/core/vehicle.hpp"
#include "flatquad/model/actuator.hpp"
#include "flatquad/model/quadrotor_model.hpp"

namespace flatquad {

/// The rigid body's state: p (3), v (3), q (w, x, y, z) body-to-world, omega (3) body rates.
using RigidState = Eigen::Matrix<double, 13, 1>;

namespace rigid_index {
inline constexpr int kPosition = 0;    ///< x, y, z [m]
inline constexpr int kVelocity = 3;    ///< x', y', z' [m/s]
inline constexpr int kQuaternion = 6;  ///< w, x, y, z
inline constexpr int kRates = 10;      ///< p, q, r [rad/s]
}  // namespace rigid_index

/// The yaw hold of the rigid plant (track.plant.yaw_loop).
struct YawLoopOptions {
  /// w [rad/s]: both poles of psi'' = -2 w psi' - w^2 psi at -w; 0: no yaw loop (tau_z = 0).
  double bandwidth = 10.0;
};

/// The rigid plant's options beyond the vehicle's (track.plant with model: rigid_body).
struct RigidBodyOptions {
  /// (Ixy, Ixz, Iyz) [kg m^2]: the off-diagonal entries of J (see the header comment).
  Eigen::Vector3d inertia_products = Eigen::Vector3d::Zero();
  YawLoopOptions yaw_loop;
  double initial_yaw = 0.0;       ///< psi at the start [rad]
  double initial_yaw_rate = 0.0;  ///< psi' at the start [rad/s]
};

/// J of the vehicle's diagonal and the products.
inline Eigen::Matrix3d inertia_matrix(const VehicleParameters& v, const Eigen::Vector3d& products) {
  Eigen::Matrix3d J;
  J << v.inertia_x, products[0], products[1],  //
      products[0], v.inertia_y, products[2],   //
      products[1], products[2], v.inertia_z;
  return J;
}

/// Throws Error naming `name` (e.g. "plant") for options outside their domain: finite products
/// with J positive definite, a finite bandwidth >= 0, finite initial yaw and rate.
inline void validate_rigid_body_options(const RigidBodyOptions& o, const VehicleParameters& v,
                                        const std::string& name) {
  require(o.inertia_products.allFinite(), name + ".inertia_products: expected finite values");
  const Eigen::Matrix3d J = inertia_matrix(v, o.inertia_products);
  const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(J).eigenvalues()[0];
  require(smallest > 1e-9 * J.diagonal().maxCoeff(),
          name +
              ".inertia_products: expected products that keep the inertia tensor positive "
              "definite with vehicle.inertia, got a smallest eigenvalue of " +
              std::to_string(smallest) + " kg m^2");
  const double w = o.yaw_loop.bandwidth;
  require(std::isfinite(w) && w >= 0.0 && w <= 1e4,
          name + ".yaw_loop.bandwidth: expected a bandwidth in [0, 10000] rad/s, got " +
              std::to_string(w));
  require(std::isfinite(o.initial_yaw),
          name + ".initial_yaw: expected a finite angle, got " + std::to_string(o.initial_yaw));
  require(std::isfinite(o.initial_yaw_rate), name +
                                                 ".initial_yaw_rate: expected a finite rate, got " +
                                                 std::to_string(o.initial_yaw_rate));
}

/// ZYX Euler angles (psi, theta, phi) of a rotation matrix (header comment).
inline Eigen::Vector3d euler_from_rotation(const Eigen::Matrix3d& R) noexcept {
  const double s = std::max(-1.0, std::min(1.0, R(2, 0)));
  return {std::atan2(R(1, 0), R(0, 0)), -std::asin(s), std::atan2(R(2, 1), R(2, 2))};
}

/// R = Rz(psi) Ry(theta) Rx(phi).
inline Eigen::Matrix3d rotation_from_euler(double psi, double theta, double phi) noexcept {
  return (Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

/// (psi', theta', phi') of the body rates omega = (p, q, r) at the angles (theta, phi).
inline Eigen::Vector3d euler_rates_from_body_rates(double theta, double phi,
                                                   const Eigen::Vector3d& w) noexcept {
  const double sph = std::sin(phi), cph = std::cos(phi), tth = std::tan(theta);
  return {(sph * w[1] + cph * w[2]) / std::cos(theta), cph * w[1] - sph * w[2],
          w[0] + sph * tth * w[1] + cph * tth * w[2]};
}

/// omega = (p, q, r) of the Euler rates (psi', theta', phi') at the angles (theta, phi).
inline Eigen::Vector3d body_rates_from_euler_rates(double theta, double phi,
                                                   const Eigen::Vector3d& rates) noexcept {
  const double sph = std::sin(phi), cph = std::cos(phi);
  const double sth = std::sin(theta), cth = std::cos(theta);
  return {rates[2] - sth * rates[0], cph * rates[1] + sph * cth * rates[0],
          -sph * rates[1] + cph * cth * rates[0]};
}

/// The unit quaternion of a state (normalized; identity if it is zero).
inline Eigen::Quaterniond rigid_attitude(const RigidState& s) noexcept {
  using namespace rigid_index;
  Eigen::Quaterniond q(s[kQuaternion], s[kQuaternion + 1], s[kQuaternion + 2], s[kQuaternion + 3]);
  const double n = q.norm();
  if (!(n > 0.0)) return Eigen::Quaterniond::Identity();
  q.coeffs() /= n;
  return q;
}

/// The rigid state of the paper's state X with the yaw psi and yaw rate psi'.
inline RigidState rigid_from_paper_state(const State& X, double psi = 0.0,
                                         double psi_dot = 0.0) noexcept {
  using namespace state_index;
  using namespace rigid_index;
  RigidState s;
  s.segment<3>(kPosition) << X[kX], X[kY], X[kZ];
  s.segment<3>(kVelocity) << X[kVx], X[kVy], X[kVz];
  const Eigen::Quaterniond q(rotation_from_euler(psi, X[kTheta], X[kPhi]));
  s.segment<4>(kQuaternion) << q.w(), q.x(), q.y(), q.z();
  s.segment<3>(kRates) = body_rates_from_euler_rates(
      X[kTheta], X[kPhi], Eigen::Vector3d(psi_dot, X[kThetaDot], X[kPhiDot]));
  return s;
}

/// The paper's 10-state [x, x', y, y', z, z', theta, theta', phi, phi'] of a rigid state; psi and
/// psi' (optional) receive the yaw and its rate.
inline State paper_state_from_rigid(const RigidState& s, double* psi = nullptr,
                                    double* psi_dot = nullptr) noexcept {
  using namespace state_index;
  using namespace rigid_index;
  const Eigen::Vector3d e = euler_from_rotation(rigid_attitude(s).toRotationMatrix());
  const Eigen::Vector3d rates = euler_rates_from_body_rates(e[1], e[2], s.segment<3>(kRates));
  State X;
  X << s[kPosition], s[kVelocity], s[kPosition + 1], s[kVelocity + 1], s[kPosition + 2],
      s[kVelocity + 2], e[1], rates[1], e[2], rates[2];
  if (psi) *psi = e[0];
  if (psi_dot) *psi_dot = rates[0];
  return X;
}

/// The yaw loop's torque tau_z [N m] at (psi, psi') for the yaw inertia Iz.
inline double yaw_hold_torque(const YawLoopOptions& o, double inertia_z, double psi,
                              double psi_dot) noexcept {
  const double w = o.bandwidth;
  if (!(w > 0.0)) return 0.0;
  return inertia_z * (-2.0 * w * psi_dot - w * w * psi);
}

/// The rigid body of a vehicle: the right-hand side with J and J^-1 computed once.
class RigidBodyModel {
 public:
  /// `delta_l` is Delta_l [m] of (66)-(67) (true arm length l + delta_l). Throws Error for an
  /// inertia that is not positive definite.
  RigidBodyModel(const VehicleParameters& vehicle, const RigidBodyOptions& options,
                 double delta_l = 0.0)
      : vehicle_(vehicle), options_(options), delta_l_(delta_l) {
    validate_rigid_body_options(options, vehicle, "plant");
    J_ = inertia_matrix(vehicle, options.inertia_products);
    J_inverse_ = J_.llt().solve(Eigen::Matrix3d::Identity());
  }

  const Eigen::Matrix3d& inertia() const { return J_; }
  const RigidBodyOptions& options() const { return options_; }

  /// The body torques (tau_x, tau_y, tau_z) [N m] of the applied inputs w = (u1, u2, u3, tau_z)
  /// and the disturbance d.
  Eigen::Vector3d torque(const Wrench& w, const Disturbance& d) const noexcept {
    const double l_true = vehicle_.arm_length + delta_l_;
    const double l = vehicle_.arm_length;
    return {l_true * w[2] + l * d[4], l_true * w[1] + l * d[3], w[3]};
  }

  /// ds/dt under the applied inputs w = (u1 [N], u2 [N], u3 [N], tau_z [N m]) and d.
  RigidState rate(const RigidState& s, const Wrench& w, const Disturbance& d) const noexcept {
    using namespace rigid_index;
    const Eigen::Quaterniond q = rigid_attitude(s);
    const Eigen::Vector3d omega = s.segment<3>(kRates);
    RigidState ds;
    ds.segment<3>(kPosition) = s.segment<3>(kVelocity);
    const Eigen::Vector3d thrust_axis = q * Eigen::Vector3d::UnitZ();
    ds.segment<3>(kVelocity) = (w[0] / vehicle_.mass) * thrust_axis + d.head<3>() / vehicle_.mass;
    ds[kVelocity + 2] -= vehicle_.gravity;
    // q' = 1/2 q (x) (0, omega), on the stored (not normalized) q.
    const double qw = s[kQuaternion], qx = s[kQuaternion + 1], qy = s[kQuaternion + 2],
                 qz = s[kQuaternion + 3];
    ds[kQuaternion] = 0.5 * (-qx * omega[0] - qy * omega[1] - qz * omega[2]);
    ds[kQuaternion + 1] = 0.5 * (qw * omega[0] + qy * omega[2] - qz * omega[1]);
    ds[kQuaternion + 2] = 0.5 * (qw * omega[1] + qz * omega[0] - qx * omega[2]);
    ds[kQuaternion + 3] = 0.5 * (qw * omega[2] + qx * omega[1] - qy * omega[0]);
    ds.segment<3>(kRates) = J_inverse_ * (torque(w, d) - omega.cross(J_ * omega));
    return ds;
  }

  /// The yaw loop's tau_z (Y1) at the rigid state s with the commanded inputs (u1, u2, u3) (their
  /// roll and pitch torques, with the true arm length, as they will act).
  double yaw_torque(const RigidState& s, const Eigen::Vector3d& u) const noexcept {
    using namespace rigid_index;
    const double w = options_.yaw_loop.bandwidth;
    if (!(w > 0.0)) return 0.0;
    const Eigen::Vector3d e = euler_from_rotation(rigid_attitude(s).toRotationMatrix());
    const double th = e[1], ph = e[2];
    const Eigen::Vector3d omega = s.segment<3>(kRates);
    const Eigen::Vector3d rates = euler_rates_from_body_rates(th, ph, omega);  // psi', th', ph'
    const double psi = e[0], psi_d = rates[0], th_d = rates[1], ph_d = rates[2];
    const double sph = std::sin(ph), cph = std::cos(ph), sth = std::sin(th), cth = std::cos(th);
    if (!(std::abs(cth) > 1e-6)) return 0.0;
    // (E' eta')_q and _r of omega' = E eta'' + E' eta'.
    const double eq = -sph * ph_d * th_d + (cph * cth * ph_d - sph * sth * th_d) * psi_d;
    const double er = -cph * ph_d * th_d + (-sph * cth * ph_d - cph * sth * th_d) * psi_d;
    const double l_true = vehicle_.arm_length + delta_l_;
    const Eigen::Vector3d tau_xy(l_true * u[2], l_true * u[1], 0.0);
    const Eigen::Vector3d base = J_inverse_ * (tau_xy - omega.cross(J_ * omega));
    const Eigen::Vector3d per_tau_z = J_inverse_.col(2);
    const double a = (sph * (base[1] - eq) + cph * (base[2] - er)) / cth;
    const double b = (sph * per_tau_z[1] + cph * per_tau_z[2]) / cth;
    const double psi_dd = -2.0 * w * psi_d - w * w * psi;
    return std::abs(b) > 0.0 ? (psi_dd - a) / b : 0.0;
  }

 private:
  VehicleParameters vehicle_;
  RigidBodyOptions options_;
  double delta_l_ = 0.0;
  Eigen::Matrix3d J_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d J_inverse_ = Eigen::Matrix3d::Identity();
};

}  // namespace flatquad

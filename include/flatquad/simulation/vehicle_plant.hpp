// The closed loop's plant (closed_loop.hpp): the paper's model (63)-(67) or the 6-DOF rigid body
// (model/rigid_body.hpp), with ideal inputs or with rotors (model/actuator.hpp).
//
// Its part of the loop's ODE state y: [plant (10 paper | 13 rigid), the three effort integrals,
// the rotor thrusts (4 when an actuator with lag is configured, else none)]; the loop's own states
// (the observer's) follow. The paper's plant with ideal inputs is 10 + 3 states, computed exactly
// as before the rigid body and the rotors existed.
//
// The command: the controller's (u1, u2, u3) and tau_z (the rigid body's yaw loop on the given
// plant state; 0 on the paper's plant). Ideal inputs: the command acts. Rotors: the command is
// allocated (RotorAllocation::thrusts) and each rotor command clamped to [thrust_min, thrust_max]
// (RotorAllocation::clamped); the rotor thrusts follow (A2), where a rotor whose current time
// constant is 0 gives its command at once; their wrench (RotorAllocation::wrench) acts, the torques
// with the true arm length as (66)-(67).
#pragma once

#include <optional>

#include <Eigen/Core>

#include "flatquad/core/state.hpp"
#include "flatquad/core/vehicle.hpp"
#include "flatquad/model/actuator.hpp"
#include "flatquad/model/quadrotor_model.hpp"
#include "flatquad/model/rigid_body.hpp"
#include "flatquad/simulation/plant_options.hpp"

namespace flatquad::detail {

class VehiclePlant {
 public:
  static constexpr int kMaxStates = 13;
  /// A plant state (the first dimension() entries used).
  using Vector = Eigen::Matrix<double, kMaxStates, 1>;

  /// Throws Error for invalid rotor or rigid-body options.
  VehiclePlant(const VehicleParameters& vehicle, const PlantOptions& plant)
      : vehicle_(vehicle),
        rigid_(plant.model == PlantModel::kRigidBody),
        has_actuator_(plant.has_actuator),
        delta_l_(plant.arm_length_error * vehicle.arm_length) {
    if (rigid_) {
      rigid_model_.emplace(vehicle, plant.rigid_body, delta_l_);
      initial_yaw_ = plant.rigid_body.initial_yaw;
      initial_yaw_rate_ = plant.rigid_body.initial_yaw_rate;
    }
    if (has_actuator_) allocation_ = RotorAllocation(plant.actuator, "plant.actuator");
  }

  bool rigid() const { return rigid_; }
  bool has_actuator() const { return has_actuator_; }
  const RotorAllocation& allocation() const { return allocation_; }
  int dimension() const { return rigid_ ? 13 : 10; }
  int effort_index() const { return dimension(); }
  int rotor_index() const { return dimension() + 3; }
  int rotor_states() const { return has_actuator_ && allocation_.options().has_lag() ? 4 : 0; }
  /// The plant's share of the ODE: plant, effort, rotors.
  int states() const { return rotor_index() + rotor_states(); }

  bool finite(const double* y) const {
    return Eigen::Map<const Eigen::VectorXd>(y, dimension()).allFinite();
  }
  /// The paper's state [x, x', y, y', z, z', theta, theta', phi, phi'] of the plant state y; on
  /// the rigid body psi and psi' (optional) receive the yaw and its rate (else 0).
  State paper_state(const double* y, double* psi = nullptr, double* psi_dot = nullptr) const {
    if (!rigid_) {
      if (psi) *psi = 0.0;
      if (psi_dot) *psi_dot = 0.0;
      return Eigen::Map<const State>(y);
    }
    return paper_state_from_rigid(Eigen::Map<const RigidState>(y), psi, psi_dot);
  }
  Vector copy(const double* y) const {
    Vector v = Vector::Zero();
    v.head(dimension()) = Eigen::Map<const Eigen::VectorXd>(y, dimension());
    return v;
  }
  /// The plant state of the paper's initial state X0 (rigid: psi and psi' from the options).
  void initial_state(const State& X0, double* y) const {
    if (!rigid_) {
      Eigen::Map<State> plant(y);
      plant = X0;
    } else {
      Eigen::Map<RigidState> plant(y);
      plant = rigid_from_paper_state(X0, initial_yaw_, initial_yaw_rate_);
    }
  }
  /// Rigid body: q / |q| in place (at integrator restarts).
  void normalize(double* y) const {
    if (!rigid_) return;
    Eigen::Map<Eigen::Vector4d> q(y + rigid_index::kQuaternion);
    const double n = q.norm();
    if (n > 0.0) q /= n;
  }

  /// The command (u1, u2, u3, tau_z) of the controller's inputs, tau_z by the yaw loop at the
  /// plant state y (rigid body; 0 on the paper's plant).
  Wrench command(const Input& u, const double* y) const {
    Wrench w;
    w.head<3>() = u;
    w[3] = rigid_ ? rigid_model_->yaw_torque(Eigen::Map<const RigidState>(y), u) : 0.0;
    return w;
  }
  /// The rotor commands of a command: allocated, each clamped to its limits.
  RotorThrusts rotor_command(const Wrench& w) const {
    return allocation_.clamped(allocation_.thrusts(w));
  }
  /// The rotor thrusts acting under the rotor commands c with the rotor states (rotor_states()
  /// entries, or nullptr without lag): a rotor whose current time constant is 0 gives c.
  RotorThrusts rotor_thrusts(const RotorThrusts& c, const double* rotors) const {
    if (rotor_states() == 0 || !rotors) return c;
    const Eigen::Map<const RotorThrusts> f(rotors);
    RotorThrusts out;
    for (int i = 0; i < 4; ++i) {
      out[i] = rotor_time_constant(allocation_.options(), f[i], c[i]) > 0.0 ? f[i] : c[i];
    }
    return out;
  }
  /// Sets the rotor states whose time constant under the new commands c is 0 to c (a held
  /// command: exact).
  void snap_rotors(const RotorThrusts& c, double* rotors) const {
    if (rotor_states() == 0) return;
    Eigen::Map<RotorThrusts> f(rotors);
    f = rotor_thrusts(c, rotors);
  }
  /// The applied wrench of the command w (ideal inputs: w itself); f (optional) receives the
  /// rotor thrusts.
  Wrench applied(const Wrench& w, const double* rotors, RotorThrusts* f = nullptr) const {
    if (!has_actuator_) return w;
    const RotorThrusts thrusts = rotor_thrusts(rotor_command(w), rotors);
    if (f) *f = thrusts;
    return allocation_.wrench(thrusts);
  }
  /// The rotor states' derivatives under the command w.
  void rotor_rate(const Wrench& w, const double* rotors, double* rate) const {
    Eigen::Map<RotorThrusts> out(rate);
    out = flatquad::rotor_rate(allocation_.options(), Eigen::Map<const RotorThrusts>(rotors),
                               rotor_command(w));
  }
  /// The plant's derivative (dimension() entries) at y (paper state X) under the applied wrench
  /// a and the disturbance d; false when it is not finite.
  bool rate(const double* y, const State& X, const Wrench& a, const Disturbance& d,
            double* ydot) const {
    if (!rigid_) {
      const Input u = a.head<3>();
      const State Xdot = quadrotor_dynamics(X, u, vehicle_, delta_l_, d);
      if (!Xdot.allFinite()) return false;
      for (int i = 0; i < 10; ++i) ydot[i] = Xdot[i];
      return true;
    }
    const RigidState ds = rigid_model_->rate(Eigen::Map<const RigidState>(y), a, d);
    if (!ds.allFinite()) return false;
    Eigen::Map<RigidState> out(ydot);
    out = ds;
    return true;
  }

 private:
  VehicleParameters vehicle_;
  bool rigid_ = false;
  bool has_actuator_ = false;
  double delta_l_ = 0.0;
  double initial_yaw_ = 0.0;
  double initial_yaw_rate_ = 0.0;
  std::optional<RigidBodyModel> rigid_model_;
  RotorAllocation allocation_;
};

}  // namespace flatquad::detail

// The uncertain plant (paper eqs. (63)-(67), or the 6-DOF rigid body of model/rigid_body.hpp),
// its rotors and delays, and the closed-loop experiment of Sec. 7.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <utility>

#include "flatquad/core/error.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/core/vehicle.hpp"
#include "flatquad/model/actuator.hpp"
#include "flatquad/model/quadrotor_model.hpp"
#include "flatquad/model/rigid_body.hpp"
#include "flatquad/simulation/cvode_integrator.hpp"

namespace flatquad {

/// Seeded Gaussian measurement noise: the controller sees X + n, the plant evolves cleanly.
struct NoiseOptions {
  double position = 0.0;  ///< std. dev. of x, y, z [m]
  double velocity = 0.0;  ///< of x', y', z' [m/s]
  double attitude = 0.0;  ///< of theta, phi [rad]
  double rates = 0.0;     ///< of theta', phi' [rad/s]
  unsigned seed = 1;
  /// Noise is held between samples at this rate [Hz]; 0 means the control rate in sampled mode
  /// and 1000 Hz in continuous mode (a noise that changes at every right-hand-side call would
  /// make the ODE non-deterministic).
  double rate = 0.0;
  bool enabled() const { return position > 0 || velocity > 0 || attitude > 0 || rates > 0; }
};

/// The equations of motion of the plant (track.plant.model).
enum class PlantModel {
  kPaper,      ///< the paper's psi = 0 model (63)-(67), 10 states (the default)
  kRigidBody,  ///< the 6-DOF rigid body of model/rigid_body.hpp, 13 states, with a yaw loop
};

inline const char* to_string(PlantModel m) {
  return m == PlantModel::kPaper ? "paper" : "rigid_body";
}

struct PlantOptions {
  /// Delta_l / l of (66)-(67): the true arm length is l (1 + arm_length_error); the controller
  /// knows only the nominal l.
  double arm_length_error = 0.0;
  /// (d_x, d_y, d_z, d_theta, d_phi)(t) of (63)-(67); empty means no disturbance.
  std::function<Disturbance(double)> disturbance;
  NoiseOptions noise;
  /// Added to the reference's initial state to give the plant's initial state.
  State initial_offset = State::Zero();
  /// kPaper: every output as without these options, bit for bit.
  PlantModel model = PlantModel::kPaper;
  /// model == kRigidBody only: inertia products, yaw loop, initial yaw.
  RigidBodyOptions rigid_body;
  /// The rotors (track.plant.actuator) when has_actuator; otherwise the controller's inputs act
  /// as commanded (the paper's ideal inputs). With them, the command (u1, u2, u3, tau_z) is
  /// allocated to rotor commands (RotorAllocation::thrusts), each clamped to its limits, the
  /// rotor thrusts follow (A2) and their wrench acts on the plant.
  bool has_actuator = false;
  RotorOptions actuator;
  /// Sampled loop only [s]: the controller at the tick t_k receives the state at
  /// t_k - measurement_delay (plus the noise drawn for t_k); before the start it is the initial
  /// state.
  double measurement_delay = 0.0;
  /// Sampled loop only [s]: the command of the tick t_k acts from t_k + input_delay; before the
  /// first one arrives the first command acts.
  double input_delay = 0.0;
};

/// The ODE solver of the sampled loop (control_rate > 0); the continuous loop always uses CVODE.
enum class SampledIntegrator {
  kDormandPrince,  ///< explicit RK 5(4) (dormand_prince_integrator.hpp): restarts for free
  kCvode,          ///< CVODE BDF, reinitialized at every sample
};

struct SimulationOptions {
  IntegratorOptions integrator;  ///< defaults rtol 1e-8, atol 1e-10
  double output_rate = 100.0;    ///< samples per second in the output [Hz]
  double control_rate = 0.0;     ///< 0: continuous (controller inside the ODE); > 0: ZOH [Hz]
  double duration = 0.0;         ///< 0: the reference trajectory's duration [s]
  /// The run stops as diverged when the 3-D position error exceeds this [m]; 0 disables.
  double divergence_limit = 100.0;
  /// Sampled loop only: between samples the plant under the held input is not stiff, and the
  /// input jumps at every sample, where a one-step method loses nothing (docs/performance.md).
  SampledIntegrator sampled_integrator = SampledIntegrator::kDormandPrince;
  /// A hover before the mission [s]: the run starts this long before the reference's t0, the
  /// vehicle at rest at the reference's initial position and the controller holding it there
  /// (zero reference derivatives) under the same plant, disturbance and noise, as a vehicle that
  /// took off and waited; at t0 the reference starts. Samples and metrics cover [t0, end] only.
  /// 0: the run starts at t0 with the vehicle on the reference's initial state (the paper's).
  double hover_before = 0.0;
};

/// Throws Error for options outside their domain.
inline void validate_simulation_options(const PlantOptions& plant, const SimulationOptions& sim) {
  require(std::isfinite(plant.arm_length_error) && plant.arm_length_error > -1.0,
          "plant.arm_length_error: expected a finite value > -1, got " +
              std::to_string(plant.arm_length_error));
  require(plant.initial_offset.allFinite(), "plant.initial_offset: expected finite values");
  const NoiseOptions& n = plant.noise;
  for (double s : {n.position, n.velocity, n.attitude, n.rates}) {
    require(std::isfinite(s) && s >= 0.0,
            "plant.noise: expected finite standard deviations >= 0, got " + std::to_string(s));
  }
  require(std::isfinite(n.rate) && n.rate >= 0.0,
          "plant.noise.rate: expected a rate >= 0 Hz, got " + std::to_string(n.rate));
  require(std::isfinite(sim.output_rate) && sim.output_rate > 0.0,
          "integrator.output_rate: expected a rate > 0 Hz, got " + std::to_string(sim.output_rate));
  require(std::isfinite(sim.control_rate) && sim.control_rate >= 0.0,
          "integrator.control_rate: expected 0 (continuous) or a rate > 0 Hz, got " +
              std::to_string(sim.control_rate));
  require(std::isfinite(sim.duration) && sim.duration >= 0.0,
          "duration: expected a duration >= 0 s, got " + std::to_string(sim.duration));
  require(std::isfinite(sim.hover_before) && sim.hover_before >= 0.0,
          "hover_before: expected a duration >= 0 s, got " + std::to_string(sim.hover_before));
  require(std::isfinite(sim.divergence_limit) && sim.divergence_limit >= 0.0,
          "divergence_limit: expected a limit >= 0 m, got " + std::to_string(sim.divergence_limit));
  const bool sampled = sim.control_rate > 0.0;
  for (const auto& [value, key] : {std::pair{plant.measurement_delay, "measurement_delay"},
                                   std::pair{plant.input_delay, "input_delay"}}) {
    require(std::isfinite(value) && value >= 0.0 && value <= 10.0,
            std::string("plant.") + key + ": expected a delay in [0, 10] s, got " +
                std::to_string(value));
    require(value == 0.0 || sampled,
            std::string("plant.") + key +
                ": a delay needs the sampled loop (integrator.control_rate > 0), got the "
                "continuous one (the controller inside the right-hand side has no ticks)");
  }
  require(plant.model == PlantModel::kPaper || plant.model == PlantModel::kRigidBody,
          "plant.model: expected paper or rigid_body");
  if (plant.has_actuator) {
    const RotorOptions& a = plant.actuator;
    a.validate("plant.actuator");
    require(sampled || (a.lag_up > 0.0) == (a.lag_down > 0.0),
            "plant.actuator.lag_down: one time constant 0 and the other > 0 needs the sampled "
            "loop (integrator.control_rate > 0): in the continuous loop give both or neither");
  }
}

/// The checks that need the vehicle (the rigid body's inertia); throws Error naming the key.
inline void validate_plant_options(const PlantOptions& plant, const VehicleParameters& vehicle) {
  if (plant.model == PlantModel::kRigidBody) {
    validate_rigid_body_options(plant.rigid_body, vehicle, "plant");
  }
}

}  // namespace flatquad

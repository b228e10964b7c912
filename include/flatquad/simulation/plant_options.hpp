// The uncertain plant (paper eqs. (63)-(67)) and the closed-loop experiment of Sec. 7.
#pragma once

#include <functional>

#include "flatquad/core/state.hpp"
#include "flatquad/model/quadrotor_model.hpp"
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

struct PlantOptions {
  /// Delta_l / l of (66)-(67): the true arm length is l (1 + arm_length_error); the controller
  /// knows only the nominal l.
  double arm_length_error = 0.0;
  /// (d_x, d_y, d_z, d_theta, d_phi)(t) of (63)-(67); empty means no disturbance.
  std::function<Disturbance(double)> disturbance;
  NoiseOptions noise;
  /// Added to the reference's initial state to give the plant's initial state.
  State initial_offset = State::Zero();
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

}  // namespace flatquad

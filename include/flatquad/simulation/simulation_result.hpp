// What the closed loop (closed_loop.hpp) returns: status, output samples, metrics; the pre-drawn
// measurement noise.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "flatquad/control/control_status.hpp"
#include "flatquad/core/error.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/core/vehicle.hpp"
#include "flatquad/model/actuator.hpp"
#include "flatquad/model/rigid_body.hpp"
#include "flatquad/simulation/cvode_integrator.hpp"
#include "flatquad/simulation/plant_options.hpp"

namespace flatquad {

enum class SimulationStatus {
  kOk = 0,
  kControllerFailure,   ///< a domain guard of the controller (see control_status)
  kIntegratorFailure,   ///< CVODE failed (see integrator_status and message)
  kDisturbanceFailure,  ///< d(t) threw or was non-finite
  kDiverged,            ///< position error above SimulationOptions::divergence_limit
};

inline const char* to_string(SimulationStatus s) {
  switch (s) {
    case SimulationStatus::kOk:
      return "ok";
    case SimulationStatus::kControllerFailure:
      return "controller domain guard";
    case SimulationStatus::kIntegratorFailure:
      return "integrator failure";
    case SimulationStatus::kDisturbanceFailure:
      return "disturbance evaluation failed";
    case SimulationStatus::kDiverged:
      return "diverged";
  }
  return "unknown";
}

/// One output sample (the columns of track_<name>.csv).
struct TrackingSample {
  double t = 0.0;                                                ///< [s]
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();           ///< F_d(t) [m]
  Eigen::Vector3d reference_velocity = Eigen::Vector3d::Zero();  ///< F_d'(t) [m/s]
  State state = State::Zero();                                   ///< true plant state
  Input input = Input::Zero();  ///< inputs acting at t (continuous: the controller at t)
  Eigen::Vector3d error = Eigen::Vector3d::Zero();  ///< (x, y, z) - F_d [m]
  /// fb_dob, ff_dob: the estimate the controller used at t (continuous: at t; sampled: at the
  /// last sample), (w_x, w_y, w_z) [m/s^2] and (w_theta, w_phi) [rad/s^2]; zero otherwise.
  Eigen::Matrix<double, 5, 1> estimate = Eigen::Matrix<double, 5, 1>::Zero();
  /// With an actuator (SimulationResult::actuator): the command (u1, u2, u3) the rotors receive at
  /// t (after the input delay; `input` is what they apply) and the four rotor thrusts [N].
  Input command = Input::Zero();
  RotorThrusts rotor_thrusts = RotorThrusts::Zero();
  /// On the rigid plant (SimulationResult::rigid_body): yaw psi [rad] and its rate psi' [rad/s].
  double psi = 0.0;
  double psi_dot = 0.0;
};

/// Metrics over the output samples.
struct TrackingMetrics {
  Eigen::Vector3d rms_error = Eigen::Vector3d::Zero();       ///< per axis [m]
  Eigen::Vector3d max_abs_error = Eigen::Vector3d::Zero();   ///< per axis [m]
  double rms_error_3d = 0.0;                                 ///< sqrt(mean |e|^2) [m]
  double max_error_3d = 0.0;                                 ///< max |e| [m]
  double rms_velocity_error = 0.0;                           ///< sqrt(mean |v - v_d|^2) [m/s]
  Input max_abs_input = Input::Zero();                       ///< max |u_i| [N, N m, N m]
  Eigen::Vector3d control_effort = Eigen::Vector3d::Zero();  ///< integral u_i^2 dt [N^2 s, ...]
  double control_effort_total = 0.0;                         ///< sum of the three
};

struct SimulationResult {
  SimulationStatus status = SimulationStatus::kOk;
  ControlStatus control_status = ControlStatus::kOk;           ///< cause when a guard stopped it
  IntegratorStatus integrator_status = IntegratorStatus::kOk;  ///< CVODE's status
  std::string message;    ///< the cause in words (empty when ok)
  double end_time = 0.0;  ///< where the simulation ended [s]
  double failure_time = std::numeric_limits<double>::quiet_NaN();  ///< NaN when ok
  State failure_state = State::Zero();  ///< last valid plant state at failure_time
  IntegratorStatistics statistics;
  long controller_calls = 0;
  std::vector<TrackingSample> samples;
  TrackingMetrics metrics;
  bool rigid_body = false;  ///< the plant was the rigid body: samples carry psi, psi'
  bool actuator = false;    ///< the plant had rotors: samples carry command and rotor thrusts
  bool ok() const { return status == SimulationStatus::kOk; }
};

namespace detail {

/// Pre-drawn measurement noise, one State per hold interval.
class NoiseTable {
 public:
  NoiseTable(const NoiseOptions& options, double t0, double t_end, double rate)
      : t0_(t0), rate_(rate) {
    if (!options.enabled()) return;
    const double span = std::max(t_end - t0, 0.0) * rate;
    require(span < 5e7, "plant.noise.rate: too many noise samples (" + std::to_string(span) + ")");
    const std::size_t count = static_cast<std::size_t>(std::ceil(span)) + 2;
    std::mt19937_64 rng(options.seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    const std::array<double, 10> sd{
        options.position, options.velocity, options.position, options.velocity, options.position,
        options.velocity, options.attitude, options.rates,    options.attitude, options.rates};
    values_.resize(count);
    for (State& n : values_) {
      for (int i = 0; i < 10; ++i) n[i] = sd[static_cast<std::size_t>(i)] * normal(rng);
    }
  }
  bool enabled() const { return !values_.empty(); }
  double rate() const { return rate_; }
  /// Index of the hold interval that contains t.
  std::size_t index(double t) const {
    const double k = std::floor((t - t0_) * rate_ + 1e-9);
    if (!(k > 0.0)) return 0;
    return std::min(static_cast<std::size_t>(k), values_.size() - 1);
  }
  const State& at(std::size_t k) const { return values_[std::min(k, values_.size() - 1)]; }

 private:
  double t0_;
  double rate_;
  std::vector<State> values_;
};

inline TrackingMetrics compute_metrics(const std::vector<TrackingSample>& samples,
                                       const Eigen::Vector3d& effort) {
  TrackingMetrics m;
  m.control_effort = effort;
  m.control_effort_total = effort.sum();
  if (samples.empty()) return m;
  Eigen::Vector3d sq = Eigen::Vector3d::Zero();
  double sq3 = 0.0, sqv = 0.0;
  using namespace state_index;
  for (const TrackingSample& s : samples) {
    sq += s.error.cwiseAbs2();
    sq3 += s.error.squaredNorm();
    const Eigen::Vector3d v(s.state[kVx], s.state[kVy], s.state[kVz]);
    sqv += (v - s.reference_velocity).squaredNorm();
    m.max_abs_error = m.max_abs_error.cwiseMax(s.error.cwiseAbs());
    m.max_error_3d = std::max(m.max_error_3d, s.error.norm());
    m.max_abs_input = m.max_abs_input.cwiseMax(s.input.cwiseAbs());
  }
  const double n = static_cast<double>(samples.size());
  m.rms_error = (sq / n).cwiseSqrt();
  m.rms_error_3d = std::sqrt(sq3 / n);
  m.rms_velocity_error = std::sqrt(sqv / n);
  return m;
}

}  // namespace detail

}  // namespace flatquad

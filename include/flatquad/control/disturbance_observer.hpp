// The disturbance observer of the fb_dob and ff_dob controllers: five extended-state channels
// (extended_state_observer.hpp) on the flat chains of the uncertain model (63)-(67),
//
//   x''     = b_x + w_x,   b_x = (u1/M) sin(theta) cos(phi)                  (63)
//   y''     = b_y + w_y,   b_y = -(u1/M) sin(phi)                             (64)
//   z''     = b_z + w_z,   b_z = (u1/M) cos(theta) cos(phi) - g               (65)
//   theta'' = b_th + w_th, b_th = (l/Iy) u2                                    (66)
//   phi''   = b_ph + w_ph, b_ph = (l/Ix) u3                                    (67)
//
// each with the measured rate (x', y', z', theta', phi') as its output and the known input b
// computed from the applied inputs u and the measured attitude with the nominal parameters. The
// lumped disturbances are w_x = d_x/M (plus any model error), w_th = (Delta_l/Iy) u2 +
// (l/Iy) d_theta, and so on: accelerations [m/s^2] and angular accelerations [rad/s^2].
//
// Model and data (crocoddyl's split): DisturbanceObserver is immutable; the observer state
// (ObserverState, one fixed-capacity vector) belongs to the caller, so one observer serves any
// number of loops. Nothing allocates.
#pragma once

#include <array>
#include <cmath>
#include <string>

#include <Eigen/Core>

#include "flatquad/control/extended_state_observer.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/core/vehicle.hpp"

namespace flatquad {

/// track.observer: the translational channels (x, y, z) share one design, the rotational ones
/// (theta, phi) another.
struct ObserverOptions {
  ObserverChannelOptions translational{3, 30.0};
  ObserverChannelOptions rotational{2, 60.0};
  /// Start-up [s]: after a reset each channel runs as its order-1 part (the estimate w and its
  /// rate state, with the design's first two gains L_0, L_1; the derivative states held at zero
  /// and not used) for this long, then as designed from where it is. Started from zero, a full
  /// observer's derivative states must absorb the whole initial error (the integral of the w'
  /// estimate is the initial disturbance, whatever the gains) and pass it on to the attitude as
  /// a jerk and snap that never happened; started from a converged w they need only absorb the
  /// true w', w''. Negative: automatic, three time constants of the slower start-up observer,
  /// 6 / L_0 (0.05 s for the default translational design). 0: no start-up phase.
  double startup = -1.0;
};

/// Number of channels and the largest state: 5 channels of at most kMaxObserverChannelStates.
inline constexpr int kObserverChannels = 5;
inline constexpr int kMaxObserverStates = kObserverChannels * kMaxObserverChannelStates;

/// The observer state: channel c's (y, w, w', ...) at offset c * 4 (unused entries zero). Fixed
/// capacity, so copying it allocates nothing.
using ObserverState = Eigen::Matrix<double, kMaxObserverStates, 1>;

/// What the controllers read from the observer.
struct DisturbanceEstimate {
  /// Column k: the k-th derivative of (w_x, w_y, w_z) [m/s^(2+k)], k = 0..2; derivatives the
  /// model does not carry (k >= order) are zero.
  Eigen::Matrix3d translational = Eigen::Matrix3d::Zero();
  /// (w_theta, w_phi) [rad/s^2].
  Eigen::Vector2d rotational = Eigen::Vector2d::Zero();

  /// In the units of the disturbances d of (63)-(67): (M w_x, M w_y, M w_z) [N] and
  /// ((Iy/l) w_theta, (Ix/l) w_phi) [N at the arm], the columns dx_hat .. dphi_hat of
  /// track_<name>.csv. With no arm-length error these converge to d itself.
  Eigen::Matrix<double, 5, 1> in_disturbance_units(const VehicleParameters& v) const {
    Eigen::Matrix<double, 5, 1> d;
    d << v.mass * translational(0, 0), v.mass * translational(1, 0), v.mass * translational(2, 0),
        v.inertia_y / v.arm_length * rotational[0], v.inertia_x / v.arm_length * rotational[1];
    return d;
  }
};

/// The sample-period matrices of both designs.
struct ObserverDiscretization {
  ObserverChannelDiscretization translational, rotational;
  ObserverChannelDiscretization translational_startup, rotational_startup;
  double period() const { return translational.period; }
  bool valid() const { return translational.period > 0.0 && rotational.period > 0.0; }
};

class DisturbanceObserver {
 public:
  DisturbanceObserver() : DisturbanceObserver(VehicleParameters{}, ObserverOptions{}) {}

  /// Throws Error for invalid vehicle parameters or observer options (names the channel).
  DisturbanceObserver(const VehicleParameters& vehicle, const ObserverOptions& options)
      : vehicle_(vehicle),
        options_(options),
        translational_(options.translational, "observer.translational"),
        rotational_(options.rotational, "observer.rotational") {
    vehicle.validate();
    require(std::isfinite(options.startup),
            "observer.startup: expected a duration >= 0 s (or negative for automatic), got " +
                std::to_string(options.startup));
    startup_ = options.startup >= 0.0
                   ? options.startup
                   : 6.0 / std::min(translational_.gains()[0], rotational_.gains()[0]);
  }

  /// The start-up phase in use [s] (ObserverOptions::startup, resolved when automatic).
  double startup() const { return startup_; }

  const VehicleParameters& vehicle() const { return vehicle_; }
  const ObserverOptions& options() const { return options_; }
  const ExtendedStateObserver& translational() const { return translational_; }
  const ExtendedStateObserver& rotational() const { return rotational_; }

  /// The state consistent with a measurement: each rate estimate equal to the measured rate,
  /// every disturbance estimate zero, so the first innovation is zero (no kick).
  ObserverState consistent_state(const State& measured) const noexcept {
    return consistent_state(measured, DisturbanceEstimate{});
  }

  /// The same with the disturbance estimates set to `initial` (derivatives the design does not
  /// carry are dropped): a warm start.
  ObserverState consistent_state(const State& measured,
                                 const DisturbanceEstimate& initial) const noexcept {
    ObserverState z = ObserverState::Zero();
    for (int c = 0; c < kObserverChannels; ++c) z[4 * c] = measured[kMeasuredIndex[c]];
    for (int axis = 0; axis < 3; ++axis) {
      for (int k = 0; k < translational_.order() && k < 3; ++k) {
        z[4 * axis + 1 + k] = initial.translational(axis, k);
      }
    }
    z[4 * 3 + 1] = initial.rotational[0];
    z[4 * 4 + 1] = initial.rotational[1];
    return z;
  }

  /// The known inputs b of the five channels from the applied u and the measured attitude.
  Eigen::Matrix<double, 5, 1> known_inputs(const State& measured, const Input& u) const noexcept {
    using namespace state_index;
    const double th = measured[kTheta], ph = measured[kPhi];
    const double a = u[0] / vehicle_.mass;
    const double cph = std::cos(ph);
    Eigen::Matrix<double, 5, 1> b;
    b << a * std::sin(th) * cph, -a * std::sin(ph), a * std::cos(th) * cph - vehicle_.gravity,
        vehicle_.arm_length / vehicle_.inertia_y * u[1],
        vehicle_.arm_length / vehicle_.inertia_x * u[2];
    return b;
  }

  /// Continuous time (O2): zhat' from the state, the measurement and the applied input.
  ObserverState rate(const ObserverState& z, const State& measured, const Input& u,
                     bool full = true) const noexcept {
    const Eigen::Matrix<double, 5, 1> b = known_inputs(measured, u);
    ObserverState dz;
    for (int c = 0; c < kObserverChannels; ++c) {
      dz.segment<4>(4 * c) =
          channel(c).rate(z.segment<4>(4 * c), measured[kMeasuredIndex[c]], b[c], full);
    }
    return dz;
  }

  /// True once the start-up phase is over, tau seconds after a reset.
  bool full_after(double tau) const noexcept { return !(tau < startup_); }

  /// The matrices of (O3)-(O4) for the period T [s]; allocation-free, so a control step may
  /// call it when its period changes. Invalid (period 0) for T <= 0 or a non-finite result.
  ObserverDiscretization discretize(double T) const noexcept {
    return {translational_.discretize(T), rotational_.discretize(T),
            translational_.discretize_startup(T), rotational_.discretize_startup(T)};
  }

  /// (O3) on every channel: the corrected state from the predicted one and the measurement.
  ObserverState correct(const ObserverState& predicted, const State& measured,
                        const ObserverDiscretization& d, bool full = true) const noexcept {
    ObserverState z;
    for (int c = 0; c < kObserverChannels; ++c) {
      z.segment<4>(4 * c) = ExtendedStateObserver::correct(
          predicted.segment<4>(4 * c), measured[kMeasuredIndex[c]], discretization(d, c, full));
    }
    return z;
  }

  /// (O4) on every channel: one period ahead under the input u held from the measurement's
  /// instant (b from u and the attitude measured then).
  ObserverState predict(const ObserverState& corrected, const State& measured, const Input& u,
                        const ObserverDiscretization& d, bool full = true) const noexcept {
    const Eigen::Matrix<double, 5, 1> b = known_inputs(measured, u);
    ObserverState z;
    for (int c = 0; c < kObserverChannels; ++c) {
      z.segment<4>(4 * c) =
          channel(c).predict(corrected.segment<4>(4 * c), b[c], discretization(d, c, full));
    }
    return z;
  }

  /// The estimates the controllers use, read off the state.
  DisturbanceEstimate estimate(const ObserverState& z) const noexcept {
    DisturbanceEstimate e;
    const int mt = translational_.order();
    for (int axis = 0; axis < 3; ++axis) {
      for (int k = 0; k < 3 && k < mt; ++k) e.translational(axis, k) = z[4 * axis + 1 + k];
    }
    e.rotational << z[4 * 3 + 1], z[4 * 4 + 1];
    return e;
  }

 private:
  /// State index of each channel's measured rate.
  static constexpr std::array<int, 5> kMeasuredIndex{state_index::kVx, state_index::kVy,
                                                     state_index::kVz, state_index::kThetaDot,
                                                     state_index::kPhiDot};

  const ExtendedStateObserver& channel(int c) const { return c < 3 ? translational_ : rotational_; }
  static const ObserverChannelDiscretization& discretization(const ObserverDiscretization& d, int c,
                                                             bool full) {
    if (full) return c < 3 ? d.translational : d.rotational;
    return c < 3 ? d.translational_startup : d.rotational_startup;
  }

  VehicleParameters vehicle_;
  ObserverOptions options_;
  ExtendedStateObserver translational_;
  ExtendedStateObserver rotational_;
  double startup_ = 0.0;
};

}  // namespace flatquad

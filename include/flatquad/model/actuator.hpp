// The rotors: geometry (the allocation between the paper's inputs and the four rotor thrusts),
// per-rotor thrust limits with thrust-priority saturation, and first-order rotor lag.
//
// The paper's inputs U = (u1, u2, u3) of (7)-(11): u1 the collective thrust [N]; u2, u3 the pitch
// and roll torques divided by the nominal arm length l [N] (theta'' = (l/Iy) u2, phi'' = (l/Ix)
// u3). The yaw torque tau_z [N m] is a fourth input that the psi = 0 model does not carry: zero
// there, commanded by the rigid body's yaw loop (model/rigid_body.hpp).
//
// Rotor i sits at the angle alpha_i from body +x in the body x-y plane, at the arm length from the
// centre of mass; its thrust f_i [N] acts along body +z and its drag torque c s_i f_i about body
// +z (c the thrust-to-torque ratio [m], s_i = +1 or -1 its spin). With the arm length l:
//
//   tau_x = l sum_i sin(alpha_i) f_i,   tau_y = -l sum_i cos(alpha_i) f_i,   tau_z = c sum_i s_i
//   f_i
//
// so that (A1), the allocation matrix A:
//
//   u1 = sum_i f_i,   u2 = tau_y / l = -sum_i cos(alpha_i) f_i,   u3 = tau_x / l = sum_i
//   sin(alpha_i) f_i
//
// Layouts: plus, alpha = (0, 90, 180, 270) deg; x, alpha = (45, 135, 225, 315) deg; spins
// s = (+1, -1, +1, -1) in both. A positive u2 raises theta, tilting the thrust towards +x (the
// rotors at -x push harder); a positive u3 raises phi, tilting it towards -y (the rotors at +y
// push harder), as in (7)-(11).
//
// Rotor lag (A2): each rotor's thrust follows its command c_i as a first-order system with a time
// constant that depends on the direction, tau_up while it rises, tau_down while it falls:
//
//   f_i' = (c_i - f_i) / tau,   tau = tau_up if c_i > f_i else tau_down
//
// Under a command held over [0, T] the thrust never crosses it, so tau is constant and the exact
// solution is f(T) = c + (f(0) - c) exp(-T / tau); its mean over [0, T] is
// c + (f(0) - c) (tau / T)(1 - exp(-T / tau)). A time constant of 0 is an ideal rotor (f = c).
//
// Nothing here allocates; every function is noexcept except construction and validation.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Core>
#include <Eigen/LU>

#include "flatquad/core/error.hpp"
#include "flatquad/core/state.hpp"

namespace flatquad {

/// Rotor thrusts f_1..f_4 [N], or commands.
using RotorThrusts = Eigen::Vector4d;

/// The paper's inputs and the yaw torque: (u1 [N], u2 [N], u3 [N], tau_z [N m]).
using Wrench = Eigen::Vector4d;

enum class RotorLayout {
  kPlus,  ///< rotors on the body axes: alpha = 0, 90, 180, 270 deg
  kX,     ///< rotors between the axes: alpha = 45, 135, 225, 315 deg
};

inline const char* to_string(RotorLayout layout) {
  return layout == RotorLayout::kPlus ? "plus" : "x";
}

/// The rotors of a vehicle (YAML track.plant.actuator, and the law's model of them in
/// track.compensation.actuator). SI units.
struct RotorOptions {
  RotorLayout layout = RotorLayout::kX;
  double torque_ratio = 0.016;  ///< c: yaw drag torque per thrust [m] (> 0)
  double thrust_min = 0.0;  ///< per-rotor lower limit [N]; 0: rotors cannot pull, < 0: reversible
  double thrust_max = std::numeric_limits<double>::infinity();  ///< per-rotor upper limit [N]
  double lag_up = 0.0;    ///< time constant of a rising rotor [s] (>= 0; 0: ideal)
  double lag_down = 0.0;  ///< time constant of a falling rotor [s]

  bool has_lag() const { return lag_up > 0.0 || lag_down > 0.0; }

  /// Throws Error naming `name` (e.g. "track.plant.actuator") for values outside their domain.
  void validate(const std::string& name) const {
    require(
        std::isfinite(torque_ratio) && torque_ratio > 0.0,
        name + ".torque_ratio: expected a finite ratio > 0 m, got " + std::to_string(torque_ratio));
    // Negative: reversible rotors (variable pitch) that can push down.
    require(std::isfinite(thrust_min),
            name + ".thrust_min: expected a finite thrust [N], got " + std::to_string(thrust_min));
    require(!std::isnan(thrust_max) && thrust_max > thrust_min,
            name + ".thrust_max: expected a thrust above thrust_min (" +
                std::to_string(thrust_min) + " N), got " + std::to_string(thrust_max));
    for (const auto& [value, key] :
         {std::pair{lag_up, "lag_up"}, std::pair{lag_down, "lag_down"}}) {
      require(std::isfinite(value) && value >= 0.0 && value <= 10.0,
              name + "." + key + ": expected a time constant in [0, 10] s, got " +
                  std::to_string(value));
    }
  }
};

/// The allocation (A1) of a layout, its inverse, saturation and the wrench of given thrusts.
class RotorAllocation {
 public:
  RotorAllocation() : RotorAllocation(RotorOptions{}) {}

  /// Throws Error for invalid options (RotorOptions::validate with the name "actuator").
  explicit RotorAllocation(const RotorOptions& options, const std::string& name = "actuator")
      : options_(options) {
    options.validate(name);
    const double pi = 3.14159265358979323846;
    const double offset = options.layout == RotorLayout::kX ? pi / 4.0 : 0.0;
    for (int i = 0; i < 4; ++i) {
      const double alpha = offset + 0.5 * pi * i;
      // Exact zeros on the axes (cos(pi/2) is 6e-17 in floating point).
      const double c =
          options.layout == RotorLayout::kPlus ? std::round(std::cos(alpha)) : std::cos(alpha);
      const double s =
          options.layout == RotorLayout::kPlus ? std::round(std::sin(alpha)) : std::sin(alpha);
      forward_(0, i) = 1.0;
      forward_(1, i) = -c;
      forward_(2, i) = s;
      forward_(3, i) = options.torque_ratio * (i % 2 == 0 ? 1.0 : -1.0);
    }
    inverse_ = forward_.inverse();
  }

  const RotorOptions& options() const { return options_; }
  /// A of (A1): wrench = A f.
  const Eigen::Matrix4d& matrix() const { return forward_; }
  /// A^-1: f = A^-1 wrench.
  const Eigen::Matrix4d& inverse() const { return inverse_; }

  /// The wrench (u1, u2, u3, tau_z) of the thrusts f (A1), for the arm length the paper's inputs
  /// are scaled with.
  Wrench wrench(const RotorThrusts& f) const noexcept { return forward_ * f; }

  /// The thrusts that produce the wrench exactly (no limits).
  RotorThrusts thrusts(const Wrench& w) const noexcept { return inverse_ * w; }

  /// The thrusts closest to the wrench within [thrust_min, thrust_max] by priority: the
  /// collective thrust first (clamped to 4 thrust_min .. 4 thrust_max), then pitch and roll
  /// together (scaled by the largest factor in [0, 1] that keeps every rotor within its limits),
  /// then yaw likewise with what is left. Unlimited rotors: thrusts(w).
  RotorThrusts saturated_thrusts(const Wrench& w) const noexcept {
    RotorThrusts f = thrusts(w);
    if (within_limits(f)) return f;
    const double lo = options_.thrust_min, hi = options_.thrust_max;
    const double u1 = std::clamp(w[0], 4.0 * lo, 4.0 * hi);
    const RotorThrusts base = inverse_.col(0) * u1;
    const RotorThrusts tilt = inverse_.col(1) * w[1] + inverse_.col(2) * w[2];
    const RotorThrusts b1 = base + largest_step(base, tilt) * tilt;
    const RotorThrusts yaw = inverse_.col(3) * w[3];
    f = b1 + largest_step(b1, yaw) * yaw;
    // Round-off at a limit: every rotor inside exactly.
    for (int i = 0; i < 4; ++i) f[i] = std::clamp(f[i], lo, hi);
    return f;
  }

  /// Each thrust clamped to its limits (what a physical rotor does with a command beyond them).
  RotorThrusts clamped(const RotorThrusts& f) const noexcept {
    return f.cwiseMax(options_.thrust_min).cwiseMin(options_.thrust_max);
  }

  bool within_limits(const RotorThrusts& f) const noexcept {
    return (f.array() >= options_.thrust_min).all() && (f.array() <= options_.thrust_max).all();
  }

 private:
  /// The largest s in [0, 1] with base + s d within the limits (base is within them).
  double largest_step(const RotorThrusts& base, const RotorThrusts& d) const noexcept {
    double s = 1.0;
    for (int i = 0; i < 4; ++i) {
      if (d[i] > 0.0) s = std::min(s, (options_.thrust_max - base[i]) / d[i]);
      if (d[i] < 0.0) s = std::min(s, (options_.thrust_min - base[i]) / d[i]);
    }
    return std::max(s, 0.0);
  }

  RotorOptions options_;
  Eigen::Matrix4d forward_ = Eigen::Matrix4d::Zero();
  Eigen::Matrix4d inverse_ = Eigen::Matrix4d::Identity();
};

/// (A2) for one rotor: the time constant that applies to the thrust f under the command c.
inline double rotor_time_constant(const RotorOptions& o, double f, double c) noexcept {
  return c > f ? o.lag_up : o.lag_down;
}

/// (A2): f' for every rotor (continuous time; an ideal rotor has no state and is not asked).
inline RotorThrusts rotor_rate(const RotorOptions& o, const RotorThrusts& f,
                               const RotorThrusts& command) noexcept {
  RotorThrusts r;
  for (int i = 0; i < 4; ++i) {
    const double tau = rotor_time_constant(o, f[i], command[i]);
    r[i] = tau > 0.0 ? (command[i] - f[i]) / tau : 0.0;
  }
  return r;
}

/// (A2) exactly over T >= 0 [s] under the held command; `mean` (optional) receives the mean
/// thrust over [0, T] (the thrust itself when T = 0).
inline RotorThrusts rotor_step(const RotorOptions& o, const RotorThrusts& f,
                               const RotorThrusts& command, double T,
                               RotorThrusts* mean = nullptr) noexcept {
  RotorThrusts next;
  for (int i = 0; i < 4; ++i) {
    const double tau = rotor_time_constant(o, f[i], command[i]);
    const double gap = f[i] - command[i];
    if (!(tau > 0.0)) {
      next[i] = command[i];
      if (mean) (*mean)[i] = T > 0.0 ? command[i] : f[i];
      continue;
    }
    const double x = T / tau;
    const double decay = std::exp(-x);
    next[i] = command[i] + gap * decay;
    if (mean) {
      // (1 - exp(-x)) / x, by its series below 1e-4 (no cancellation).
      const double ratio = x > 1e-4 ? -std::expm1(-x) / x : 1.0 - 0.5 * x + x * x / 6.0;
      (*mean)[i] = command[i] + gap * ratio;
    }
  }
  return next;
}

}  // namespace flatquad

// Physical parameters of the quadrotor model, paper eqs. (7)-(11). SI units throughout.
#pragma once

#include <cmath>
#include <string>

#include "flatquad/core/error.hpp"

namespace flatquad {

/// Nominal vehicle parameters. The paper's AR-Drone (Sec. 7): M = 0.5 kg, Ix = Iy = 0.002 kg m^2,
/// l = 0.2 m, g = 9.81 m/s^2. Iz does not enter the psi = 0 model but is kept for completeness.
struct VehicleParameters {
  double mass = 0.5;         ///< M [kg]
  double inertia_x = 0.002;  ///< Ix [kg m^2], roll axis
  double inertia_y = 0.002;  ///< Iy [kg m^2], pitch axis
  double inertia_z = 0.004;  ///< Iz [kg m^2], yaw axis (unused with psi = 0)
  double arm_length = 0.2;   ///< l [m], centre of mass to rotor
  double gravity = 9.81;     ///< g [m/s^2], positive, acting along -z

  /// Throws Error when a parameter is non-finite or non-positive.
  void validate() const {
    auto check = [](double value, const char* name) {
      require(std::isfinite(value) && value > 0.0, std::string("vehicle.") + name +
                                                       ": expected a finite positive number, got " +
                                                       std::to_string(value));
    };
    check(mass, "mass");
    check(inertia_x, "inertia[0]");
    check(inertia_y, "inertia[1]");
    check(inertia_z, "inertia[2]");
    check(arm_length, "arm_length");
    check(gravity, "gravity");
  }
};

}  // namespace flatquad

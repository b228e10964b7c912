// Exact flatness maps of the psi = 0 quadrotor model (paper eqs. (7)-(11), (42)-(48)).
//
// With F = (x, y, z) the flat outputs, w = z'' + g, r = sqrt(x''^2 + w^2), n = sqrt(r^2 + y''^2):
//
//   theta = atan2(x'', w)                                     (F1)  paper (42), exact
//   phi   = atan2(-y'', r)                                    (F2)  paper (43), exact
//   u1    = M n                                               (F3)  paper (44)
//   theta' = q / r^2,  q = x''' w - x'' z''',                 (F4)
//   phi'   = p / n^2,  p = -y''' r + y'' m / r,  m = x'' x''' + w z'''     (F5)
//   theta'' = (x'''' w - x'' z'''') / r^2 - 2 q m / r^4       (F6)
//   phi''   = (-y'''' r + y'' r'') / n^2 - 2 p (m + y'' y''') / n^4,
//             r'' = (x'''^2 + x'' x'''' + z'''^2 + w z'''') / r - m^2 / r^3   (F7)
//   u2 = (Iy / l) theta'',  u3 = (Ix / l) phi''               (F8)  from (10), (11)
//
// The paper's (45)-(46) print l/Iy for Iy/l, give d^2/dt^2 tan(theta) in place of theta'', and
// garble the roll term (ERRATA items 1-8); the forms above are derived in docs/flatness.md and
// verified by tests (round trip, finite differences, open-loop integration of (7)-(11)).
//
// The functions are templated on the scalar type so the planner can evaluate them on
// autodiff::Dual2 numbers and obtain exact gradients and Hessians.
//
// Domain: w = g + z'' > 0 (thrust pointing up). Then r > 0, u1 > 0 and |theta|, |phi| < 90 deg
// hold automatically. Outside it, FlatnessMap reports a status instead of returning NaN.
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#pragma once

#include <cmath>

#include "flatquad/core/state.hpp"
#include "flatquad/core/vehicle.hpp"
#include "flatquad/flatness/flat_jet.hpp"

namespace flatquad {

namespace flat {

using std::atan2;
using std::sqrt;

/// (F1) pitch theta [rad].
template <class S>
S pitch(const S& x2, const S& z2, double g) {
  return atan2(x2, z2 + g);
}

/// (F2) roll phi [rad].
template <class S>
S roll(const S& x2, const S& y2, const S& z2, double g) {
  const S w = z2 + g;
  return atan2(-y2, sqrt(x2 * x2 + w * w));
}

/// (F3) thrust u1 [N].
template <class S>
S thrust(double mass, const S& x2, const S& y2, const S& z2, double g) {
  const S w = z2 + g;
  return mass * sqrt(x2 * x2 + y2 * y2 + w * w);
}

/// (F4) pitch rate theta' [rad/s].
template <class S>
S pitch_rate(const S& x2, const S& x3, const S& z2, const S& z3, double g) {
  const S w = z2 + g;
  return (x3 * w - x2 * z3) / (x2 * x2 + w * w);
}

/// (F5) roll rate phi' [rad/s].
template <class S>
S roll_rate(const S& x2, const S& x3, const S& y2, const S& y3, const S& z2, const S& z3,
            double g) {
  const S w = z2 + g;
  const S r2 = x2 * x2 + w * w;
  const S r = sqrt(r2);
  const S m = x2 * x3 + w * z3;
  const S p = -y3 * r + y2 * m / r;
  return p / (r2 + y2 * y2);
}

/// (F6) pitch acceleration theta'' [rad/s^2].
template <class S>
S pitch_acceleration(const S& x2, const S& x3, const S& x4, const S& z2, const S& z3, const S& z4,
                     double g) {
  const S w = z2 + g;
  const S r2 = x2 * x2 + w * w;
  const S q = x3 * w - x2 * z3;
  const S m = x2 * x3 + w * z3;
  return (x4 * w - x2 * z4) / r2 - 2.0 * q * m / (r2 * r2);
}

/// (F7) roll acceleration phi'' [rad/s^2].
template <class S>
S roll_acceleration(const S& x2, const S& x3, const S& x4, const S& y2, const S& y3, const S& y4,
                    const S& z2, const S& z3, const S& z4, double g) {
  const S w = z2 + g;
  const S r2 = x2 * x2 + w * w;
  const S r = sqrt(r2);
  const S m = x2 * x3 + w * z3;
  const S p = -y3 * r + y2 * m / r;
  const S n2 = r2 + y2 * y2;
  const S rdd = (x3 * x3 + x2 * x4 + z3 * z3 + w * z4) / r - m * m / (r2 * r);
  return (-y4 * r + y2 * rdd) / n2 - 2.0 * p * (m + y2 * y3) / (n2 * n2);
}

/// (F8) pitch torque u2 = (Iy / l) theta'' [N m].
template <class S>
S pitch_torque(const VehicleParameters& v, const S& x2, const S& x3, const S& x4, const S& z2,
               const S& z3, const S& z4) {
  return (v.inertia_y / v.arm_length) * pitch_acceleration(x2, x3, x4, z2, z3, z4, v.gravity);
}

/// (F8) roll torque u3 = (Ix / l) phi'' [N m].
template <class S>
S roll_torque(const VehicleParameters& v, const S& x2, const S& x3, const S& x4, const S& y2,
              const S& y3, const S& y4, const S& z2, const S& z3, const S& z4) {
  return (v.inertia_x / v.arm_length) *
         roll_acceleration(x2, x3, x4, y2, y3, y4, z2, z3, z4, v.gravity);
}

}  // namespace flat

/// Why a flatness map could not be evaluated.
enum class FlatnessStatus {
  kOk = 0,
  kThrustNotUpward,   ///< g + z'' <= 0: the thrust would have to point down (or vanish)
  kAttitudeSingular,  ///< |theta| or |phi| at 90 deg: the Euler parametrization breaks down
  kNonFinite,         ///< an input or result is NaN or infinite
};

inline const char* to_string(FlatnessStatus s) {
  switch (s) {
    case FlatnessStatus::kOk:
      return "ok";
    case FlatnessStatus::kThrustNotUpward:
      return "thrust not upward (g + z'' <= 0)";
    case FlatnessStatus::kAttitudeSingular:
      return "attitude at the 90 deg singularity";
    case FlatnessStatus::kNonFinite:
      return "non-finite value";
  }
  return "unknown";
}

/// State X and input U of model (7)-(11) that realize a flat-output jet.
struct FlatStateInput {
  FlatnessStatus status = FlatnessStatus::kOk;
  State state = State::Zero();
  Input input = Input::Zero();
};

/// The forward flatness map F, F', ..., F'''' -> (X, U), exact (F1)-(F8).
class FlatnessMap {
 public:
  explicit FlatnessMap(const VehicleParameters& vehicle) : vehicle_(vehicle) {}

  const VehicleParameters& vehicle() const { return vehicle_; }

  /// Maps a jet (column k = k-th derivative) to the full state and inputs. Never returns NaN:
  /// outside the domain g + z'' > 0, or on non-finite input, status says why and state/input are
  /// zero.
  FlatStateInput operator()(const FlatJet& F) const {
    FlatStateInput out;
    if (!F.allFinite()) {
      out.status = FlatnessStatus::kNonFinite;
      return out;
    }
    const double g = vehicle_.gravity;
    const double x2 = F(0, 2), x3 = F(0, 3), x4 = F(0, 4);
    const double y2 = F(1, 2), y3 = F(1, 3), y4 = F(1, 4);
    const double z2 = F(2, 2), z3 = F(2, 3), z4 = F(2, 4);
    if (!(z2 + g > 0.0)) {
      out.status = FlatnessStatus::kThrustNotUpward;
      return out;
    }
    using namespace state_index;
    out.state[kX] = F(0, 0);
    out.state[kVx] = F(0, 1);
    out.state[kY] = F(1, 0);
    out.state[kVy] = F(1, 1);
    out.state[kZ] = F(2, 0);
    out.state[kVz] = F(2, 1);
    out.state[kTheta] = flat::pitch(x2, z2, g);
    out.state[kThetaDot] = flat::pitch_rate(x2, x3, z2, z3, g);
    out.state[kPhi] = flat::roll(x2, y2, z2, g);
    out.state[kPhiDot] = flat::roll_rate(x2, x3, y2, y3, z2, z3, g);
    out.input[0] = flat::thrust(vehicle_.mass, x2, y2, z2, g);
    out.input[1] = flat::pitch_torque(vehicle_, x2, x3, x4, z2, z3, z4);
    out.input[2] = flat::roll_torque(vehicle_, x2, x3, x4, y2, y3, y4, z2, z3, z4);
    if (!out.state.allFinite() || !out.input.allFinite()) {
      out = FlatStateInput{};
      out.status = FlatnessStatus::kNonFinite;
    }
    return out;
  }

 private:
  VehicleParameters vehicle_;
};

}  // namespace flatquad

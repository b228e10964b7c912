// The quasi-static state map of the feedback of paper Sec. 5.1 (generalized Brunovsky state).
//
// The controller measures X = (x, x', y, y', z, z', theta, theta', phi, phi') but its linear
// feedback acts on the generalized state  xhat = (x, x', x'', x''', y, y', y'', y''', z, z').
// Once u1 = M (g + v3) / (cos(theta) cos(phi)) is applied, z'' = v3 holds exactly, and (7)-(9)
// give, with w = g + v3 (docs/flatness.md, eqs. (Q1)-(Q4)):
//
//   x''  = w tan(theta)                                                          (Q1)
//   x''' = v3' tan(theta) + w theta' / cos^2(theta)                              (Q2)
//   y''  = -w tan(phi) / cos(theta)                                              (Q3)
//   y''' = -v3' tan(phi) / cos(theta)
//          - w [ phi' / (cos^2(phi) cos(theta)) + tan(phi) sin(theta) theta' / cos^2(theta) ] (Q4)
//
// The paper uses x'', x''', y'', y''' "of the state" without giving this map (ERRATA item 12).
// Domain: w > 0 and |theta|, |phi| < 90 deg.
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "flatquad/core/state.hpp"
#include "flatquad/core/vehicle.hpp"
#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/flatness/flatness_map.hpp"

namespace flatquad {

/// xhat = (x, x', x'', x''', y, y', y'', y''', z, z').
using GeneralizedState = Eigen::Matrix<double, 10, 1>;

/// Smallest cos(theta), cos(phi) accepted by the quasi-static map (about 89.99 deg).
inline constexpr double kMinAttitudeCosine = 1e-4;

struct QuasiStaticDerivatives {
  FlatnessStatus status = FlatnessStatus::kOk;
  double x2 = 0.0, x3 = 0.0, y2 = 0.0, y3 = 0.0;  ///< x'', x''', y'', y''' [m/s^2, m/s^3]
};

/// x'', x''', y'', y''' from the measured state and (v3, v3') by (Q1)-(Q4).
inline QuasiStaticDerivatives quasi_static_derivatives(const State& X, double v3, double v3_dot,
                                                       double gravity) {
  using namespace state_index;
  QuasiStaticDerivatives d;
  const double w = gravity + v3;
  if (!X.allFinite() || !std::isfinite(v3) || !std::isfinite(v3_dot)) {
    d.status = FlatnessStatus::kNonFinite;
    return d;
  }
  if (!(w > 0.0)) {
    d.status = FlatnessStatus::kThrustNotUpward;
    return d;
  }
  const double th = X[kTheta], thd = X[kThetaDot], ph = X[kPhi], phd = X[kPhiDot];
  const double cth = std::cos(th), sth = std::sin(th), cph = std::cos(ph);
  if (!(cth > kMinAttitudeCosine) || !(cph > kMinAttitudeCosine)) {
    d.status = FlatnessStatus::kAttitudeSingular;
    return d;
  }
  const double tth = sth / cth, tph = std::tan(ph);
  d.x2 = w * tth;                               // (Q1)
  d.x3 = v3_dot * tth + w * thd / (cth * cth);  // (Q2)
  d.y2 = -w * tph / cth;                        // (Q3)
  d.y3 =
      -v3_dot * tph / cth - w * (phd / (cph * cph * cth) + tph * sth * thd / (cth * cth));  // (Q4)
  return d;
}

/// The generalized (Brunovsky) state xhat of Sec. 5.1 from X and (v3, v3'); status reports a
/// domain failure, in which case xhat is zero.
inline GeneralizedState brunovsky_state(const State& X, double v3, double v3_dot, double gravity,
                                        FlatnessStatus* status = nullptr) {
  using namespace state_index;
  const QuasiStaticDerivatives d = quasi_static_derivatives(X, v3, v3_dot, gravity);
  if (status) *status = d.status;
  GeneralizedState xhat = GeneralizedState::Zero();
  if (d.status != FlatnessStatus::kOk) return xhat;
  xhat << X[kX], X[kVx], d.x2, d.x3, X[kY], X[kVy], d.y2, d.y3, X[kZ], X[kVz];
  return xhat;
}

}  // namespace flatquad

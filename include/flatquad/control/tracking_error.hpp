// The realisable tracking error of ERRATA section 3: e1 = x - F1d and e1' = x' - F1d' are
// measured; e1'' and e1''' need x'' and x''' (and likewise for y), which are not in the measured
// state X and are reconstructed from it:
//
//  * quasi-static map (FB, and FF by default): (Q1)-(Q4) of brunovsky_map.hpp with
//    (v3bar, v3bar'), exact once u1 = M (g + v3bar) / (cos(theta) cos(phi)) is applied
//    (ERRATA item 12);
//  * applied thrust (FF option): with the FF thrust u1d = M n, n = sqrt(F1d''^2 + F2d''^2 +
//    (g + v3bar)^2) and n' = (F1d'' F1d''' + F2d'' F2d''' + (g + v3bar) v3bar') / n,
//      x''  = n s_th c_ph,        x''' = n' s_th c_ph + n (c_th c_ph th' - s_th s_ph ph')    (T1)
//      y''  = -n s_ph,            y''' = -n' s_ph - n c_ph ph'                              (T2)
//    i.e. (7)-(8) and their derivatives under the applied u1d (ERRATA section 3).
//
// The error is e = (e1, e1', e1'', e1''', e2, e2', e2'', e2''', e3, e3').
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#pragma once

#include <cmath>

#include "flatquad/control/control_status.hpp"
#include "flatquad/control/feedback_law.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/flatness/brunovsky_map.hpp"
#include "flatquad/flatness/flat_jet.hpp"

namespace flatquad {

/// x'', x''', y'', y''' reconstructed from the measured state.
struct ReconstructedDerivatives {
  ControlStatus status = ControlStatus::kOk;
  double x2 = 0.0, x3 = 0.0, y2 = 0.0, y3 = 0.0;  ///< [m/s^2, m/s^3]
};

inline ControlStatus to_control_status(FlatnessStatus s) {
  switch (s) {
    case FlatnessStatus::kOk:
      return ControlStatus::kOk;
    case FlatnessStatus::kThrustNotUpward:
      return ControlStatus::kThrustNotUpward;
    case FlatnessStatus::kAttitudeSingular:
      return ControlStatus::kAttitudeSingular;
    case FlatnessStatus::kNonFinite:
      return ControlStatus::kNonFinite;
  }
  return ControlStatus::kNonFinite;
}

/// (Q1)-(Q4) with (v3bar, v3bar').
inline ReconstructedDerivatives reconstruct_quasi_static(const State& X, double v3_bar,
                                                         double v3_bar_dot,
                                                         double gravity) noexcept {
  const QuasiStaticDerivatives q = quasi_static_derivatives(X, v3_bar, v3_bar_dot, gravity);
  ReconstructedDerivatives d;
  d.status = to_control_status(q.status);
  d.x2 = q.x2;
  d.x3 = q.x3;
  d.y2 = q.y2;
  d.y3 = q.y3;
  return d;
}

/// (T1)-(T2) for a thrust of acceleration (a_x, a_y, w) (u1/M times its direction) with rates
/// (a_x', a_y', w'): n = |(a_x, a_y, w)|, n' = (a_x a_x' + a_y a_y' + w w') / n.
inline ReconstructedDerivatives reconstruct_from_thrust_jet(const State& X, double ax,
                                                            double ax_dot, double ay, double ay_dot,
                                                            double w, double w_dot) noexcept {
  using namespace state_index;
  ReconstructedDerivatives d;
  if (!(w > 0.0)) {
    d.status = ControlStatus::kThrustNotUpward;
    return d;
  }
  const double n = std::sqrt(ax * ax + ay * ay + w * w);
  const double n_dot = (ax * ax_dot + ay * ay_dot + w * w_dot) / n;
  const double th = X[kTheta], thd = X[kThetaDot], ph = X[kPhi], phd = X[kPhiDot];
  const double sth = std::sin(th), cth = std::cos(th), sph = std::sin(ph), cph = std::cos(ph);
  d.x2 = n * sth * cph;                                                // (T1)
  d.x3 = n_dot * sth * cph + n * (cth * cph * thd - sth * sph * phd);  // (T1)
  d.y2 = -n * sph;                                                     // (T2)
  d.y3 = -n_dot * sph - n * cph * phd;                                 // (T2)
  if (!std::isfinite(d.x3) || !std::isfinite(d.y3)) d.status = ControlStatus::kNonFinite;
  return d;
}

/// (T1)-(T2) with the applied FF thrust u1d = M |(F1d'', F2d'', g + v3bar)|.
inline ReconstructedDerivatives reconstruct_from_applied_thrust(const State& X,
                                                                const ReferenceJet& Fd,
                                                                double v3_bar, double v3_bar_dot,
                                                                double gravity) noexcept {
  return reconstruct_from_thrust_jet(X, Fd(0, 2), Fd(0, 3), Fd(1, 2), Fd(1, 3), gravity + v3_bar,
                                     v3_bar_dot);
}

/// Assembles e from the measured state, the reference jet, the reconstruction and the vertical
/// channel.
inline TrackingError tracking_error(const State& X, const ReferenceJet& Fd,
                                    const ReconstructedDerivatives& d,
                                    const VerticalChannel& c) noexcept {
  using namespace state_index;
  TrackingError e;
  e << X[kX] - Fd(0, 0), X[kVx] - Fd(0, 1), d.x2 - Fd(0, 2), d.x3 - Fd(0, 3),  //
      X[kY] - Fd(1, 0), X[kVy] - Fd(1, 1), d.y2 - Fd(1, 2), d.y3 - Fd(1, 3),   //
      c.e3, c.e3_dot;
  return e;
}

}  // namespace flatquad

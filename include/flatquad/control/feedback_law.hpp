// The linear feedback of the quasi-static feedback (paper eqs. (49)-(53), corrected by ERRATA
// items 9-11) and the error model it produces.
//
// With e = (e1, e1', e1'', e1''', e2, e2', e2'', e2''', e3, e3') and the feedforward terms
// f = (F1d'''', F2d'''', F3d''):
//
//   v1 = F1d'''' - K14 e1''' - K13 e1'' - K12 e1' - K11 e1                            (V1) (49)
//   v2 = F2d'''' - K24 e2''' - K23 e2'' - K22 e2' - K21 e2                            (V2) (50)
//   v3 = F3d''   - K32 e3'  - K31 e3                                                  (V3) (51)
//
// and with the robust term, vbar = v + v_r (72). Applying vbar makes x'''' = vbar1,
// y'''' = vbar2 and z'' = vbar3, i.e. the error model
//
//   e' = H e + J v_r                                                                  (V4) (73)
//
// (H of (54) with -K in the last rows, ERRATA item 13; J of (70), ERRATA item 15). The vertical
// channel's e3'' and e3''' are not measured; along (V4) they are (ERRATA items 10, 11)
//
//   e3''  = vbar3 - F3d'',         vbar3'  = F3d''' - K32 e3''  - K31 e3'  + v_r3'      (V5) (98)
//   e3''' = vbar3' - F3d''',       vbar3'' = F3d'''' - K32 e3''' - K31 e3'' + v_r3''    (V6) (99)
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#pragma once

#include <array>

#include "flatquad/control/controller_options.hpp"
#include "flatquad/flatness/flat_jet.hpp"

namespace flatquad {

/// Reference jet the controllers read: column k = k-th derivative of (x, y, z), k = 0..6.
using ReferenceJet = FlatJetN<6>;

/// (V1)-(V3): v from the error e (10 entries) and the feedforward terms f. Templated on the
/// scalar so it also runs on TimeJet numbers (derivatives along the error model).
template <class S>
std::array<S, 3> linear_feedback(const FeedbackGains& K, const std::array<S, 10>& e,
                                 const std::array<S, 3>& f) {
  std::array<S, 3> v;
  v[0] = f[0] - (K.x[0] * e[0] + K.x[1] * e[1] + K.x[2] * e[2] + K.x[3] * e[3]);
  v[1] = f[1] - (K.y[0] * e[4] + K.y[1] * e[5] + K.y[2] * e[6] + K.y[3] * e[7]);
  v[2] = f[2] - (K.z[0] * e[8] + K.z[1] * e[9]);
  return v;
}

/// (V4): e' = H e + J v_r, written out (shift within each axis, -K e + v_r in the last row).
template <class S>
std::array<S, 10> error_model_rate(const FeedbackGains& K, const std::array<S, 10>& e,
                                   const std::array<S, 3>& v_r) {
  std::array<S, 10> r;
  r[0] = e[1];
  r[1] = e[2];
  r[2] = e[3];
  r[3] = v_r[0] - (K.x[0] * e[0] + K.x[1] * e[1] + K.x[2] * e[2] + K.x[3] * e[3]);
  r[4] = e[5];
  r[5] = e[6];
  r[6] = e[7];
  r[7] = v_r[1] - (K.y[0] * e[4] + K.y[1] * e[5] + K.y[2] * e[6] + K.y[3] * e[7]);
  r[8] = e[9];
  r[9] = v_r[2] - (K.z[0] * e[8] + K.z[1] * e[9]);
  return r;
}

/// The vertical channel: (V3), (V5), (V6) from the measured z, z' and the reference jet Fd.
struct VerticalChannel {
  double e3 = 0.0, e3_dot = 0.0;  ///< measured error and its rate [m, m/s]
  double v3 = 0.0;                ///< nominal (V3) [m/s^2]
  double v3_bar = 0.0;            ///< v3 + v_r3 [m/s^2]
  double e3_ddot = 0.0;           ///< model-based e3'' (V5) [m/s^2]
  double v3_bar_dot = 0.0;        ///< (V5) [m/s^3]
  double e3_dddot = 0.0;          ///< model-based e3''' (V6) [m/s^3]
  double v3_bar_ddot = 0.0;       ///< (V6) [m/s^4]
};

/// (V3), (V5), (V6) given v_r3 and its derivatives (zero for FB, FF).
inline VerticalChannel vertical_channel(const FeedbackGains& K, double z, double z_dot,
                                        const ReferenceJet& Fd, double v_r3, double v_r3_dot,
                                        double v_r3_ddot) {
  const double k31 = K.z[0], k32 = K.z[1];
  VerticalChannel c;
  c.e3 = z - Fd(2, 0);
  c.e3_dot = z_dot - Fd(2, 1);
  c.v3 = Fd(2, 2) - k32 * c.e3_dot - k31 * c.e3;
  c.v3_bar = c.v3 + v_r3;
  c.e3_ddot = c.v3_bar - Fd(2, 2);
  c.v3_bar_dot = Fd(2, 3) - k32 * c.e3_ddot - k31 * c.e3_dot + v_r3_dot;
  c.e3_dddot = c.v3_bar_dot - Fd(2, 3);
  c.v3_bar_ddot = Fd(2, 4) - k32 * c.e3_dddot - k31 * c.e3_ddot + v_r3_ddot;
  return c;
}

}  // namespace flatquad

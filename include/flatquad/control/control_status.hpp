// What a controller step returns: the inputs, a status (the domain guards of ERRATA item 24),
// and the intermediate quantities of the law for logging and tests.
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#pragma once

#include <Eigen/Core>

#include "flatquad/core/state.hpp"

namespace flatquad {

/// Outcome of one controller step. Anything but kOk means the inputs are not valid (they are
/// zero) and a simulation stops.
enum class ControlStatus {
  kOk = 0,
  kThrustNotPositive,          ///< u1 <= 0
  kThrustNotUpward,            ///< g + v3bar <= 0: z'' = v3bar would need a downward thrust
  kAttitudeSingular,           ///< |theta| or |phi| at the 90 deg singularity (or the set limit)
  kNonFinite,                  ///< a measured, reference or computed value is NaN or infinite
  kAlgebraicLoopNotConverged,  ///< the vector robust form's loop (v3bar <-> x'', x''') failed
};

inline const char* to_string(ControlStatus s) {
  switch (s) {
    case ControlStatus::kOk:
      return "ok";
    case ControlStatus::kThrustNotPositive:
      return "thrust u1 <= 0";
    case ControlStatus::kThrustNotUpward:
      return "g + v3 <= 0 (thrust would point down)";
    case ControlStatus::kAttitudeSingular:
      return "|theta| or |phi| at 90 deg";
    case ControlStatus::kNonFinite:
      return "non-finite value";
    case ControlStatus::kAlgebraicLoopNotConverged:
      return "algebraic loop not converged";
  }
  return "unknown";
}

/// Error coordinates e = (e1, e1', e1'', e1''', e2, e2', e2'', e2''', e3, e3') of (54).
using TrackingError = Eigen::Matrix<double, 10, 1>;

/// Result of a controller step. Fixed-size members only: returning it allocates nothing.
struct ControlOutput {
  Input u = Input::Zero();  ///< (u1 [N], u2 [N m], u3 [N m]); zero unless status is kOk
  ControlStatus status = ControlStatus::kOk;
  TrackingError error = TrackingError::Zero();  ///< realisable error (ERRATA section 3)
  Eigen::Vector3d v =
      Eigen::Vector3d::Zero();  ///< nominal feedback (49)-(51) [m/s^4, m/s^4, m/s^2]
  Eigen::Vector3d v_r = Eigen::Vector3d::Zero();    ///< robust term (88); zero for FB, FF
  Eigen::Vector3d v_bar = Eigen::Vector3d::Zero();  ///< v + v_r, (72)
  Eigen::Vector3d xi = Eigen::Vector3d::Zero();     ///< xi = J^T P e (ERRATA item 15)
  double v3_bar_dot = 0.0;                          ///< v3bar' [m/s^3], (98) corrected
  double v3_bar_ddot = 0.0;                         ///< v3bar'' [m/s^4], (99) corrected
  int loop_iterations = 0;  ///< evaluations spent on the vector form's algebraic loop
  /// fb_dob, ff_dob: the estimate the step used, (w_x, w_y, w_z) [m/s^2] and (w_theta, w_phi)
  /// [rad/s^2]; zero for the other controllers.
  Eigen::Matrix<double, 5, 1> disturbance_estimate = Eigen::Matrix<double, 5, 1>::Zero();
};

}  // namespace flatquad

// Options of the four flatness-based tracking controllers (paper Sec. 5-6); docs/controllers.md
// states each law and every default.
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#pragma once

#include <array>
#include <string>

namespace flatquad {

enum class ControllerKind {
  kFeedback,             ///< "fb":  exact feedback linearization, Sec. 5.1
  kFeedforward,          ///< "ff":  exact feedforward linearization, Sec. 5.2
  kRobustFeedback,       ///< "rfb": FB with the Lyapunov-redesign term, Sec. 6.2, (89)-(91)
  kRobustFeedforward,    ///< "rff": FF with the Lyapunov-redesign term, Sec. 6.2, (92)-(94)
  kFeedbackObserver,     ///< "fb_dob": FB with the disturbance observer (disturbance_observer.hpp)
  kFeedforwardObserver,  ///< "ff_dob": FF with the disturbance observer
};

inline const char* to_string(ControllerKind k) {
  switch (k) {
    case ControllerKind::kFeedback:
      return "fb";
    case ControllerKind::kFeedforward:
      return "ff";
    case ControllerKind::kRobustFeedback:
      return "rfb";
    case ControllerKind::kRobustFeedforward:
      return "rff";
    case ControllerKind::kFeedbackObserver:
      return "fb_dob";
    case ControllerKind::kFeedforwardObserver:
      return "ff_dob";
  }
  return "unknown";
}

/// Every controller, in the order of ControllerKind (the names of to_string).
inline constexpr std::array<ControllerKind, 6> kControllerKinds{
    ControllerKind::kFeedback,         ControllerKind::kFeedforward,
    ControllerKind::kRobustFeedback,   ControllerKind::kRobustFeedforward,
    ControllerKind::kFeedbackObserver, ControllerKind::kFeedforwardObserver};

/// The kind named `name` ("fb", "ff", "rfb", "rff", "fb_dob", "ff_dob"); false when none is.
inline bool controller_kind_from_string(const std::string& name, ControllerKind* kind) {
  for (const ControllerKind k : kControllerKinds) {
    if (name == to_string(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

/// True for the kinds with the Lyapunov-redesign term (RFB, RFF).
inline bool is_robust(ControllerKind k) {
  return k == ControllerKind::kRobustFeedback || k == ControllerKind::kRobustFeedforward;
}

/// True for the kinds that invert on the reference jet (FF, RFF, FF with the observer).
inline bool is_feedforward(ControllerKind k) {
  return k == ControllerKind::kFeedforward || k == ControllerKind::kRobustFeedforward ||
         k == ControllerKind::kFeedforwardObserver;
}

/// True for the kinds that carry a disturbance observer (fb_dob, ff_dob).
inline bool has_observer(ControllerKind k) {
  return k == ControllerKind::kFeedbackObserver || k == ControllerKind::kFeedforwardObserver;
}

/// Gains of the linear feedback (49)-(51) with the ERRATA item 9/13 corrections: the error
/// dynamics are e'''' + K14 e''' + K13 e'' + K12 e' + K11 e = 0 for x (K1j) and y (K2j), and
/// e'' + K32 e' + K31 e = 0 for z. Arrays hold (K_i1, K_i2, ...), lowest order first.
struct FeedbackGains {
  std::array<double, 4> x{625.0, 500.0, 150.0, 20.0};
  std::array<double, 4> y{625.0, 500.0, 150.0, 20.0};
  std::array<double, 2> z{25.0, 10.0};
};

/// Which robust term (ERRATA items 15-21, section 3).
enum class RobustForm {
  kPerAxis,  ///< v_ri = -sigma_i xi_i / max(|xi_i|, eps), sigma_1,2 = (alpha|v_i|+beta)/(1-alpha),
             ///< sigma_3 = beta
  kVector,   ///< the paper's (74), (88): v_r = -sigma xi / max(||xi||, eps), sigma =
             ///< (alpha||v||+beta)/(1-alpha)
};

enum class RobustSaturation {
  kBoundaryLayer,  ///< the paper's (88): xi / max(|xi|, eps), only C^0
  kSmooth,         ///< xi / sqrt(|xi|^2 + eps^2), C-infinity
};

/// How the derivatives v_r3', v_r3'' that u2, u3 need (via v3bar', v3bar'') are obtained.
enum class RobustDerivatives {
  kErrorModel,  ///< differentiate v_r along the error model e' = H e + J v_r
  kZero,        ///< treat v_r3 as piecewise constant
};

struct RobustOptions {
  double alpha = 0.4;    ///< bound on |Delta_l| / l, (68); 0 <= alpha < 1
  double beta = 1.0;     ///< bound on |G| of (86), always explicit
  double epsilon = 0.1;  ///< boundary layer of (88)
  double q_scale = 1.0;  ///< Q = q_scale * I in the Lyapunov equation (75)
  RobustForm form = RobustForm::kPerAxis;
  RobustSaturation saturation = RobustSaturation::kBoundaryLayer;
  RobustDerivatives derivatives = RobustDerivatives::kErrorModel;
  /// The vector form's algebraic loop (v3bar -> x'', x''' -> xi, ||v|| -> v_r3, ERRATA item 21) is
  /// solved by Newton's method on (v_r3, v_r3'): at most this many iterations ...
  int loop_max_iterations = 30;
  /// ... until |residual| <= loop_tolerance (1 + |(v_r3, v_r3')|) [m/s^2, m/s^3].
  double loop_tolerance = 1e-10;
};

/// How FF reconstructs x'', x''', y'', y''' from the measured state for its feedback errors.
enum class FeedforwardReconstruction {
  kQuasiStatic,    ///< the quasi-static map (Q1)-(Q4) of FB (default)
  kAppliedThrust,  ///< x'' = (u1d/M) sin(theta) cos(phi) etc. with the applied thrust u1d, u1d'
};

struct ControllerOptions {
  FeedbackGains gains;
  RobustOptions robust;
  FeedforwardReconstruction feedforward_reconstruction = FeedforwardReconstruction::kQuasiStatic;
  /// Domain guard on the measured attitude [rad]: the step fails with kAttitudeSingular when
  /// |theta| or |phi| reaches it. The default is the Euler singularity itself (90 deg, ERRATA
  /// item 24); a smaller value stops a simulation earlier.
  double attitude_limit = 1.5707963267948966;
  /// fb_dob, ff_dob: the least thrust acceleration g + v3 - w_z the law commands [m/s^2]. Below
  /// it the vertical channel saturates there (zero derivatives) instead of failing with
  /// kThrustNotUpward; 0 (default): no floor, the guard stops the step.
  double min_thrust_acceleration = 0.0;
};

}  // namespace flatquad

// The flatness-based tracking controllers as functors: the paper's four, FB (exact feedback
// linearization, (42)-(54)), FF (exact feedforward linearization, (55)-(61)), and their robust
// versions RFB (89)-(91) and RFF (92)-(99), with the corrections of ERRATA sections 1-3;
// and FB and FF with the disturbance observer (fb_dob, ff_dob, disturbance_observer.hpp).
// docs/controllers.md states every law with its equation numbers.
//
// One step, given the measured state X and the reference jet Fd (derivatives 0..6):
//  1. vertical channel (V3), (V5), (V6): v3bar, v3bar', v3bar'' from (z, z') and the model;
//  2. x'', x''', y'', y''' reconstructed from X (tracking_error.hpp), the error e;
//  3. v = (v1, v2, v3) (V1)-(V3); robust: v_r (R1)-(R5), vbar = v + v_r;
//  4. inversion: the exact flat formulas (F3), (F6)-(F8) evaluated on the jet
//       FB:  (x'', x''', vbar1; y'', y''', vbar2; vbar3, vbar3', vbar3'')   x'', y'' .. from X
//       FF:  (F1d'', F1d''', vbar1; F2d'', F2d''', vbar2; vbar3, vbar3', vbar3'')
//     which equal ERRATA section 1's corrected (45)-(48) (u1 = M (g+vbar3)/(c_th c_ph) for FB).
//
// With the observer's estimate w (accelerations; docs/controllers.md, (D1)-(D8)) the inversion
// runs on the jet of the thrust acceleration a = F'' - w instead of F'': the vertical channel
// becomes (v3 - w_z, v3' - w_z', v3'' - w_z''), the reconstruction adds w and w' to x'' and x'''
// (the attitude shows only the thrust's part), the fourth derivatives become v1 - w_x'' and
// v2 - w_y'', and the torques subtract (Iy/l) w_theta and (Ix/l) w_phi.
//
// Invariants checked at every step (domain guards, ERRATA item 24): g + vbar3 > 0 (g + v3 - w_z
// with the observer), |theta| and |phi| below the attitude limit, finite values, u1 > 0. Steps
// are noexcept and allocate nothing.
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/LU>  // Matrix2d::determinant() and inverse() in solve_vector_loop

#include "flatquad/control/control_status.hpp"
#include "flatquad/control/controller_options.hpp"
#include "flatquad/control/disturbance_observer.hpp"
#include "flatquad/control/feedback_law.hpp"
#include "flatquad/control/gains.hpp"
#include "flatquad/control/robust_term.hpp"
#include "flatquad/control/tracking_error.hpp"
#include "flatquad/core/error.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/core/vehicle.hpp"
#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/flatness/flatness_map.hpp"

namespace flatquad {

/// Any of the six laws, chosen at run time. Built once; operator() is the real-time step. The
/// observer kinds read a disturbance estimate (the three-argument step; ObserverTracker in
/// observer_tracker.hpp runs the observer); the two-argument step gives them a zero estimate.
class FlatnessController {
 public:
  /// Throws Error for invalid vehicle parameters, non-Hurwitz gains or invalid robust options.
  FlatnessController(ControllerKind kind, const VehicleParameters& vehicle,
                     const ControllerOptions& options = {})
      : kind_(kind), vehicle_(vehicle), options_(options) {
    vehicle.validate();
    validate_gains(options.gains);
    require(std::isfinite(options.attitude_limit) && options.attitude_limit > 0.0 &&
                options.attitude_limit <= 1.5707963267948966,
            "attitude_limit: expected a limit in (0, pi/2] rad, got " +
                std::to_string(options.attitude_limit));
    require(std::isfinite(options.min_thrust_acceleration) &&
                options.min_thrust_acceleration >= 0.0 &&
                options.min_thrust_acceleration < vehicle.gravity,
            "min_thrust_acceleration: expected a value in [0, g) m/s^2, got " +
                std::to_string(options.min_thrust_acceleration));
    require(options.robust.loop_max_iterations >= 1 && options.robust.loop_tolerance > 0.0,
            "robust loop: expected loop_max_iterations >= 1 and loop_tolerance > 0");
    if (robust()) robust_.emplace(options.gains, options.robust);
    cos_limit_ = std::max(std::cos(options.attitude_limit), kMinAttitudeCosine);
  }

  ControllerKind kind() const { return kind_; }
  const VehicleParameters& vehicle() const { return vehicle_; }
  const ControllerOptions& options() const { return options_; }
  bool robust() const { return is_robust(kind_); }
  bool feedforward() const { return is_feedforward(kind_); }
  /// fb_dob, ff_dob: the law reads a disturbance estimate.
  bool observer() const { return has_observer(kind_); }
  /// The robust term (P, options), or nullptr for FB and FF.
  const RobustTerm* robust_term() const { return robust_ ? &*robust_ : nullptr; }

  /// Highest reference derivative the step reads: 6 for the vector robust form with
  /// derivatives along the error model (ERRATA item 21), 4 otherwise.
  int reference_order() const {
    return robust() && options_.robust.form == RobustForm::kVector &&
                   options_.robust.derivatives == RobustDerivatives::kErrorModel
               ? 6
               : 4;
  }

  /// One control step from the measured state X and the reference jet Fd.
  ControlOutput operator()(const ReferenceJet& Fd, const State& X) const noexcept {
    if (observer()) return (*this)(Fd, X, DisturbanceEstimate{});
    ControlOutput out;
    using namespace state_index;
    if (!X.allFinite() || !Fd.leftCols(reference_order() + 1).allFinite()) {
      out.status = ControlStatus::kNonFinite;
      return out;
    }
    if (!(std::cos(X[kTheta]) > cos_limit_) || !(std::cos(X[kPhi]) > cos_limit_)) {
      out.status = ControlStatus::kAttitudeSingular;
      return out;
    }
    const Eigen::Vector3d f(Fd(0, 4), Fd(1, 4), Fd(2, 2));
    const Eigen::Vector3d f_dot(Fd(0, 5), Fd(1, 5), Fd(2, 3));
    const Eigen::Vector3d f_ddot(Fd(0, 6), Fd(1, 6), Fd(2, 4));
    const FeedbackGains& K = options_.gains;
    const bool exact_derivatives = options_.robust.derivatives == RobustDerivatives::kErrorModel;

    VerticalChannel c;
    ReconstructedDerivatives d;
    TrackingError e;
    RobustTermValue r;
    if (!robust()) {
      c = vertical_channel(K, X[kZ], X[kVz], Fd, 0.0, 0.0, 0.0);
      if (!errors_at(X, Fd, c, d, e, out.status)) return out;
      const std::array<double, 3> v = linear_feedback(K, to_array(e), {f[0], f[1], f[2]});
      r.v = Eigen::Vector3d(v[0], v[1], v[2]);
    } else if (options_.robust.form == RobustForm::kPerAxis) {
      // v_r3 depends on (e3, e3') only: compute it and its derivatives first (R1)-(R2).
      TrackingError ez = TrackingError::Zero();
      ez[8] = X[kZ] - Fd(2, 0);
      ez[9] = X[kVz] - Fd(2, 1);
      const RobustTermValue rz =
          robust_->along_error_model(ez, f, f_dot, f_ddot, exact_derivatives ? 2 : 0);
      c = vertical_channel(K, X[kZ], X[kVz], Fd, rz.v_r[2], rz.v_r_dot[2], rz.v_r_ddot[2]);
      if (!errors_at(X, Fd, c, d, e, out.status)) return out;
      r = robust_->along_error_model(e, f, f_dot, f_ddot, 0);
      r.v_r_dot[2] = rz.v_r_dot[2];
      r.v_r_ddot[2] = rz.v_r_ddot[2];
      out.loop_iterations = 0;
    } else if (!solve_vector_loop(X, Fd, f, f_dot, f_ddot, c, d, e, r, out)) {
      return out;
    }
    out.error = e;
    out.v = r.v;
    out.v_r = r.v_r;
    out.xi = r.xi;
    out.v_bar = r.v + r.v_r;
    out.v3_bar_dot = c.v3_bar_dot;
    out.v3_bar_ddot = c.v3_bar_ddot;
    invert(Fd, c, d, out);
    return out;
  }

  /// One step of fb_dob / ff_dob with the observer's estimate w (the other kinds ignore it):
  /// (D1)-(D8) of docs/controllers.md.
  ControlOutput operator()(const ReferenceJet& Fd, const State& X,
                           const DisturbanceEstimate& w) const noexcept {
    if (!observer()) return (*this)(Fd, X);
    ControlOutput out;
    using namespace state_index;
    if (!X.allFinite() || !Fd.leftCols<5>().allFinite() || !w.translational.allFinite() ||
        !w.rotational.allFinite()) {
      out.status = ControlStatus::kNonFinite;
      return out;
    }
    if (!(std::cos(X[kTheta]) > cos_limit_) || !(std::cos(X[kPhi]) > cos_limit_)) {
      out.status = ControlStatus::kAttitudeSingular;
      return out;
    }
    const FeedbackGains& K = options_.gains;
    const double g = vehicle_.gravity;
    // (D1): the vertical channel (V3), (V5), (V6) along the model z'' = v3, then the thrust's
    // share a_z - g = v3 - w_z and its derivatives.
    const VerticalChannel c = vertical_channel(K, X[kZ], X[kVz], Fd, 0.0, 0.0, 0.0);
    VerticalChannel thrust = c;
    thrust.v3_bar = c.v3_bar - w.translational(2, 0);
    thrust.v3_bar_dot = c.v3_bar_dot - w.translational(2, 1);
    thrust.v3_bar_ddot = c.v3_bar_ddot - w.translational(2, 2);
    // The thrust floor (ControllerOptions::min_thrust_acceleration): a thrust acceleration below
    // it is held at it, with zero derivatives (saturated), instead of failing the guard.
    const double floor = options_.min_thrust_acceleration;
    if (floor > 0.0 && !(g + thrust.v3_bar >= floor)) {
      thrust.v3_bar = floor - g;
      thrust.v3_bar_dot = thrust.v3_bar_ddot = 0.0;
    }
    if (!(g + thrust.v3_bar > 0.0)) {
      out.status = ControlStatus::kThrustNotUpward;
      return out;
    }
    // (D2)-(D3): the thrust acceleration the attitude shows, then x'' = a_x + w_x and
    // x''' = a_x' + w_x' (likewise y) for the error.
    ReconstructedDerivatives a;
    if (!feedforward() ||
        options_.feedforward_reconstruction == FeedforwardReconstruction::kQuasiStatic) {
      a = reconstruct_quasi_static(X, thrust.v3_bar, thrust.v3_bar_dot, g);
    } else {
      a = reconstruct_from_thrust_jet(
          X, Fd(0, 2) - w.translational(0, 0), Fd(0, 3) - w.translational(0, 1),
          Fd(1, 2) - w.translational(1, 0), Fd(1, 3) - w.translational(1, 1), g + thrust.v3_bar,
          thrust.v3_bar_dot);
    }
    if (a.status != ControlStatus::kOk) {
      out.status = a.status;
      return out;
    }
    ReconstructedDerivatives full = a;
    full.x2 += w.translational(0, 0);
    full.x3 += w.translational(0, 1);
    full.y2 += w.translational(1, 0);
    full.y3 += w.translational(1, 1);
    const TrackingError e = tracking_error(X, Fd, full, c);
    // (D4): the linear feedback (V1)-(V3) on that error.
    const std::array<double, 3> v = linear_feedback(K, to_array(e), {Fd(0, 4), Fd(1, 4), Fd(2, 2)});
    out.error = e;
    out.v = Eigen::Vector3d(v[0], v[1], v[2]);
    out.v_bar = out.v;
    out.v3_bar_dot = c.v3_bar_dot;
    out.v3_bar_ddot = c.v3_bar_ddot;
    out.disturbance_estimate << w.translational.col(0), w.rotational;
    // (D5)-(D7): invert on the thrust-acceleration jet; FB takes a_x, a_x' from the attitude,
    // FF from the reference minus the estimate.
    const bool ff = feedforward();
    const double x2 = ff ? Fd(0, 2) - w.translational(0, 0) : a.x2;
    const double x3 = ff ? Fd(0, 3) - w.translational(0, 1) : a.x3;
    const double y2 = ff ? Fd(1, 2) - w.translational(1, 0) : a.y2;
    const double y3 = ff ? Fd(1, 3) - w.translational(1, 1) : a.y3;
    const double x4 = v[0] - w.translational(0, 2), y4 = v[1] - w.translational(1, 2);
    Input u;
    u[0] = flat::thrust(vehicle_.mass, x2, y2, thrust.v3_bar, g);
    u[1] = flat::pitch_torque(vehicle_, x2, x3, x4, thrust.v3_bar, thrust.v3_bar_dot,
                              thrust.v3_bar_ddot);
    u[2] = flat::roll_torque(vehicle_, x2, x3, x4, y2, y3, y4, thrust.v3_bar, thrust.v3_bar_dot,
                             thrust.v3_bar_ddot);
    // (D8): what the rotational disturbances leave to the torques.
    u[1] -= vehicle_.inertia_y / vehicle_.arm_length * w.rotational[0];
    u[2] -= vehicle_.inertia_x / vehicle_.arm_length * w.rotational[1];
    finish(u, out);
    return out;
  }

  /// Convenience for a jet of derivatives 0..4 (derivatives 5, 6 taken as zero).
  ControlOutput operator()(const FlatJet& Fd4, const State& X) const noexcept {
    ReferenceJet Fd = ReferenceJet::Zero();
    Fd.leftCols<5>() = Fd4;
    return (*this)(Fd, X);
  }

 private:
  static std::array<double, 10> to_array(const TrackingError& e) {
    std::array<double, 10> a;
    for (int i = 0; i < 10; ++i) a[static_cast<std::size_t>(i)] = e[i];
    return a;
  }

  /// Reconstruction and error for a given vertical channel; false (with status) on a guard.
  bool errors_at(const State& X, const ReferenceJet& Fd, const VerticalChannel& c,
                 ReconstructedDerivatives& d, TrackingError& e, ControlStatus& status) const {
    const double g = vehicle_.gravity;
    if (!(g + c.v3_bar > 0.0)) {
      status = ControlStatus::kThrustNotUpward;
      return false;
    }
    if (!feedforward() ||
        options_.feedforward_reconstruction == FeedforwardReconstruction::kQuasiStatic) {
      d = reconstruct_quasi_static(X, c.v3_bar, c.v3_bar_dot, g);
    } else {
      d = reconstruct_from_applied_thrust(X, Fd, c.v3_bar, c.v3_bar_dot, g);
    }
    if (d.status != ControlStatus::kOk) {
      status = d.status;
      return false;
    }
    e = tracking_error(X, Fd, d, c);
    return true;
  }

  /// The vector form's algebraic loop: find w = (v_r3, v_r3') with w = Phi(w), where Phi maps w
  /// through v3bar, v3bar' -> x'', x''' -> e -> (R3) (ERRATA item 21). Newton's method with a
  /// forward-difference Jacobian; with RobustDerivatives::kZero, w = v_r3 alone.
  bool solve_vector_loop(const State& X, const ReferenceJet& Fd, const Eigen::Vector3d& f,
                         const Eigen::Vector3d& f_dot, const Eigen::Vector3d& f_ddot,
                         VerticalChannel& c, ReconstructedDerivatives& d, TrackingError& e,
                         RobustTermValue& r, ControlOutput& out) const {
    using namespace state_index;
    const FeedbackGains& K = options_.gains;
    const bool exact = options_.robust.derivatives == RobustDerivatives::kErrorModel;
    const int m = exact ? 2 : 1;
    ControlStatus status = ControlStatus::kOk;
    // residual R(w) = Phi(w) - w; false when a guard fails at w
    auto residual = [&](const Eigen::Vector2d& w, Eigen::Vector2d& R) {
      ++out.loop_iterations;
      c = vertical_channel(K, X[kZ], X[kVz], Fd, w[0], exact ? w[1] : 0.0, 0.0);
      if (!errors_at(X, Fd, c, d, e, status)) return false;
      r = robust_->along_error_model(e, f, f_dot, f_ddot, exact ? 1 : 0);
      R[0] = r.v_r[2] - w[0];
      R[1] = exact ? r.v_r_dot[2] - w[1] : 0.0;
      return R.allFinite();
    };
    Eigen::Vector2d w = Eigen::Vector2d::Zero(), R;
    bool converged = false;
    for (int it = 0; it < options_.robust.loop_max_iterations; ++it) {
      if (!residual(w, R)) break;
      if (R.cwiseAbs().maxCoeff() <=
          options_.robust.loop_tolerance * (1.0 + w.cwiseAbs().maxCoeff())) {
        converged = true;
        break;
      }
      Eigen::Matrix2d jac = Eigen::Matrix2d::Identity();
      for (int j = 0; j < m; ++j) {
        const double h = 1e-7 * (1.0 + std::abs(w[j]));
        Eigen::Vector2d wj = w, Rj;
        wj[j] += h;
        if (!residual(wj, Rj)) break;
        jac.col(j) = (Rj - R) / h;
      }
      if (status != ControlStatus::kOk) break;
      const double det = m == 2 ? jac.determinant() : jac(0, 0);
      Eigen::Vector2d step;
      if (std::abs(det) > 1e-12) {
        step = m == 2 ? Eigen::Vector2d(jac.inverse() * R) : Eigen::Vector2d(R[0] / jac(0, 0), 0.0);
      } else {
        step = -R;  // fixed-point step
      }
      w -= step;
    }
    if (status != ControlStatus::kOk) {
      out.status = status;
      return false;
    }
    if (!converged) {
      out.status = ControlStatus::kAlgebraicLoopNotConverged;
      return false;
    }
    // Errors at the converged w (the last residual call), then v_r3'' (R3) along (V4).
    double v_r3_ddot = 0.0;
    if (exact) v_r3_ddot = robust_->along_error_model(e, f, f_dot, f_ddot, 2).v_r_ddot[2];
    c = vertical_channel(K, X[kZ], X[kVz], Fd, w[0], exact ? w[1] : 0.0, v_r3_ddot);
    // v_r (x, y) as evaluated at w; v_r3 = w up to the tolerance.
    r.v_r[2] = w[0];
    return true;
  }

  /// Step 4: the exact inverse on the FB or FF jet.
  void invert(const ReferenceJet& Fd, const VerticalChannel& c, const ReconstructedDerivatives& d,
              ControlOutput& out) const {
    const bool ff = feedforward();
    const double x2 = ff ? Fd(0, 2) : d.x2, x3 = ff ? Fd(0, 3) : d.x3, x4 = out.v_bar[0];
    const double y2 = ff ? Fd(1, 2) : d.y2, y3 = ff ? Fd(1, 3) : d.y3, y4 = out.v_bar[1];
    const double z2 = c.v3_bar, z3 = c.v3_bar_dot, z4 = c.v3_bar_ddot;
    Input u;
    u[0] = flat::thrust(vehicle_.mass, x2, y2, z2, vehicle_.gravity);
    u[1] = flat::pitch_torque(vehicle_, x2, x3, x4, z2, z3, z4);
    u[2] = flat::roll_torque(vehicle_, x2, x3, x4, y2, y3, y4, z2, z3, z4);
    finish(u, out);
  }

  /// The last guards, finite inputs and a positive thrust; then the inputs go out.
  static void finish(const Input& u, ControlOutput& out) noexcept {
    if (!u.allFinite()) {
      out.status = ControlStatus::kNonFinite;
      return;
    }
    if (!(u[0] > 0.0)) {
      out.status = ControlStatus::kThrustNotPositive;
      return;
    }
    out.u = u;
  }

  ControllerKind kind_;
  VehicleParameters vehicle_;
  ControllerOptions options_;
  std::optional<RobustTerm> robust_;
  double cos_limit_ = kMinAttitudeCosine;
};

/// FB: exact feedback linearization by quasi-static feedback (Sec. 5.1).
class FeedbackController : public FlatnessController {
 public:
  explicit FeedbackController(const VehicleParameters& vehicle,
                              const ControllerOptions& options = {})
      : FlatnessController(ControllerKind::kFeedback, vehicle, options) {}
};

/// FF: exact feedforward linearization (Sec. 5.2).
class FeedforwardController : public FlatnessController {
 public:
  explicit FeedforwardController(const VehicleParameters& vehicle,
                                 const ControllerOptions& options = {})
      : FlatnessController(ControllerKind::kFeedforward, vehicle, options) {}
};

/// RFB: FB with the Lyapunov-redesign term (Sec. 6.2, (89)-(91)).
class RobustFeedbackController : public FlatnessController {
 public:
  explicit RobustFeedbackController(const VehicleParameters& vehicle,
                                    const ControllerOptions& options = {})
      : FlatnessController(ControllerKind::kRobustFeedback, vehicle, options) {}
};

/// RFF: FF with the Lyapunov-redesign term (Sec. 6.2, (92)-(94)).
class RobustFeedforwardController : public FlatnessController {
 public:
  explicit RobustFeedforwardController(const VehicleParameters& vehicle,
                                       const ControllerOptions& options = {})
      : FlatnessController(ControllerKind::kRobustFeedforward, vehicle, options) {}
};

/// fb_dob's law: FB inverting on the thrust-acceleration jet F'' - w (docs/controllers.md).
class FeedbackObserverController : public FlatnessController {
 public:
  explicit FeedbackObserverController(const VehicleParameters& vehicle,
                                      const ControllerOptions& options = {})
      : FlatnessController(ControllerKind::kFeedbackObserver, vehicle, options) {}
};

/// ff_dob's law: FF inverting on the reference jet minus the estimate.
class FeedforwardObserverController : public FlatnessController {
 public:
  explicit FeedforwardObserverController(const VehicleParameters& vehicle,
                                         const ControllerOptions& options = {})
      : FlatnessController(ControllerKind::kFeedforwardObserver, vehicle, options) {}
};

}  // namespace flatquad

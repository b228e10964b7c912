// The robust term of the Lyapunov redesign (paper Sec. 6.2, eqs. (72)-(88); ERRATA items 15-21)
// and its time derivatives along the error model.
//
// xi = J^T P e has one component per axis: xi_i = (last row of P_i) e_i (ERRATA item 15), with
// P_i the solution of H_i^T P_i + P_i H_i + q I = 0 (75) for each block of H.
//
// Per-axis form (default, ERRATA item 21):
//   sigma_i = (alpha |v_i| + beta) / (1 - alpha), i = 1, 2;   sigma_3 = beta            (R1)
//   v_ri = -sigma_i s(xi_i)                                                            (R2)
// Vector form (the paper's (74), (83), (87) with ERRATA item 18):
//   sigma = (alpha ||v|| + beta) / (1 - alpha),   v_r = -sigma s(xi)                  (R3)
// Saturations s:
//   boundary layer (88):  s(xi) = xi / max(||xi||, epsilon)      (only C^0)           (R4)
//   smooth:               s(xi) = xi / sqrt(||xi||^2 + epsilon^2) (C-infinity)        (R5)
//
// v_r' and v_r'' (needed for v3bar', v3bar'', ERRATA item 21) are the derivatives of (R1)-(R5)
// along e' = H e + J v_r (V4) with v = f - K e, f = (F1d'''', F2d'''', F3d''), computed by
// evaluating the same template on TimeJet numbers. In the per-axis form v_r3 depends on the z
// errors only, so only F3d up to the 4th derivative is needed; the vector form needs F_d^(5) and
// F_d^(6) as well.
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#pragma once

#include <array>
#include <cmath>
#include <string>

#include <Eigen/Core>

#include "flatquad/control/control_status.hpp"
#include "flatquad/control/controller_options.hpp"
#include "flatquad/control/feedback_law.hpp"
#include "flatquad/control/gains.hpp"
#include "flatquad/control/lyapunov.hpp"
#include "flatquad/control/time_jet.hpp"
#include "flatquad/core/error.hpp"

namespace flatquad {

/// Throws Error when the robust options are out of their domain.
inline void validate_robust_options(const RobustOptions& o) {
  require(std::isfinite(o.alpha) && o.alpha >= 0.0 && o.alpha < 1.0,
          "robust.alpha: expected 0 <= alpha < 1 (sigma has 1 - alpha in the denominator), got " +
              std::to_string(o.alpha));
  require(std::isfinite(o.beta) && o.beta >= 0.0,
          "robust.beta: expected a finite beta >= 0, got " + std::to_string(o.beta));
  require(std::isfinite(o.epsilon) && o.epsilon > 0.0,
          "robust.epsilon: expected a finite boundary layer epsilon > 0, got " +
              std::to_string(o.epsilon));
  require(std::isfinite(o.q_scale) && o.q_scale > 0.0,
          "robust.Q: expected a positive scale of the identity, got " + std::to_string(o.q_scale));
}

/// v_r, its derivatives along (V4), xi and the nominal v, all per axis (x, y, z).
struct RobustTermValue {
  Eigen::Vector3d v_r = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_r_dot = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_r_ddot = Eigen::Vector3d::Zero();
  Eigen::Vector3d xi = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};

/// The robust term (R1)-(R5) for given gains and options. Built once (solves the Lyapunov
/// equations); evaluation allocates nothing and throws nothing.
class RobustTerm {
 public:
  /// Throws Error for non-Hurwitz gains or invalid options.
  RobustTerm(const FeedbackGains& gains, const RobustOptions& options)
      : gains_(gains), options_(options) {
    validate_gains(gains);
    validate_robust_options(options);
    P_x_ =
        solve_lyapunov<4>(companion_matrix(gains.x), options.q_scale * Eigen::Matrix4d::Identity());
    P_y_ =
        solve_lyapunov<4>(companion_matrix(gains.y), options.q_scale * Eigen::Matrix4d::Identity());
    P_z_ =
        solve_lyapunov<2>(companion_matrix(gains.z), options.q_scale * Eigen::Matrix2d::Identity());
  }

  const RobustOptions& options() const { return options_; }
  const FeedbackGains& gains() const { return gains_; }
  const Eigen::Matrix4d& P_x() const { return P_x_; }
  const Eigen::Matrix4d& P_y() const { return P_y_; }
  const Eigen::Matrix2d& P_z() const { return P_z_; }
  /// The full block-diagonal P of (75).
  Eigen::Matrix<double, 10, 10> P() const {
    Eigen::Matrix<double, 10, 10> P = Eigen::Matrix<double, 10, 10>::Zero();
    P.block<4, 4>(0, 0) = P_x_;
    P.block<4, 4>(4, 4) = P_y_;
    P.block<2, 2>(8, 8) = P_z_;
    return P;
  }

  /// (R1)-(R5) on any scalar (double or TimeJet): v_r from e and the nominal v; writes xi.
  template <class S>
  std::array<S, 3> evaluate(const std::array<S, 10>& e, const std::array<S, 3>& v,
                            std::array<S, 3>& xi) const noexcept {
    xi[0] = P_x_(3, 0) * e[0] + P_x_(3, 1) * e[1] + P_x_(3, 2) * e[2] + P_x_(3, 3) * e[3];
    xi[1] = P_y_(3, 0) * e[4] + P_y_(3, 1) * e[5] + P_y_(3, 2) * e[6] + P_y_(3, 3) * e[7];
    xi[2] = P_z_(1, 0) * e[8] + P_z_(1, 1) * e[9];
    const double a = options_.alpha, b = options_.beta, eps = options_.epsilon;
    const bool smooth = options_.saturation == RobustSaturation::kSmooth;
    std::array<S, 3> v_r;
    if (options_.form == RobustForm::kPerAxis) {
      for (int i = 0; i < 3; ++i) {
        const std::size_t k = static_cast<std::size_t>(i);
        const S sigma = i < 2 ? (a * abs_(v[k]) + b) * (1.0 / (1.0 - a)) : S(b);
        S s;
        if (smooth) {
          s = xi[k] / sqrt_(xi[k] * xi[k] + eps * eps);
        } else {
          const S m = abs_(xi[k]);
          s = value_of(m) >= eps ? xi[k] / m : xi[k] * (1.0 / eps);
        }
        v_r[k] = -(sigma * s);
      }
    } else {
      const S vn = sqrt_(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      const S sigma = (a * vn + b) * (1.0 / (1.0 - a));
      const S n2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
      S denominator;
      if (smooth) {
        denominator = sqrt_(n2 + eps * eps);
      } else {
        const S n = sqrt_(n2);
        denominator = value_of(n) >= eps ? n : S(eps);
      }
      const S gain = sigma / denominator;
      for (std::size_t k = 0; k < 3; ++k) v_r[k] = -(gain * xi[k]);
    }
    return v_r;
  }

  /// v_r and, for order >= 1, 2, its first and second derivatives along the error model (V4),
  /// from the error e and the feedforward jets f, f', f'' (f = (F1d'''', F2d'''', F3d'')).
  RobustTermValue along_error_model(const TrackingError& e, const Eigen::Vector3d& f,
                                    const Eigen::Vector3d& f_dot, const Eigen::Vector3d& f_ddot,
                                    int order) const noexcept {
    RobustTermValue out;
    std::array<double, 10> e0;
    for (int i = 0; i < 10; ++i) e0[static_cast<std::size_t>(i)] = e[i];
    const std::array<double, 3> f0{f[0], f[1], f[2]};
    const std::array<double, 3> v0 = linear_feedback(gains_, e0, f0);
    std::array<double, 3> xi0;
    const std::array<double, 3> vr0 = evaluate(e0, v0, xi0);
    for (int i = 0; i < 3; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      out.v_r[i] = vr0[k];
      out.xi[i] = xi0[k];
      out.v[i] = v0[k];
    }
    if (order < 1) return out;
    const std::array<double, 10> e1 = error_model_rate(gains_, e0, vr0);
    std::array<TimeJet<1>, 10> E1;
    for (std::size_t i = 0; i < 10; ++i) {
      E1[i][0] = e0[i];
      E1[i][1] = e1[i];
    }
    std::array<TimeJet<1>, 3> F1, xi1;
    for (int i = 0; i < 3; ++i) {
      F1[static_cast<std::size_t>(i)][0] = f[i];
      F1[static_cast<std::size_t>(i)][1] = f_dot[i];
    }
    const std::array<TimeJet<1>, 3> vr1 = evaluate(E1, linear_feedback(gains_, E1, F1), xi1);
    std::array<double, 3> vr_dot;
    for (std::size_t k = 0; k < 3; ++k) vr_dot[k] = vr1[k][1];
    for (int i = 0; i < 3; ++i) out.v_r_dot[i] = vr_dot[static_cast<std::size_t>(i)];
    if (order < 2) return out;
    const std::array<double, 10> e2 = error_model_rate(gains_, e1, vr_dot);
    std::array<TimeJet<2>, 10> E2;
    for (std::size_t i = 0; i < 10; ++i) {
      E2[i][0] = e0[i];
      E2[i][1] = e1[i];
      E2[i][2] = e2[i];
    }
    std::array<TimeJet<2>, 3> F2, xi2;
    for (int i = 0; i < 3; ++i) {
      F2[static_cast<std::size_t>(i)][0] = f[i];
      F2[static_cast<std::size_t>(i)][1] = f_dot[i];
      F2[static_cast<std::size_t>(i)][2] = f_ddot[i];
    }
    const std::array<TimeJet<2>, 3> vr2 = evaluate(E2, linear_feedback(gains_, E2, F2), xi2);
    for (int i = 0; i < 3; ++i) out.v_r_ddot[i] = vr2[static_cast<std::size_t>(i)][2];
    return out;
  }

 private:
  static double abs_(double x) { return std::abs(x); }
  template <int N>
  static TimeJet<N> abs_(const TimeJet<N>& x) {
    return abs(x);
  }
  static double sqrt_(double x) { return std::sqrt(x); }
  template <int N>
  static TimeJet<N> sqrt_(const TimeJet<N>& x) {
    return sqrt(x);
  }

  FeedbackGains gains_;
  RobustOptions options_;
  Eigen::Matrix4d P_x_ = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d P_y_ = Eigen::Matrix4d::Identity();
  Eigen::Matrix2d P_z_ = Eigen::Matrix2d::Identity();
};

}  // namespace flatquad

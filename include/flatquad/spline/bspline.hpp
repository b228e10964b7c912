// B-spline basis functions, their derivatives, and one flat output as a B-spline (paper eq. (33)).
//
//   F(t) = sum_k B_{k,r}(tau(t)) alpha_k,    tau = (2 t - (tf + t0)) / (tf - t0)   (eqs. (33),
//   (34))
//
// Basis derivatives come from the Cox-de Boor recurrence in the form of Piegl and Tiller's
// algorithm A2.3 ("The NURBS Book", 2nd ed.), with respect to tau. Physical-time derivatives
// follow from the chain rule d^k/dt^k = c^k d^k/dtau^k with c = dtau/dt = 2 / (tf - t0).
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "flatquad/core/error.hpp"
#include "flatquad/spline/knot_vector.hpp"

namespace flatquad {

/// Marks a spline order chosen at run time (up to kMaxSplineOrder) instead of compile time.
inline constexpr int kDynamicOrder = -1;

/// Values and tau-derivatives of the r basis functions that are nonzero at tau.
///
/// Writes out[k * r + j] = d^k B_{first + j} / dtau^k for k = 0..max_derivative, j = 0..r-1, and
/// returns `first`, the index of the first nonzero basis function. Derivatives of order >= r are
/// zero. `Order` fixes r at compile time (it must equal kv.order()); kDynamicOrder reads it from
/// the knot vector. Never allocates.
template <int Order = kDynamicOrder>
int basis_derivatives(const KnotVector& kv, double tau, int max_derivative, double* out) {
  constexpr int kCap = Order == kDynamicOrder ? kMaxSplineOrder : Order;
  static_assert(Order == kDynamicOrder || (Order >= 2 && Order <= kMaxSplineOrder),
                "spline order out of range");
  const int order = Order == kDynamicOrder ? kv.order() : Order;
  const int p = order - 1;
  const int span = kv.find_span(tau);
  const std::vector<double>& U = kv.knots();
  const auto knot = [&U](int i) { return U[static_cast<std::size_t>(i)]; };

  std::array<double, kCap * kCap> ndu{};
  std::array<double, kCap> left{}, right{};
  const auto NDU = [&ndu](int i, int j) -> double& {
    return ndu[static_cast<std::size_t>(i * kCap + j)];
  };
  NDU(0, 0) = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[static_cast<std::size_t>(j)] = tau - knot(span + 1 - j);
    right[static_cast<std::size_t>(j)] = knot(span + j) - tau;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      NDU(j, r) = right[static_cast<std::size_t>(r + 1)] + left[static_cast<std::size_t>(j - r)];
      const double temp = NDU(r, j - 1) / NDU(j, r);
      NDU(r, j) = saved + right[static_cast<std::size_t>(r + 1)] * temp;
      saved = left[static_cast<std::size_t>(j - r)] * temp;
    }
    NDU(j, j) = saved;
  }
  // [=]: order is a constant for compile-time orders (clang warns about an explicit capture)
  const auto OUT = [=](int k, int j) -> double& { return out[k * order + j]; };
  for (int j = 0; j <= p; ++j) OUT(0, j) = NDU(j, p);

  const int n = max_derivative < p ? max_derivative : p;
  std::array<double, 2 * kCap> a{};
  const auto A = [&a](int s, int j) -> double& {
    return a[static_cast<std::size_t>(s * kCap + j)];
  };
  for (int r = 0; r <= p; ++r) {
    int s1 = 0, s2 = 1;
    A(0, 0) = 1.0;
    for (int k = 1; k <= n; ++k) {
      double d = 0.0;
      const int rk = r - k, pk = p - k;
      if (r >= k) {
        A(s2, 0) = A(s1, 0) / NDU(pk + 1, rk);
        d = A(s2, 0) * NDU(rk, pk);
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        A(s2, j) = (A(s1, j) - A(s1, j - 1)) / NDU(pk + 1, rk + j);
        d += A(s2, j) * NDU(rk + j, pk);
      }
      if (r <= pk) {
        A(s2, k) = -A(s1, k - 1) / NDU(pk + 1, r);
        d += A(s2, k) * NDU(r, pk);
      }
      OUT(k, r) = d;
      std::swap(s1, s2);
    }
  }
  double factor = p;
  for (int k = 1; k <= n; ++k) {
    for (int j = 0; j <= p; ++j) OUT(k, j) *= factor;
    factor *= (p - k);
  }
  for (int k = n + 1; k <= max_derivative; ++k) {
    for (int j = 0; j <= p; ++j) OUT(k, j) = 0.0;
  }
  return span - p;
}

/// One scalar B-spline over the physical time interval [t0, tf] (a flat output, eq. (33)).
///
/// Invariants: tf > t0; control_points().size() == knots().num_control_points().
class BSpline {
 public:
  BSpline() = default;
  BSpline(KnotVector knots, Eigen::VectorXd control_points, double t0, double tf)
      : knots_(std::move(knots)), control_points_(std::move(control_points)), t0_(t0), tf_(tf) {
    require(std::isfinite(t0) && std::isfinite(tf) && tf > t0,
            "BSpline: expected finite t0 < tf, got t0 = " + std::to_string(t0) +
                ", tf = " + std::to_string(tf));
    require(control_points_.size() == knots_.num_control_points(),
            "BSpline: expected " + std::to_string(knots_.num_control_points()) +
                " control points, got " + std::to_string(control_points_.size()));
  }

  const KnotVector& knots() const { return knots_; }
  const Eigen::VectorXd& control_points() const { return control_points_; }
  Eigen::VectorXd& control_points() { return control_points_; }
  double t0() const { return t0_; }
  double tf() const { return tf_; }
  double duration() const { return tf_ - t0_; }

  /// tau(t) of eq. (34).
  double to_tau(double t) const { return (2.0 * t - (tf_ + t0_)) / (tf_ - t0_); }
  /// Inverse of eq. (34).
  double to_time(double tau) const { return 0.5 * ((tf_ - t0_) * tau + (tf_ + t0_)); }
  /// Chain-rule factor c = dtau/dt = 2 / (tf - t0); d^k/dt^k = c^k d^k/dtau^k.
  double time_scale() const { return 2.0 / (tf_ - t0_); }

  /// d^k F / dt^k at t, for k = 0..max_derivative, into out[0..max_derivative]. t is clamped to
  /// [t0, tf]; derivatives of order >= r are zero.
  void evaluate(double t, int max_derivative, double* out) const {
    std::array<double, kMaxSplineOrder * kMaxSplineOrder> basis{};
    const int r = knots_.order();
    const int computed = max_derivative < r - 1 ? max_derivative : r - 1;
    const int first = basis_derivatives(knots_, to_tau(t), computed, basis.data());
    const double c = time_scale();
    double scale = 1.0;
    for (int k = 0; k <= computed; ++k) {
      double sum = 0.0;
      for (int j = 0; j < r; ++j) {
        sum += basis[static_cast<std::size_t>(k * r + j)] * control_points_[first + j];
      }
      out[k] = scale * sum;
      scale *= c;
    }
    for (int k = computed + 1; k <= max_derivative; ++k) out[k] = 0.0;
  }

  /// d^k F / dt^k at t.
  double evaluate(double t, int derivative = 0) const {
    if (derivative >= knots_.order()) return 0.0;
    std::array<double, kMaxSplineOrder> values{};
    evaluate(t, derivative, values.data());
    return values[static_cast<std::size_t>(derivative)];
  }

 private:
  KnotVector knots_;
  Eigen::VectorXd control_points_;
  double t0_ = 0.0;
  double tf_ = 1.0;
};

}  // namespace flatquad

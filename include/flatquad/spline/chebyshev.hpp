// Chebyshev pseudospectral tools on the Chebyshev-Gauss-Lobatto (CGL) points of eq. (35):
// barycentric weights, the differentiation matrix, Clenshaw-Curtis quadrature weights and
// barycentric interpolation. The full-state collocation baseline
// (planning/full_collocation/, docs/full-collocation.md) is built on them.
//
// Everything works on the n CGL points in increasing order, tau_k = -cos(pi k / (n - 1)), the
// order chebyshev_gauss_lobatto_points(n) returns (the paper's eq. (35) lists them decreasingly).
//
//   (C1) barycentric weights   w_k = (-1)^k delta_k,  delta_0 = delta_(n-1) = 1/2, else 1
//   (C2) interpolant           p(tau) = [sum_k w_k f_k / (tau - tau_k)]
//                                       / [sum_k w_k / (tau - tau_k)]
//   (C3) differentiation       D_kj = (w_j / w_k) / (tau_k - tau_j)  (j != k),
//                              D_kk = -sum_(j != k) D_kj
//   (C4) Clenshaw-Curtis       integral_(-1)^1 f dtau ~= sum_k c_k f(tau_k)
//
// (D f)_k is the exact derivative at tau_k of the interpolating polynomial of degree n - 1, so D
// differentiates polynomials of degree < n exactly; (C4) integrates them exactly. The diagonal of
// (C3) uses the "negative sum trick", which keeps D * constant == 0 to rounding.
#pragma once

#include <cmath>
#include <string>

#include <Eigen/Core>

#include "flatquad/core/error.hpp"
#include "flatquad/spline/collocation.hpp"

namespace flatquad {

/// (C1) Barycentric weights of the n ascending CGL points (n >= 2). Any common factor cancels in
/// (C2) and (C3).
inline Eigen::VectorXd chebyshev_barycentric_weights(int n) {
  require(n >= 2, "Chebyshev weights: expected at least 2 points, got " + std::to_string(n));
  Eigen::VectorXd w(n);
  for (int k = 0; k < n; ++k) w[k] = (k % 2 == 0) ? 1.0 : -1.0;
  w[0] *= 0.5;
  w[n - 1] *= 0.5;
  return w;
}

/// (C3) The n x n differentiation matrix on the ascending CGL points with respect to tau:
/// (D f)_k = p'(tau_k) for the polynomial p of degree n - 1 through (tau_j, f_j).
inline Eigen::MatrixXd chebyshev_differentiation_matrix(int n) {
  const Eigen::VectorXd tau = chebyshev_gauss_lobatto_points(n);
  const Eigen::VectorXd w = chebyshev_barycentric_weights(n);
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < n; ++k) {
    double diagonal = 0.0;
    for (int j = 0; j < n; ++j) {
      if (j == k) continue;
      D(k, j) = (w[j] / w[k]) / (tau[k] - tau[j]);
      diagonal -= D(k, j);
    }
    D(k, k) = diagonal;
  }
  return D;
}

/// (C4) Clenshaw-Curtis weights of the n ascending CGL points on [-1, 1] (they sum to 2).
/// Exact for polynomials of degree < n (degree n too when n is odd, by symmetry).
inline Eigen::VectorXd clenshaw_curtis_weights(int n) {
  require(n >= 2, "Clenshaw-Curtis weights: expected at least 2 points, got " + std::to_string(n));
  const int N = n - 1;
  const double pi = std::acos(-1.0);
  Eigen::VectorXd c(n);
  if (N == 1) {
    c << 1.0, 1.0;
    return c;
  }
  // Trefethen, Spectral Methods in MATLAB (2000), clencurt.m, on theta_k = pi k / N.
  const double end = (N % 2 == 0) ? 1.0 / (N * N - 1.0) : 1.0 / (N * N);
  c[0] = end;
  c[N] = end;
  for (int k = 1; k < N; ++k) {
    const double theta = pi * k / N;
    double v = 1.0;
    const int half = (N % 2 == 0) ? N / 2 - 1 : (N - 1) / 2;
    for (int j = 1; j <= half; ++j) v -= 2.0 * std::cos(2.0 * j * theta) / (4.0 * j * j - 1.0);
    if (N % 2 == 0) v -= std::cos(N * theta) / (N * N - 1.0);
    c[k] = 2.0 * v / N;
  }
  // The weights are symmetric, so the order of the points (decreasing in clencurt.m) is moot;
  // symmetrize against rounding.
  for (int k = 0; k < n / 2; ++k) {
    const double m = 0.5 * (c[k] + c[N - k]);
    c[k] = m;
    c[N - k] = m;
  }
  return c;
}

/// (C2) Barycentric evaluation of the polynomial through (nodes_k, values(:, k)) at tau: writes
/// one entry per row of `values` into `out` (size values.rows()). Exact at the nodes. Does not
/// allocate.
template <class DerivedValues, class DerivedOut>
void barycentric_interpolate(const Eigen::VectorXd& nodes, const Eigen::VectorXd& weights,
                             const Eigen::MatrixBase<DerivedValues>& values, double tau,
                             Eigen::MatrixBase<DerivedOut>& out) {
  const Eigen::Index n = nodes.size();
  for (Eigen::Index k = 0; k < n; ++k) {
    if (tau == nodes[k]) {
      out = values.col(k);
      return;
    }
  }
  out.setZero();
  double denominator = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    const double c = weights[k] / (tau - nodes[k]);
    denominator += c;
    out += c * values.col(k);
  }
  out /= denominator;
}

/// A vector-valued Chebyshev interpolant on [t0, tf]: rows are components, columns the values at
/// the ascending CGL points mapped by eq. (34). Derivatives come from the differentiation matrix,
/// so derivative(k) is the exact k-th time derivative of the interpolating polynomial.
class ChebyshevInterpolant {
 public:
  ChebyshevInterpolant() = default;

  /// values: one row per component, one column per CGL point (at least 2).
  ChebyshevInterpolant(const Eigen::MatrixXd& values, double t0, double tf)
      : values_(values), t0_(t0), tf_(tf) {
    require(values.cols() >= 2, "ChebyshevInterpolant: expected at least 2 points, got " +
                                    std::to_string(values.cols()));
    require(std::isfinite(t0) && std::isfinite(tf) && tf > t0,
            "ChebyshevInterpolant: expected a finite interval t0 < tf");
    nodes_ = chebyshev_gauss_lobatto_points(static_cast<int>(values.cols()));
    weights_ = chebyshev_barycentric_weights(static_cast<int>(values.cols()));
  }

  int num_points() const { return static_cast<int>(values_.cols()); }
  int num_components() const { return static_cast<int>(values_.rows()); }
  double t0() const { return t0_; }
  double tf() const { return tf_; }
  const Eigen::MatrixXd& node_values() const { return values_; }

  /// Physical time of CGL point k.
  double node_time(int k) const { return t0_ + 0.5 * (tf_ - t0_) * (nodes_[k] + 1.0); }

  /// The interpolant of the k-th time derivative (values D^k f (2 / (tf - t0))^k at the nodes).
  ChebyshevInterpolant derivative(int order = 1) const {
    const Eigen::MatrixXd D = chebyshev_differentiation_matrix(num_points());
    Eigen::MatrixXd v = values_;
    const double scale = 2.0 / (tf_ - t0_);
    for (int k = 0; k < order; ++k) v = scale * (v * D.transpose());
    return ChebyshevInterpolant(v, t0_, tf_);
  }

  /// Writes the components at time t (clamped to [t0, tf]) into out (size num_components()).
  template <class DerivedOut>
  void evaluate(double t, Eigen::MatrixBase<DerivedOut>& out) const {
    const double tc = std::min(std::max(t, t0_), tf_);
    const double tau = std::min(1.0, std::max(-1.0, (2.0 * tc - (tf_ + t0_)) / (tf_ - t0_)));
    barycentric_interpolate(nodes_, weights_, values_, tau, out);
  }

  Eigen::VectorXd operator()(double t) const {
    Eigen::VectorXd out(values_.rows());
    evaluate(t, out);
    return out;
  }

 private:
  Eigen::MatrixXd values_;
  Eigen::VectorXd nodes_, weights_;
  double t0_ = 0.0, tf_ = 1.0;
};

}  // namespace flatquad

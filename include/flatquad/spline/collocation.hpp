// Collocation points and collocation matrices, paper Sec. 4.3, eqs. (35)-(37).
//
// Points live on the normalized time tau in [-1, 1] (eq. (34)) and are returned in increasing
// order. The collocation matrix maps the control points of one flat output to its values and tau-
// derivatives at the points; physical-time derivatives need the factor c^k, c = 2 / (tf - t0).
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "flatquad/core/error.hpp"
#include "flatquad/spline/bspline.hpp"

namespace flatquad {

enum class NodeDistribution {
  kChebyshevGaussLobatto,  ///< tau_k = -cos(pi k / (n - 1)), the extrema of T_(n-1), eq. (35)
  kUniform,                ///< tau_k = -1 + 2 k / (n - 1)
};

/// The n Chebyshev-Gauss-Lobatto points of eq. (35) in increasing order; n >= 2. The paper's
/// cos(pi k / N), k = 0..N, are these with N = n - 1, listed from +1 down to -1.
inline Eigen::VectorXd chebyshev_gauss_lobatto_points(int n) {
  require(n >= 2, "collocation points: expected at least 2, got " + std::to_string(n));
  Eigen::VectorXd tau(n);
  const double pi = std::acos(-1.0);
  for (int k = 0; k < n; ++k) tau[k] = -std::cos(pi * k / (n - 1));
  tau[0] = -1.0;
  tau[n - 1] = 1.0;
  // Symmetrize so the middle point of an odd count is exactly 0.
  for (int k = 0; k < n / 2; ++k) {
    const double m = 0.5 * (tau[n - 1 - k] - tau[k]);
    tau[k] = -m;
    tau[n - 1 - k] = m;
  }
  if (n % 2 == 1) tau[n / 2] = 0.0;
  return tau;
}

/// n uniformly spaced points on [-1, 1], both ends included; n >= 2.
inline Eigen::VectorXd uniform_points(int n) {
  require(n >= 2, "collocation points: expected at least 2, got " + std::to_string(n));
  Eigen::VectorXd tau(n);
  for (int k = 0; k < n; ++k) tau[k] = -1.0 + 2.0 * k / (n - 1);
  tau[n - 1] = 1.0;
  return tau;
}

inline Eigen::VectorXd collocation_points(int n, NodeDistribution distribution) {
  return distribution == NodeDistribution::kUniform ? uniform_points(n)
                                                    : chebyshev_gauss_lobatto_points(n);
}

/// The collocation matrix B_c of eq. (37) for one flat output.
///
/// Row j * (max_derivative + 1) + k holds d^k B_i / dtau^k (tau_j) for every control point i, so
/// B_c * alpha stacks [F(tau_0), F'(tau_0), ..., F^(max)(tau_0), F(tau_1), ...] as in eq. (37).
/// Each row has at most r nonzeros (local support), hence the sparse type.
inline Eigen::SparseMatrix<double, Eigen::RowMajor> collocation_matrix(const KnotVector& knots,
                                                                       const Eigen::VectorXd& tau,
                                                                       int max_derivative) {
  require(max_derivative >= 0, "collocation matrix: expected max_derivative >= 0");
  const int r = knots.order();
  const int rows_per_point = max_derivative + 1;
  Eigen::SparseMatrix<double, Eigen::RowMajor> Bc(tau.size() * rows_per_point,
                                                  knots.num_control_points());
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(tau.size() * rows_per_point * r));
  std::vector<double> basis(static_cast<std::size_t>(rows_per_point * r));
  for (Eigen::Index j = 0; j < tau.size(); ++j) {
    const int first = basis_derivatives(knots, tau[j], max_derivative, basis.data());
    for (int k = 0; k < rows_per_point; ++k) {
      for (int i = 0; i < r; ++i) {
        const double value = basis[static_cast<std::size_t>(k * r + i)];
        if (value != 0.0) {
          triplets.emplace_back(static_cast<int>(j) * rows_per_point + k, first + i, value);
        }
      }
    }
  }
  Bc.setFromTriplets(triplets.begin(), triplets.end());
  return Bc;
}

}  // namespace flatquad

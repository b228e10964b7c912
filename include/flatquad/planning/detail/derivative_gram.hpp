// The Gram matrix of the k-th tau-derivatives of a spline's basis: Q_k = int_{-1}^{1} B^(k)
// B^(k)T dtau, integrated exactly by Gauss-Legendre (the integrand has degree 2 (r - 1 - k) on
// each knot interval, so r - k points suffice). The minimum-derivative cost (P4)
// (planning/flat/detail/derivative_cost.hpp) and the obstacle-free first guess
// (planning/initial_guess.hpp) are quadratic forms in it.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>

#include <Eigen/Core>

#include "flatquad/planning/detail/gauss_legendre.hpp"
#include "flatquad/spline/bspline.hpp"
#include "flatquad/spline/knot_vector.hpp"

namespace flatquad {

/// Q_k (one axis, Nc x Nc) for derivative order k = `order` in 0..4.
inline Eigen::MatrixXd derivative_gram_matrix(const KnotVector& knots, int order) {
  constexpr int kOrders = 5;
  const int k = order, r = knots.order(), nc = knots.num_control_points();
  const QuadratureRule rule = composite_gauss_legendre(knots.breakpoints(), std::max(1, r - k));
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(nc, nc);
  std::array<double, kOrders * kMaxSplineOrder> b{};
  for (std::size_t q = 0; q < rule.nodes.size(); ++q) {
    const int first = basis_derivatives(knots, rule.nodes[q], k, b.data());
    for (int j = 0; j < r; ++j) {
      for (int l = 0; l < r; ++l) {
        Q(first + j, first + l) += rule.weights[q] * b[static_cast<std::size_t>(k * r + j)] *
                                   b[static_cast<std::size_t>(k * r + l)];
      }
    }
  }
  return Q;
}

}  // namespace flatquad

// The minimum-derivative cost of the flat NLP as an exact quadratic form in its free variables
// (docs/planner.md, (P4)):
//
//   J = s(T) (y^T Q_y y + 2 b^T y + c0),   s(T) = (T/2) (2/T)^(2k) = 2^(2k-1) T^(1-2k),
//
// with Q_k = int_{-1}^{1} B^(k) B^(k)T dtau per axis, integrated exactly by Gauss-Legendre
// (the integrand has degree 2 (r - 1 - k) on each knot interval, so r - k points suffice), and
// alpha = G y + g0 substituted: Q_y = G^T Q G, b = G^T Q g0, c0 = g0^T Q g0.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <map>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "flatquad/planning/detail/derivative_gram.hpp"
#include "flatquad/planning/flat/detail/control_point_map.hpp"
#include "flatquad/spline/bspline.hpp"
#include "flatquad/spline/knot_vector.hpp"

namespace flatquad::detail {

/// One entry of the lower triangle of Q_y.
struct QuadraticEntry {
  int v = 0, w = 0;  ///< v >= w, indices into y
  double q = 0.0;
  int position = 0;  ///< Hessian value index (assigned with the Hessian's structure)
};

struct DerivativeCostForm {
  std::vector<QuadraticEntry> quadratic;  ///< lower triangle of G^T Q G
  std::vector<double> linear;             ///< b = G^T Q g0
  double constant = 0.0;                  ///< c0 = g0^T Q g0
};

/// The quadratic form of the integral of |F^(k)|^2 over tau, k = `order`, in y.
inline DerivativeCostForm derivative_cost_form(const KnotVector& knots, const ControlPointMap& map,
                                               int order) {
  const int r = knots.order(), nc = knots.num_control_points();
  const Eigen::MatrixXd Q = derivative_gram_matrix(knots, order);
  // In y: alpha = G y + g0 gives y^T (G^T Q G) y + 2 (G^T Q g0)^T y + g0^T Q g0.
  DerivativeCostForm form;
  std::map<std::pair<int, int>, double> qy;
  form.linear.assign(static_cast<std::size_t>(map.num_free), 0.0);
  for (int a = 0; a < 3; ++a) {
    for (int j = 0; j < nc; ++j) {
      const ControlPointDependency& dj = map.dependency[static_cast<std::size_t>(a * nc + j)];
      for (int l = std::max(0, j - r + 1); l <= std::min(nc - 1, j + r - 1); ++l) {
        const double q = Q(j, l);
        if (q == 0.0) continue;
        const ControlPointDependency& dl = map.dependency[static_cast<std::size_t>(a * nc + l)];
        form.constant += dj.offset * q * dl.offset;
        for (std::size_t u = 0; u < dj.vars.size(); ++u) {
          form.linear[static_cast<std::size_t>(dj.vars[u])] += dj.coefs[u] * q * dl.offset;
          for (std::size_t w = 0; w < dl.vars.size(); ++w) {
            const int V = dj.vars[u], W = dl.vars[w];
            if (V >= W) qy[{V, W}] += dj.coefs[u] * q * dl.coefs[w];
          }
        }
      }
    }
  }
  for (const auto& [key, q] : qy) {
    if (q != 0.0) form.quadratic.push_back(QuadraticEntry{key.first, key.second, q, 0});
  }
  return form;
}

/// d^m/dT^m of s(T) = 2^(2k-1) T^(1-2k) (m = 0, 1, 2), k = `order`.
inline double derivative_cost_scale(int order, double T, int m) {
  const int k = order;
  const double p = 1.0 - 2.0 * k;
  double s = std::pow(2.0, 2.0 * k - 1.0) * std::pow(T, p);
  if (m >= 1) s *= p / T;
  if (m >= 2) s *= (p - 1.0) / T;
  return s;
}

}  // namespace flatquad::detail

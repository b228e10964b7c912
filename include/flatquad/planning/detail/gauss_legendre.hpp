// Gauss-Legendre quadrature on [-1, 1] and on the knot intervals of a spline.
//
// n nodes integrate polynomials of degree 2n - 1 exactly. The planner uses them for the
// minimum-derivative cost (an exact quadratic form, docs/planner.md eq. (P4)) and for the
// minimum-effort integral (118) (docs/planner.md eq. (P6)).
#pragma once

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "flatquad/core/error.hpp"

namespace flatquad {

struct QuadratureRule {
  std::vector<double> nodes;    ///< increasing
  std::vector<double> weights;  ///< positive, summing to the interval length
};

/// The n-point Gauss-Legendre rule on [-1, 1] (n >= 1), by Newton's method on P_n from the
/// Tricomi initial guesses; nodes and weights to about machine precision.
inline QuadratureRule gauss_legendre(int n) {
  require(n >= 1 && n <= 1000,
          "Gauss-Legendre: expected a number of points in [1, 1000], got " + std::to_string(n));
  QuadratureRule rule;
  rule.nodes.resize(static_cast<std::size_t>(n));
  rule.weights.resize(static_cast<std::size_t>(n));
  const double pi = std::acos(-1.0);
  for (int i = 0; i < (n + 1) / 2; ++i) {
    // i-th largest root
    double x = std::cos(pi * (i + 0.75) / (n + 0.5));
    double dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = x;  // after the loop: p0 = P_(n-1)(x), p1 = P_n(x)
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (x * p1 - p0) / (x * x - 1.0);  // P_n'(x)
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) <= 1e-16) break;
    }
    {
      double p0 = 1.0, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (x * p1 - p0) / (x * x - 1.0);
    }
    const double w = 2.0 / ((1.0 - x * x) * dp * dp);
    rule.nodes[static_cast<std::size_t>(n - 1 - i)] = x;
    rule.nodes[static_cast<std::size_t>(i)] = -x;
    rule.weights[static_cast<std::size_t>(n - 1 - i)] = w;
    rule.weights[static_cast<std::size_t>(i)] = w;
  }
  if (n % 2 == 1) rule.nodes[static_cast<std::size_t>(n / 2)] = 0.0;
  return rule;
}

/// The n-point Gauss-Legendre rule on each interval [b_i, b_(i+1)] of the increasing breakpoints
/// b (at least two), concatenated: exact for piecewise polynomials of degree 2n - 1 on them.
inline QuadratureRule composite_gauss_legendre(const std::vector<double>& breakpoints, int n) {
  require(breakpoints.size() >= 2, "composite Gauss-Legendre: expected at least 2 breakpoints");
  const QuadratureRule base = gauss_legendre(n);
  QuadratureRule rule;
  rule.nodes.reserve((breakpoints.size() - 1) * base.nodes.size());
  rule.weights.reserve(rule.nodes.capacity());
  for (std::size_t i = 0; i + 1 < breakpoints.size(); ++i) {
    const double a = breakpoints[i], b = breakpoints[i + 1];
    require(b > a, "composite Gauss-Legendre: breakpoints must increase");
    for (std::size_t q = 0; q < base.nodes.size(); ++q) {
      rule.nodes.push_back(0.5 * (a + b) + 0.5 * (b - a) * base.nodes[q]);
      rule.weights.push_back(0.5 * (b - a) * base.weights[q]);
    }
  }
  return rule;
}

}  // namespace flatquad

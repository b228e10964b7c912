// An independent reference for the distance to a superellipsoid level surface: the same KKT
// conditions as geometry/detail/projection.hpp, solved by nested bisection (slow, robust) instead
// of Newton's and the Illinois method. Tests compare the library's fast projection against it.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

#include <Eigen/Core>

#include "flatquad/geometry/superellipsoid.hpp"

namespace flatquad::testing {

// sum (|v_i| / a_i)^e_i by std::pow.
inline double reference_sum(const ConstraintSurface& s, const Eigen::Vector3d& v) {
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) sum += std::pow(std::abs(v[i]) / s.semi_axes[i], s.exponents[i]);
  return sum;
}

// v + mu k v^(e-1) = u for v in [0, u] by bisection (the left side increases).
inline double reference_shrink(double u, double mu, double k, double e) {
  double lo = 0.0, hi = u;
  for (int it = 0; it < 80 && hi - lo > 1e-15 * (1.0 + u); ++it) {
    const double v = 0.5 * (lo + hi);
    (v + mu * k * std::pow(v, e - 1.0) > u ? hi : lo) = v;
  }
  return 0.5 * (lo + hi);
}

/// Euclidean distance from p (outside: reference_sum(p - c) > level) to the surface, by
/// bisection on the multiplier mu >= 0 (the sum decreases monotonically in mu).
inline double reference_outside_distance(const ConstraintSurface& s, const Eigen::Vector3d& p) {
  const Eigen::Vector3d u = (p - s.center).cwiseAbs();
  std::array<double, 3> k{};
  for (int i = 0; i < 3; ++i) {
    k[static_cast<std::size_t>(i)] = s.exponents[i] / std::pow(s.semi_axes[i], s.exponents[i]);
  }
  auto point = [&](double mu) {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) {
      v[i] = reference_shrink(u[i], mu, k[static_cast<std::size_t>(i)], s.exponents[i]);
    }
    return v;
  };
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 200 && reference_sum(s, point(hi)) > s.level; ++it) hi *= 4.0;
  for (int it = 0; it < 100; ++it) {
    const double mu = 0.5 * (lo + hi);
    (reference_sum(s, point(mu)) > s.level ? lo : hi) = mu;
    if (hi - lo <= 1e-14 * hi) break;
  }
  return (point(0.5 * (lo + hi)) - u).norm();
}

}  // namespace flatquad::testing

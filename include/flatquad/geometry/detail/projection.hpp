// The projection onto a superellipsoid level surface behind signed_distance()
// (geometry/distance.hpp). By symmetry it works on the offsets u = |p - c| in the positive
// octant.
//
// Outside (sum (u_i / a_i)^e_i > level), the nearest surface point v solves the KKT system of
// min |v - u|^2 subject to sum (v_i / a_i)^e_i = level:
//
//   v_i + mu k_i v_i^(e_i - 1) = u_i,   k_i = e_i / a_i^e_i,   mu >= 0,
//
// each v_i(mu) by Newton's method (shrink_coordinate), and mu by the Illinois method on
// log(sum(v(mu))) = log(level) in log(mu) (the sum decreases monotonically in mu). Exact to
// about 1e-10 m; tests/geometry checks it against a bisection reference and brute force.
//
// Inside, depth() is the shortest of the moves along each axis and along the ray from the centre
// that reach the surface: exact when the nearest surface point lies along an axis (the usual case
// for the box-like exponents the paper uses), an upper bound on the Euclidean depth otherwise.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include <Eigen/Core>

#include "flatquad/geometry/power.hpp"
#include "flatquad/geometry/superellipsoid.hpp"

namespace flatquad::detail {

// sum (u_i / a_i)^e_i by std::pow, for the offsets u >= 0.
inline double surface_sum(const ConstraintSurface& s, const Eigen::Vector3d& u) {
  return level_sum<PowerMethod::kStdPow>(s, u[0], u[1], u[2]);
}

// v + mu k v^(e-1) = u for v in [0, u] (mu, k > 0, e >= 2): Newton from the right, where the
// left side is increasing and convex, so the iterates decrease monotonically to the root.
inline double shrink_coordinate(double u, double mu, double k, const Exponent& e) {
  if (u <= 0.0) return 0.0;
  double v = std::min(u, std::pow(u / (mu * k), 1.0 / (e.p - 1.0)));
  for (int it = 0; it < 100; ++it) {
    const double p = power_minus_two(v, e);
    const double g = v + mu * k * p * v - u;
    const double dg = 1.0 + mu * k * (e.p - 1.0) * p;
    const double step = g / dg;
    v -= step;
    if (v < 0.0) v = 0.0;
    if (std::abs(step) <= 1e-15 * u) break;
  }
  return v;
}

// Euclidean distance from an outside point (offsets u, sum > level) to the surface.
inline double outside_distance(const ConstraintSurface& s, const Eigen::Vector3d& u) {
  const std::array<Exponent, 3> e{Exponent(s.exponents[0]), Exponent(s.exponents[1]),
                                  Exponent(s.exponents[2])};
  std::array<double, 3> k{};
  for (int i = 0; i < 3; ++i)
    k[static_cast<std::size_t>(i)] = s.exponents[i] / std::pow(s.semi_axes[i], s.exponents[i]);
  auto point = [&](double mu) {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) {
      const auto j = static_cast<std::size_t>(i);
      v[i] = shrink_coordinate(u[i], mu, k[j], e[j]);
    }
    return v;
  };
  auto residual = [&](double log_mu) {
    const Eigen::Vector3d v = point(std::exp(log_mu));
    return std::log(surface_sum(s, v)) - std::log(s.level);
  };
  // bracket: residual decreases in mu
  double a = -30.0, b = 0.0;
  double fa = residual(a), fb = residual(b);
  for (int it = 0; it < 60 && fb > 0.0; ++it) {
    a = b, fa = fb;
    b += 2.0;
    fb = residual(b);
  }
  for (int it = 0; it < 60 && fa < 0.0; ++it) {
    b = a, fb = fa;
    a -= 10.0;
    fa = residual(a);
  }
  int side = 0;
  double x = b;
  for (int it = 0; it < 200; ++it) {
    x = (a * fb - b * fa) / (fb - fa);
    const double fx = residual(x);
    if (std::abs(fx) < 1e-15 || std::abs(b - a) < 1e-13) break;
    if (fx * fb > 0.0) {
      b = x, fb = fx;
      if (side == -1) fa *= 0.5;
      side = -1;
    } else {
      a = x, fa = fx;
      if (side == 1) fb *= 0.5;
      side = 1;
    }
  }
  return (point(std::exp(x)) - u).norm();
}

// Depth of an inside point (offsets u, sum <= level); see the file comment.
inline double depth(const ConstraintSurface& s, const Eigen::Vector3d& u) {
  double best = std::numeric_limits<double>::infinity();
  const double total = surface_sum(s, u);
  for (int i = 0; i < 3; ++i) {
    const double rest = total - std::pow(u[i] / s.semi_axes[i], s.exponents[i]);
    const double need = s.level - rest;  // (v_i / a_i)^e_i = need
    if (need > 0.0) best = std::min(best, axis_coordinate(s, i, need) - u[i]);
  }
  // radial: lambda with sum (lambda u_i / a_i)^e_i = level, lambda >= 1
  double lo = 1.0, hi = 2.0;
  Eigen::Vector3d unit = u;
  if (u.norm() == 0.0) unit = Eigen::Vector3d::UnitX() * 1e-12;
  while (surface_sum(s, hi * unit) < s.level && hi < 1e12) hi *= 2.0;
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double m = 0.5 * (lo + hi);
    (surface_sum(s, m * unit) < s.level ? lo : hi) = m;
  }
  best = std::min(best, (0.5 * (lo + hi) - 1.0) * unit.norm());
  return best;
}

}  // namespace flatquad::detail

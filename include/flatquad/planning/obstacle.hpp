// Superellipsoid obstacles (paper eqs. (19)-(20), (105)-(116)) and metric clearance to them.
//
//   L(p) = sum_i |(p_i - c_i) / a_i|^(e_i) - 1                       (19), one exponent per axis
//
// The planner keeps the vehicle where the constraint value
//
//   level_set margin R_s:  h(p) = L(p) - R_s            >= 0          (20), the paper's offset
//   distance margin d [m]: h(p) = L_d(p), a_i -> a_i + d >= 0          semi-axes inflated by d
//
// is non-negative. The paper's R_s is a level-set offset, not a length: at the flight altitude
// z = 0 of its Simulation 1 the z-term of (105)-(110) equals 1, so the cylinders' cross-section
// there is ((x-2)/0.9)^2 + ((y-3)/0.9)^2 >= 0.1, a radius of 0.285 m instead of 0.9 m.
//
// For reports, signed_distance() measures clearance in metres to a level surface: the Euclidean
// distance to its nearest point, positive outside and negative inside.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "flatquad/autodiff/dual2.hpp"

namespace flatquad {

struct Superellipsoid {
  std::string name;                               ///< for reports ("obstacle 1" if empty)
  Eigen::Vector3d center = Eigen::Vector3d::Zero();   ///< (x_ob, y_ob, z_ob) [m]
  Eigen::Vector3d semi_axes = Eigen::Vector3d::Ones();  ///< (a, b, c) [m], positive
  Eigen::Vector3d exponents = Eigen::Vector3d::Constant(2.0);  ///< p per axis, >= 2
};

enum class SafetyMarginKind {
  kLevelSet,  ///< the paper's R_s: h = L - R_s (dimensionless)
  kDistance,  ///< a distance d in metres added to every semi-axis
};

struct SafetyMargin {
  double value = 0.0;
  SafetyMarginKind kind = SafetyMarginKind::kLevelSet;
};

/// The obstacle as the constraint sees it: semi-axes and level of the surface h = 0, i.e.
/// sum |(p_i - c_i)/a_i|^e_i = level.
struct ConstraintSurface {
  Eigen::Vector3d center, semi_axes, exponents;
  double level = 1.0;
};

inline ConstraintSurface constraint_surface(const Superellipsoid& ob, const SafetyMargin& margin) {
  ConstraintSurface s{ob.center, ob.semi_axes, ob.exponents, 1.0};
  if (margin.kind == SafetyMarginKind::kLevelSet) {
    s.level = 1.0 + margin.value;
  } else {
    s.semi_axes.array() += margin.value;
  }
  return s;
}

/// The nominal obstacle surface L = 0 (no margin).
inline ConstraintSurface nominal_surface(const Superellipsoid& ob) {
  return ConstraintSurface{ob.center, ob.semi_axes, ob.exponents, 1.0};
}

/// h(p) >= 0 outside the obstacle plus margin, eq. (20). Templated for autodiff::Dual2.
template <class S>
S obstacle_constraint(const ConstraintSurface& s, const S& x, const S& y, const S& z) {
  using autodiff::pow_abs;
  return pow_abs((x - s.center[0]) / s.semi_axes[0], s.exponents[0]) +
         pow_abs((y - s.center[1]) / s.semi_axes[1], s.exponents[1]) +
         pow_abs((z - s.center[2]) / s.semi_axes[2], s.exponents[2]) - s.level;
}

namespace detail {

// Solves v + mu k v^(e-1) = u for v in [0, u] (mu >= 0, k > 0, u >= 0); the left side increases.
inline double shrink_coordinate(double u, double mu, double k, double e) {
  double lo = 0.0, hi = u;
  for (int it = 0; it < 80 && hi - lo > 1e-15 * (1.0 + u); ++it) {
    const double v = 0.5 * (lo + hi);
    (v + mu * k * std::pow(v, e - 1.0) > u ? hi : lo) = v;
  }
  return 0.5 * (lo + hi);
}

inline double surface_sum(const ConstraintSurface& s, const Eigen::Vector3d& v) {
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) sum += std::pow(std::abs(v[i]) / s.semi_axes[i], s.exponents[i]);
  return sum;
}

// Distance from an outside point (|d| components u, sum > level) to the surface: the KKT point
// v_i + mu e_i v_i^(e_i - 1) / a_i^e_i = u_i with sum (v_i / a_i)^e_i = level, found by nested
// bisection on mu >= 0 (the sum decreases monotonically in mu).
inline double outside_distance(const ConstraintSurface& s, const Eigen::Vector3d& u) {
  std::array<double, 3> k{};
  for (int i = 0; i < 3; ++i) k[i] = s.exponents[i] / std::pow(s.semi_axes[i], s.exponents[i]);
  auto point = [&](double mu) {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = shrink_coordinate(u[i], mu, k[i], s.exponents[i]);
    return v;
  };
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 200 && surface_sum(s, point(hi)) > s.level; ++it) hi *= 4.0;
  for (int it = 0; it < 100; ++it) {
    const double mu = 0.5 * (lo + hi);
    (surface_sum(s, point(mu)) > s.level ? lo : hi) = mu;
    if (hi - lo <= 1e-14 * hi) break;
  }
  return (point(0.5 * (lo + hi)) - u).norm();
}

// Depth of an inside point: the shortest of the moves along each axis and along the ray from the
// centre that reach the surface: exact when the nearest surface point lies along an axis (the
// usual case for the box-like exponents the paper uses), an upper bound on the Euclidean depth
// otherwise.
inline double inside_depth(const ConstraintSurface& s, const Eigen::Vector3d& u) {
  double best = std::numeric_limits<double>::infinity();
  const double total = surface_sum(s, u);
  for (int i = 0; i < 3; ++i) {
    const double rest = total - std::pow(u[i] / s.semi_axes[i], s.exponents[i]);
    const double need = s.level - rest;  // (v_i / a_i)^e_i = need
    if (need > 0.0) {
      const double vi = s.semi_axes[i] * std::pow(need, 1.0 / s.exponents[i]);
      best = std::min(best, vi - u[i]);
    }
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

}  // namespace detail

/// Signed distance [m] from p to the surface sum |(q_i - c_i)/a_i|^e_i = level: the exact
/// Euclidean distance outside (positive); inside (negative), the depth of detail::inside_depth.
inline double signed_distance(const ConstraintSurface& s, const Eigen::Vector3d& p) {
  const Eigen::Vector3d u = (p - s.center).cwiseAbs();
  const double sum = detail::surface_sum(s, u);
  if (sum >= s.level) return detail::outside_distance(s, u);
  return -detail::inside_depth(s, u);
}

}  // namespace flatquad

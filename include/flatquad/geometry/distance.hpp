// The Euclidean distance from a point to a superellipsoid level surface: the one distance every
// clearance report uses (the planner's, the full-collocation baseline's, the flown path's).
#pragma once

#include <Eigen/Core>

#include "flatquad/geometry/detail/projection.hpp"
#include "flatquad/geometry/superellipsoid.hpp"

namespace flatquad {

/// Signed distance [m] from p to the surface sum |(q_i - c_i)/a_i|^e_i = level: outside
/// (positive), the exact Euclidean distance to the nearest surface point; inside (negative),
/// minus the depth of detail::depth (exact along the axes, an upper bound otherwise).
inline double signed_distance(const ConstraintSurface& s, const Eigen::Vector3d& p) {
  const Eigen::Vector3d u = (p - s.center).cwiseAbs();
  if (detail::surface_sum(s, u) > s.level) return detail::outside_distance(s, u);
  return -detail::depth(s, u);
}

}  // namespace flatquad

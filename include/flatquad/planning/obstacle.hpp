// Deprecated forwarding header, kept for one release: the obstacle types and their geometry live in
// flatquad/geometry/ (docs/architecture.md, "Moved headers").
#pragma once

#include "flatquad/geometry/distance.hpp"
#include "flatquad/geometry/superellipsoid.hpp"

namespace flatquad {

/// Deprecated: level_set<PowerMethod::kStdPow>(s, x, y, z).
template <class S>
S obstacle_constraint(const ConstraintSurface& s, const S& x, const S& y, const S& z) {
  return level_set<PowerMethod::kStdPow>(s, x, y, z);
}

}  // namespace flatquad

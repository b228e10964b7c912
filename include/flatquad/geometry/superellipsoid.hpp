// Superellipsoid obstacles (paper eqs. (19)-(20), (105)-(116)): the types and the one level set.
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
// Every evaluation of an obstacle goes through this header (and geometry/distance.hpp for the
// Euclidean distance): the planner's NLP rows, its dense check and clearance report, the
// full-collocation baseline, the scenario loader's checks and the tracking side's clearance.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "flatquad/geometry/obstacle_motion.hpp"
#include "flatquad/geometry/power.hpp"

namespace flatquad {

struct Superellipsoid {
  std::string name;                                     ///< for reports ("obstacle 1" if empty)
  Eigen::Vector3d center = Eigen::Vector3d::Zero();     ///< (x_ob, y_ob, z_ob) [m]
  Eigen::Vector3d semi_axes = Eigen::Vector3d::Ones();  ///< (a, b, c) [m], positive
  Eigen::Vector3d exponents = Eigen::Vector3d::Constant(2.0);  ///< p per axis, >= 2
  /// How the centre moves (geometry/obstacle_motion.hpp); standing still by default.
  ObstacleMotion motion;

  bool moving() const { return motion.moving(); }
  /// The centre at time t [s] (`center` for a static obstacle).
  Eigen::Vector3d center_at(double t) const {
    return moving() ? Eigen::Vector3d(center + motion.offset_at(t).displacement) : center;
  }
  /// The obstacle frozen where it is at time t (a static copy).
  Superellipsoid at(double t) const {
    Superellipsoid s{name, center_at(t), semi_axes, exponents, ObstacleMotion{}};
    return s;
  }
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

/// sum_i |d_i / a_i|^e_i for the offsets d = p - c from the centre (doubles or autodiff numbers).
template <PowerMethod M = PowerMethod::kIntegerSquaring, class S>
S level_sum(const ConstraintSurface& s, const S& dx, const S& dy, const S& dz) {
  return pow_abs<M>(dx / s.semi_axes[0], s.exponents[0]) +
         pow_abs<M>(dy / s.semi_axes[1], s.exponents[1]) +
         pow_abs<M>(dz / s.semi_axes[2], s.exponents[2]);
}

/// h(p) of eq. (20): >= 0 outside the obstacle plus margin.
template <PowerMethod M = PowerMethod::kIntegerSquaring, class S>
S level_set(const ConstraintSurface& s, const S& x, const S& y, const S& z) {
  return level_sum<M>(s, x - s.center[0], y - s.center[1], z - s.center[2]) - s.level;
}

/// The coordinate v >= 0 along axis i where (v / a_i)^e_i = value (value >= 0): for
/// value = level, the half-width of the surface's bounding box.
inline double axis_coordinate(const ConstraintSurface& s, int i, double value) {
  return s.semi_axes[i] * std::pow(value, 1.0 / s.exponents[i]);
}

/// The level set with its exponents classified once, for code that evaluates one surface at
/// many points (the dense check, the clearance search). Squaring for integer exponents.
class LevelSet {
 public:
  explicit LevelSet(const ConstraintSurface& s)
      : s_(s), e_{Exponent(s.exponents[0]), Exponent(s.exponents[1]), Exponent(s.exponents[2])} {}

  const ConstraintSurface& surface() const { return s_; }

  /// h(x, y, z), bit for bit level_set<kIntegerSquaring>.
  double operator()(double x, double y, double z) const {
    return pow_abs((x - s_.center[0]) / s_.semi_axes[0], e_[0]) +
           pow_abs((y - s_.center[1]) / s_.semi_axes[1], e_[1]) +
           pow_abs((z - s_.center[2]) / s_.semi_axes[2], e_[2]) - s_.level;
  }

  /// (sum - level) / |grad sum| at p: the first-order estimate of the signed distance [m] to the
  /// surface, cheap enough for every grid point; -infinity at the centre. Searches for the
  /// closest point rank with it and measure with signed_distance() (geometry/distance.hpp).
  template <PowerMethod M = PowerMethod::kIntegerSquaring>
  double first_order_distance(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - s_.center;
    double sum = 0.0, grad2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double x = std::abs(d[a]) / s_.semi_axes[a];
      const double xp = pow_abs<M>(x, e_[static_cast<std::size_t>(a)]);
      sum += xp;
      const double gr = x > 0.0 ? s_.exponents[a] * xp / (x * s_.semi_axes[a]) : 0.0;
      grad2 += gr * gr;
    }
    return grad2 > 0.0 ? (sum - s_.level) / std::sqrt(grad2)
                       : -std::numeric_limits<double>::infinity();
  }

 private:
  ConstraintSurface s_;
  std::array<Exponent, 3> e_;
};

}  // namespace flatquad

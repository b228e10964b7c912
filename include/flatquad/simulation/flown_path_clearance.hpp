// The flown path's clearance: how close a simulated flight came to each obstacle, measured like
// the planner's clearance report (Euclidean metres to the surface (19), positive outside; inside,
// the depth of signed_distance()), to the nominal surface L = 0 and to the margin surface the
// planner's constraint (20) keeps the reference out of; and its worst position-box violation.
//
// The flight is known at the output samples, with positions and velocities. Each distance is
// evaluated at every sample; around every local minimum the path between the neighbouring
// samples is the cubic Hermite interpolant of those positions and velocities (error O(h^4)), on
// which a golden-section search finds the closest point. The flown path has `collided` when it
// enters a nominal obstacle (a distance below zero). A moving obstacle
// (geometry/obstacle_motion.hpp) is measured where it truly is at each instant.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flatquad/core/state.hpp"
#include "flatquad/geometry/distance.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/simulation/closed_loop.hpp"

namespace flatquad {

/// The smallest distance [m] and when [s] (NaN when there was nothing to measure).
struct ClosestApproach {
  double distance = std::numeric_limits<double>::infinity();
  double t = std::numeric_limits<double>::quiet_NaN();
};

struct ObstacleClearance {
  std::string name;
  ClosestApproach nominal;  ///< to the obstacle's surface (19), no margin
  ClosestApproach margin;   ///< to the surface the planner's constraint (20) keeps clear
};

struct FlownPathClearance {
  std::vector<ObstacleClearance> obstacles;  ///< in the problem's order
  ClosestApproach nominal;                   ///< the closest nominal surface over all obstacles
  std::string nominal_obstacle;              ///< its name ("" without obstacles)
  ClosestApproach margin;                    ///< likewise for the margin surfaces
  std::string margin_obstacle;
  /// The largest excursion [m] outside the position box (0 if none), when and along which axis
  /// (0, 1, 2 for x, y, z; -1 if none).
  double box_violation = 0.0;
  double box_violation_t = std::numeric_limits<double>::quiet_NaN();
  int box_violation_axis = -1;
  bool collided = false;  ///< the path entered a nominal obstacle
};

namespace detail {

/// Position at t in [t0, t1] on the cubic Hermite interpolant of (p, v) at both ends.
inline Eigen::Vector3d hermite_position(double t0, const Eigen::Vector3d& p0,
                                        const Eigen::Vector3d& v0, double t1,
                                        const Eigen::Vector3d& p1, const Eigen::Vector3d& v1,
                                        double t) {
  const double h = t1 - t0;
  if (!(h > 0.0)) return p0;
  const double s = (t - t0) / h, s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * v0 + (-2 * s3 + 3 * s2) * p1 +
         (s3 - s2) * h * v1;
}

/// The flight's position at t between the samples i and i + 1.
inline Eigen::Vector3d flown_position(const std::vector<TrackingSample>& samples, std::size_t i,
                                      double t) {
  using namespace state_index;
  const State& a = samples[i].state;
  const State& b = samples[i + 1].state;
  return hermite_position(samples[i].t, {a[kX], a[kY], a[kZ]}, {a[kVx], a[kVy], a[kVz]},
                          samples[i + 1].t, {b[kX], b[kY], b[kZ]}, {b[kVx], b[kVy], b[kVz]}, t);
}

/// Golden-section minimum of f(position, t) on the Hermite path over [t_lo, t_hi] (the samples
/// lo..hi, which bracket a local minimum of the sampled values); returns the better of it and
/// `best`.
template <class F>
ClosestApproach refine_minimum_in_time(const std::vector<TrackingSample>& samples, std::size_t lo,
                                       std::size_t hi, const F& f, ClosestApproach best) {
  auto value = [&](double t) {
    std::size_t i = lo;
    while (i + 1 < hi && samples[i + 1].t < t) ++i;
    return f(flown_position(samples, i, t), t);
  };
  const double g = 0.3819660112501051;  // (3 - sqrt 5) / 2
  double a = samples[lo].t, b = samples[hi].t;
  double x1 = a + g * (b - a), x2 = b - g * (b - a);
  double f1 = value(x1), f2 = value(x2);
  for (int it = 0; it < 60 && b - a > 1e-12 * (1.0 + std::abs(b)); ++it) {
    if (f1 < f2) {
      b = x2, x2 = x1, f2 = f1;
      x1 = a + g * (b - a), f1 = value(x1);
    } else {
      a = x1, x1 = x2, f1 = f2;
      x2 = b - g * (b - a), f2 = value(x2);
    }
  }
  const double t = f1 < f2 ? x1 : x2, d = std::min(f1, f2);
  if (d < best.distance) best = {d, t};
  return best;
}

/// The same for f(position) alone.
template <class F>
ClosestApproach refine_minimum(const std::vector<TrackingSample>& samples, std::size_t lo,
                               std::size_t hi, const F& f, ClosestApproach best) {
  return refine_minimum_in_time(
      samples, lo, hi, [&f](const Eigen::Vector3d& p, double) { return f(p); }, best);
}

/// The closest approach of the flight to the level surface s of a moving obstacle, where it is
/// at each time (its centre's displacement from `ob.center` applied to s).
inline ClosestApproach closest_approach_moving(const std::vector<TrackingSample>& samples,
                                               const ConstraintSurface& s,
                                               const Superellipsoid& ob) {
  using namespace state_index;
  ClosestApproach best;
  const std::size_t n = samples.size();
  if (n == 0) return best;
  auto f = [&](const Eigen::Vector3d& p, double t) {
    return signed_distance(s, Eigen::Vector3d(p - (ob.center_at(t) - ob.center)));
  };
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) {
    const State& X = samples[i].state;
    d[i] = f(Eigen::Vector3d(X[kX], X[kY], X[kZ]), samples[i].t);
    if (d[i] < best.distance) best = {d[i], samples[i].t};
  }
  for (std::size_t i = 0; i < n; ++i) {
    const bool local = (i == 0 || d[i] <= d[i - 1]) && (i + 1 == n || d[i] <= d[i + 1]);
    if (!local || n < 2) continue;
    best = refine_minimum_in_time(samples, i == 0 ? 0 : i - 1, std::min(n - 1, i + 1), f, best);
  }
  return best;
}

/// The closest approach of the flight to the level surface s: every sample, then every local
/// minimum refined on the Hermite path.
inline ClosestApproach closest_approach(const std::vector<TrackingSample>& samples,
                                        const ConstraintSurface& s) {
  using namespace state_index;
  ClosestApproach best;
  const std::size_t n = samples.size();
  if (n == 0) return best;
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) {
    const State& X = samples[i].state;
    d[i] = signed_distance(s, Eigen::Vector3d(X[kX], X[kY], X[kZ]));
    if (d[i] < best.distance) best = {d[i], samples[i].t};
  }
  auto f = [&](const Eigen::Vector3d& p) { return signed_distance(s, p); };
  for (std::size_t i = 0; i < n; ++i) {
    const bool local = (i == 0 || d[i] <= d[i - 1]) && (i + 1 == n || d[i] <= d[i + 1]);
    if (!local || n < 2) continue;
    best = refine_minimum(samples, i == 0 ? 0 : i - 1, std::min(n - 1, i + 1), f, best);
  }
  return best;
}

inline std::string obstacle_name(const Superellipsoid& ob, std::size_t i) {
  return ob.name.empty() ? "obstacle " + std::to_string(i + 1) : ob.name;
}

}  // namespace detail

/// The clearance of the flight in `samples` (as simulate_closed_loop records them) to the
/// obstacles and the box [box_min, box_max] (infinite bounds for none).
inline FlownPathClearance flown_path_clearance(const std::vector<TrackingSample>& samples,
                                               const std::vector<Superellipsoid>& obstacles,
                                               const SafetyMargin& margin,
                                               const Eigen::Vector3d& box_min,
                                               const Eigen::Vector3d& box_max) {
  using namespace state_index;
  FlownPathClearance c;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    ObstacleClearance o;
    o.name = detail::obstacle_name(obstacles[i], i);
    if (obstacles[i].moving()) {
      // a moving obstacle where it truly is at each instant (geometry/obstacle_motion.hpp)
      o.nominal =
          detail::closest_approach_moving(samples, nominal_surface(obstacles[i]), obstacles[i]);
      o.margin = detail::closest_approach_moving(samples, constraint_surface(obstacles[i], margin),
                                                 obstacles[i]);
    } else {
      o.nominal = detail::closest_approach(samples, nominal_surface(obstacles[i]));
      o.margin = detail::closest_approach(samples, constraint_surface(obstacles[i], margin));
    }
    if (o.nominal.distance < c.nominal.distance) c.nominal = o.nominal, c.nominal_obstacle = o.name;
    if (o.margin.distance < c.margin.distance) c.margin = o.margin, c.margin_obstacle = o.name;
    c.obstacles.push_back(o);
  }
  c.collided = c.nominal.distance < 0.0;
  // Box: the largest excursion along any axis, refined like the distances (maximum of the
  // excursion = minimum of its negative).
  const std::size_t n = samples.size();
  for (int a = 0; a < 3; ++a) {
    auto excursion = [&](const Eigen::Vector3d& p) {
      return std::max(box_min[a] - p[a], p[a] - box_max[a]);
    };
    auto negative = [&](const Eigen::Vector3d& p) { return -excursion(p); };
    std::vector<double> e(n);
    for (std::size_t i = 0; i < n; ++i) {
      const State& X = samples[i].state;
      e[i] = excursion(Eigen::Vector3d(X[kX], X[kY], X[kZ]));
    }
    for (std::size_t i = 0; i < n; ++i) {
      const bool local = (i == 0 || e[i] >= e[i - 1]) && (i + 1 == n || e[i] >= e[i + 1]);
      if (!local || !(e[i] > -0.05)) continue;  // only excursions near or past the box
      ClosestApproach worst{-e[i], samples[i].t};
      if (n >= 2) {
        worst = detail::refine_minimum(samples, i == 0 ? 0 : i - 1, std::min(n - 1, i + 1),
                                       negative, worst);
      }
      if (-worst.distance > c.box_violation) {
        c.box_violation = -worst.distance;
        c.box_violation_t = worst.t;
        c.box_violation_axis = a;
      }
    }
  }
  return c;
}

}  // namespace flatquad

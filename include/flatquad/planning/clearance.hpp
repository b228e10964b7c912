// The clearance report of a plan: the smallest Euclidean distance from the path to any nominal
// obstacle surface (no margin), with the obstacle and the time (VerificationReport).
//
// Both searches rank the dense grid's points per obstacle by the first-order distance estimate
// of geometry/superellipsoid.hpp (LevelSet::first_order_distance) and measure exact distances
// with geometry/distance.hpp around the best one. They refine differently: the flat method walks
// to the grid minimum of the exact distance and fits a parabola through it and its neighbours
// (evaluating the B-spline's polynomial pieces); the full-collocation baseline runs a
// golden-section search on its interpolant between the neighbours. Each keeps its search so
// that every report stays as it was measured (docs/full-collocation.md compares them).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flatquad/geometry/distance.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/planning/plan_result.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"
#include "flatquad/trajectory/piecewise_polynomial_jet.hpp"

namespace flatquad {

/// Adds the smallest clearance from the path to the nominal obstacle surfaces (no margin) to
/// `report`: per obstacle, the grid point minimizing the first-order estimate L / |grad L|, its
/// exact distance, and for the obstacles that can be the closest a walk to the grid minimum of
/// the exact distance and a parabola through it and its two neighbours.
inline void add_obstacle_clearance(const PlanningProblem& problem,
                                   const PiecewisePolynomialJet& poly,
                                   const std::vector<double>& grid,
                                   const std::vector<Eigen::Vector3d>& position,
                                   VerificationReport* report) {
  VerificationReport& rep = *report;
  const std::size_t ng = grid.size();
  // clearance to the nominal surfaces: exact distance around the best grid candidates of the
  // first-order estimate L / |grad L|, refined by a parabola through three grid neighbours
  // per obstacle: the best local minimum of the proxy on the grid, its exact distance
  struct Candidate {
    std::size_t obstacle = 0, g = 0;
    double distance = kUnbounded;
  };
  std::vector<Candidate> candidates;
  std::vector<double> proxy(ng);
  // a moving obstacle (geometry/obstacle_motion.hpp): the path relative to its centre's
  // displacement at each grid time, against the obstacle standing at `center`
  std::vector<std::vector<Eigen::Vector3d>> relative(problem.obstacles.size());
  for (std::size_t i = 0; i < problem.obstacles.size(); ++i) {
    const Superellipsoid& ob = problem.obstacles[i];
    if (!ob.moving()) continue;
    relative[i].resize(ng);
    for (std::size_t g = 0; g < ng; ++g) {
      relative[i][g] = position[g] - (ob.center_at(poly.to_time(grid[g])) - ob.center);
    }
  }
  const auto path_of = [&](std::size_t i) -> const std::vector<Eigen::Vector3d>& {
    return problem.obstacles[i].moving() ? relative[i] : position;
  };
  for (std::size_t i = 0; i < problem.obstacles.size(); ++i) {
    const LevelSet level_set(nominal_surface(problem.obstacles[i]));
    const std::vector<Eigen::Vector3d>& path = path_of(i);
    for (std::size_t g = 0; g < ng; ++g) proxy[g] = level_set.first_order_distance(path[g]);
    const std::size_t g =
        static_cast<std::size_t>(std::min_element(proxy.begin(), proxy.end()) - proxy.begin());
    candidates.push_back({i, g, signed_distance(level_set.surface(), path[g])});
  }
  double smallest = kUnbounded;
  for (const Candidate& c : candidates) smallest = std::min(smallest, c.distance);
  // refine the candidates that can matter: three grid neighbours and a parabola
  for (const Candidate& c : candidates) {
    if (!(c.distance <= 1.5 * smallest + 0.05)) continue;
    const ConstraintSurface s = nominal_surface(problem.obstacles[c.obstacle]);
    const std::vector<Eigen::Vector3d>& path = path_of(c.obstacle);
    const std::size_t g = c.g, lo = g == 0 ? 0 : g - 1, hi = std::min(ng - 1, g + 1);
    std::array<double, 3> taus{grid[lo], grid[g], grid[hi]};
    std::array<double, 3> d{signed_distance(s, path[lo]), c.distance, signed_distance(s, path[hi])};
    // walk downhill along the grid if the proxy's minimum is off the true one
    std::size_t at = g;
    for (int step = 0; step < 50; ++step) {
      if (d[0] < d[1] && at > 1) {
        --at;
        taus = {grid[at - 1], grid[at], grid[at + 1]};
        d = {signed_distance(s, path[at - 1]), d[0], d[1]};
      } else if (d[2] < d[1] && at + 2 < ng) {
        ++at;
        taus = {grid[at - 1], grid[at], grid[at + 1]};
        d = {d[1], d[2], signed_distance(s, path[at + 1])};
      } else {
        break;
      }
    }
    double best = std::min({d[0], d[1], d[2]});
    double best_tau = d[1] == best ? taus[1] : (d[0] == best ? taus[0] : taus[2]);
    if (d[1] <= d[0] && d[1] <= d[2] && taus[0] < taus[1] && taus[1] < taus[2]) {
      const double h1 = taus[1] - taus[0], h2 = taus[2] - taus[1];
      const double s1 = (d[1] - d[0]) / h1, s2 = (d[2] - d[1]) / h2;
      const double curvature = (s2 - s1) / (0.5 * (h1 + h2));
      if (curvature > 0.0) {
        // d'(t) is linear through s1 at the first midpoint and s2 at the second
        const double tau_min =
            std::clamp(0.5 * (taus[0] + taus[1]) - s1 / curvature, taus[0], taus[2]);
        const Superellipsoid& ob = problem.obstacles[c.obstacle];
        Eigen::Vector3d p = poly.jet_at_tau(tau_min, 0).col(0);
        if (ob.moving()) p -= ob.center_at(poly.to_time(tau_min)) - ob.center;
        const double dm = signed_distance(s, p);
        if (dm < best) best = dm, best_tau = tau_min;
      }
    }
    if (best < rep.min_obstacle_clearance) {
      const Superellipsoid& ob = problem.obstacles[c.obstacle];
      rep.min_obstacle_clearance = best;
      rep.closest_obstacle =
          ob.name.empty() ? "obstacle " + std::to_string(c.obstacle + 1) : ob.name;
      rep.closest_obstacle_time = poly.to_time(best_tau);
    }
  }
}

/// The same for a trajectory alone (positions evaluated on the grid here).
inline void add_obstacle_clearance(const PlanningProblem& problem, const FlatTrajectory& trajectory,
                                   const std::vector<double>& grid, VerificationReport* report) {
  const PiecewisePolynomialJet poly(trajectory);
  std::vector<Eigen::Vector3d> position(grid.size());
  for (std::size_t g = 0; g < grid.size(); ++g) position[g] = poly.jet_at_tau(grid[g], 0).col(0);
  add_obstacle_clearance(problem, poly, grid, position, report);
}

/// The same for a path that is a smooth interpolant (the full-collocation baseline): per
/// obstacle, the grid point `position[g]` of least first-order distance, then a golden-section
/// search for the exact distance on `position_at(tau)` between its two grid neighbours
/// (normalized times; `to_time(tau)` gives seconds).
template <class PositionAt, class ToTime>
void add_obstacle_clearance_on_interpolant(const PlanningProblem& problem,
                                           const std::vector<double>& grid,
                                           const std::vector<Eigen::Vector3d>& position,
                                           const PositionAt& position_at, const ToTime& to_time,
                                           VerificationReport* report) {
  VerificationReport& rep = *report;
  const std::size_t ng = grid.size();
  // Clearance to the nominal surfaces: exact distance at the grid point of least distance and
  // its two neighbours, then golden-section search on the interpolant between the neighbours.
  for (std::size_t i = 0; i < problem.obstacles.size(); ++i) {
    const LevelSet level_set(nominal_surface(problem.obstacles[i]));
    const ConstraintSurface& s = level_set.surface();
    std::size_t best_g = 0;
    double best_proxy = std::numeric_limits<double>::infinity();
    for (std::size_t g = 0; g < ng; ++g) {
      const double proxy = level_set.first_order_distance<PowerMethod::kStdPow>(position[g]);
      if (proxy < best_proxy) best_proxy = proxy, best_g = g;
    }
    double lo = grid[best_g == 0 ? 0 : best_g - 1], hi = grid[std::min(ng - 1, best_g + 1)];
    auto distance = [&](double tau) { return signed_distance(s, position_at(tau)); };
    const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
    double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
    double fa = distance(a), fb = distance(b);
    for (int it = 0; it < 40 && hi - lo > 1e-9; ++it) {
      if (fa < fb) {
        hi = b, b = a, fb = fa, a = hi - golden * (hi - lo), fa = distance(a);
      } else {
        lo = a, a = b, fa = fb, b = lo + golden * (hi - lo), fb = distance(b);
      }
    }
    double best = std::min(fa, fb), best_tau = fa < fb ? a : b;
    const double at_grid = distance(grid[best_g]);
    if (at_grid < best) best = at_grid, best_tau = grid[best_g];
    if (best < rep.min_obstacle_clearance) {
      rep.min_obstacle_clearance = best;
      rep.closest_obstacle = problem.obstacles[i].name.empty() ? "obstacle " + std::to_string(i + 1)
                                                               : problem.obstacles[i].name;
      rep.closest_obstacle_time = to_time(best_tau);
    }
  }
}

}  // namespace flatquad

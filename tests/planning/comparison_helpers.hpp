// Independent yardsticks for comparing planned trajectories of different formulations: the exact
// jerk integral of a sampled jet, the homotopy class of a planar path around obstacles, and the
// open-loop integration of model (7)-(11) under interpolated inputs.
#pragma once

#include <cmath>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/planning/detail/gauss_legendre.hpp"
#include "flatquad/planning/planned_trajectory.hpp"

namespace flatquad::testing {

using JetSampler = std::function<FlatJet(double)>;

/// The jets of a plan's trajectory (which must outlive the sampler).
inline JetSampler sampler(const PlannedTrajectory& trajectory) {
  return [&trajectory](double t) { return trajectory.jet(t); };
}

/// integral_t0^tf |F^(order)(t)|^2 dt by Gauss-Legendre quadrature with `points` nodes. Exact
/// for polynomial pieces of degree < points; both the flat spline (degree 11, one piece) and the
/// collocation interpolant (degree 24) are polynomials, so 200 points evaluate both exactly: the
/// same functional, evaluated the same way, whatever formulation produced the trajectory.
inline double derivative_cost(const JetSampler& jet, double t0, double tf, int order = 3,
                              int points = 200) {
  const QuadratureRule q = gauss_legendre(points);
  double s = 0.0;
  for (int i = 0; i < points; ++i) {
    const double t = t0 + 0.5 * (tf - t0) * (q.nodes[static_cast<std::size_t>(i)] + 1.0);
    s += 0.5 * (tf - t0) * q.weights[static_cast<std::size_t>(i)] * jet(t).col(order).squaredNorm();
  }
  return s;
}

/// Winding number about `center` (in the x-y plane) of the closed curve that follows path a from
/// t0 to tf and path b back from tf to t0. Two paths with the same ends pass every obstacle on the
/// same side (same homotopy class in the plane with the obstacles removed) exactly when this is 0
/// for every obstacle centre.
inline int winding_number(const JetSampler& a, const JetSampler& b, double t0, double tf,
                          const Eigen::Vector2d& center, int samples = 4000) {
  std::vector<Eigen::Vector2d> loop;
  for (int i = 0; i <= samples; ++i) {
    const double t = t0 + (tf - t0) * i / samples;
    loop.push_back(a(t).col(0).head<2>() - center);
  }
  for (int i = samples; i >= 0; --i) {
    const double t = t0 + (tf - t0) * i / samples;
    loop.push_back(b(t).col(0).head<2>() - center);
  }
  double angle = 0.0;
  for (std::size_t i = 0; i + 1 < loop.size(); ++i) {
    const Eigen::Vector2d& p = loop[i];
    const Eigen::Vector2d& q = loop[i + 1];
    angle += std::atan2(p.x() * q.y() - p.y() * q.x(), p.dot(q));
  }
  return static_cast<int>(std::lround(angle / (2.0 * std::acos(-1.0))));
}

}  // namespace flatquad::testing

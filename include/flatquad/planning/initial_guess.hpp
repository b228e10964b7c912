// Initial guesses for the flat planner (docs/planner.md, "Initial guesses").
//
// - straight line start -> goal with the rest-to-rest minimum-jerk time profile
//   s(t) = 10 u^3 - 15 u^4 + 6 u^5, u = (t - t0) / T;
// - a polyline through user waypoints (start, w_1..w_k, goal), followed at the same profile in
//   arc length;
// - detours: for every obstacle the straight line crosses, a waypoint beside it on the left or
//   the right (horizontal normal of the line), one guess per combination (multi-start).
// - the obstacle-free optimum: the control points that minimize the integral of |F^(k)|^2
//   (k the cost's derivative order, 3 for the other costs) subject to the boundary conditions
//   (B1)-(B6) and nothing else, a linear least-squares problem solved exactly (a KKT system).
// Every path is turned into control points by a least-squares fit at many points, subject to the
// boundary conditions (B1)-(B6) exactly (a small KKT system), so every guess meets them.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Dense>

#include "flatquad/core/error.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/planning/detail/derivative_gram.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/spline/bspline.hpp"
#include "flatquad/spline/knot_vector.hpp"

namespace flatquad {

/// A geometric path p(s), s in [0, 1] (p(0) = start, p(1) = goal), followed in time with the
/// minimum-jerk profile.
using GuessPath = std::function<Eigen::Vector3d(double)>;

/// 10 u^3 - 15 u^4 + 6 u^5: the rest-to-rest minimum-jerk profile on [0, 1].
inline double minimum_jerk_profile(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

/// Control points (per axis) that fit p(profile(u)) in least squares and meet the boundary
/// conditions of `problem` exactly (when they are consistent), for horizon `duration`.
inline std::array<Eigen::VectorXd, 3> fit_control_points(const PlanningProblem& problem,
                                                         const KnotVector& knots,
                                                         const GuessPath& path, double duration) {
  require(duration > 0.0, "initial guess: expected a positive horizon");
  const int nc = knots.num_control_points(), r = knots.order();
  const int n = 3 * nc;
  const std::vector<BoundaryCondition> bcs = boundary_conditions(problem);
  const int m = static_cast<int>(bcs.size());
  // samples: 4 per control point, uniform in tau, ends included
  const int samples = std::max(4 * nc, 20);
  Eigen::MatrixXd AtA = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd Atb = Eigen::VectorXd::Zero(n);
  std::vector<double> b(static_cast<std::size_t>(5 * r));
  for (int s = 0; s < samples; ++s) {
    const double tau = -1.0 + 2.0 * s / (samples - 1);
    const int first = basis_derivatives(knots, tau, 0, b.data());
    const Eigen::Vector3d p = path(minimum_jerk_profile(0.5 * (tau + 1.0)));
    for (int a = 0; a < 3; ++a) {
      for (int j = 0; j < r; ++j) {
        const int J = a * nc + first + j;
        Atb[J] += b[static_cast<std::size_t>(j)] * p[a];
        for (int l = 0; l < r; ++l) {
          AtA(J, a * nc + first + l) +=
              b[static_cast<std::size_t>(j)] * b[static_cast<std::size_t>(l)];
        }
      }
    }
  }
  // a little smoothing (second tau-derivative) keeps low-order fits well conditioned
  {
    const int points = 4 * nc;
    for (int s = 0; s < points; ++s) {
      const double tau = -1.0 + 2.0 * (s + 0.5) / points;
      const int first = basis_derivatives(knots, tau, 2, b.data());
      for (int a = 0; a < 3; ++a) {
        for (int j = 0; j < r; ++j) {
          for (int l = 0; l < r; ++l) {
            AtA(a * nc + first + j, a * nc + first + l) += 1e-8 *
                                                           b[static_cast<std::size_t>(2 * r + j)] *
                                                           b[static_cast<std::size_t>(2 * r + l)];
          }
        }
      }
    }
  }
  const BoundaryEquations eq = boundary_equations(bcs, knots, duration);
  const Eigen::MatrixXd& C = eq.C;
  const Eigen::VectorXd& d = eq.d;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
  K.topLeftCorner(n, n) = AtA;
  K.topRightCorner(n, m) = C.transpose();
  K.bottomLeftCorner(m, n) = C;
  Eigen::VectorXd rhs(n + m);
  rhs << Atb, d;
  const Eigen::VectorXd sol = K.completeOrthogonalDecomposition().solve(rhs);
  std::array<Eigen::VectorXd, 3> alpha;
  for (int a = 0; a < 3; ++a) alpha[static_cast<std::size_t>(a)] = sol.segment(a * nc, nc);
  return alpha;
}

/// The derivative order of the obstacle-free guess: the cost's for a minimum-derivative cost,
/// jerk (3) for minimum time and minimum effort.
inline int obstacle_free_derivative_order(const PlanningProblem& problem) {
  return problem.cost.kind == CostKind::kMinDerivative ? problem.cost.derivative_order : 3;
}

/// The obstacle-free optimum (InitialGuessKind::kObstacleFree): control points alpha (per axis)
/// minimizing sum over axes of int_{-1}^{1} |d^k F / dtau^k|^2 dtau, k = `order`, subject to the
/// boundary conditions (B1)-(B6) of `problem` for horizon `duration` exactly, and to nothing
/// else (no obstacle, bound or lift row). With the horizon fixed, the minimum-derivative cost
/// (P4) is this integral times a positive constant, so the result is the cost's minimizer over
/// the spline when no inequality binds. Solved as one KKT system [Q C^T; C 0], Q integrated
/// exactly by Gauss-Legendre (r - k points per knot interval). Throws Error when the boundary
/// conditions cannot be met.
inline std::array<Eigen::VectorXd, 3> obstacle_free_control_points(const PlanningProblem& problem,
                                                                   const KnotVector& knots,
                                                                   double duration, int order) {
  require(duration > 0.0, "initial guess: expected a positive horizon");
  require(order >= 1 && order <= 4, "initial guess: expected a derivative order in 1..4");
  const int nc = knots.num_control_points();
  const int n = 3 * nc;
  Eigen::MatrixXd Q = derivative_gram_matrix(knots, order);
  const std::vector<BoundaryCondition> bcs = boundary_conditions(problem);
  const BoundaryEquations eq = boundary_equations(bcs, knots, duration);
  const int m = static_cast<int>(bcs.size());
  // Q and every row of C scaled to a largest entry of 1 (the minimizer is the same): Q grows
  // like (intervals)^(2k) and the rows of C like (2 / T)^j, and the decomposition's rank
  // threshold must see neither.
  const double q_max = Q.lpNorm<Eigen::Infinity>();
  if (q_max > 0.0) Q /= q_max;
  Eigen::MatrixXd C = eq.C;
  Eigen::VectorXd d = eq.d;
  for (int i = 0; i < m; ++i) {
    const double c_max = C.row(i).lpNorm<Eigen::Infinity>();
    if (c_max > 0.0) {
      C.row(i) /= c_max;
      d[i] /= c_max;
    }
  }
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
  for (int a = 0; a < 3; ++a) K.block(a * nc, a * nc, nc, nc) = Q;
  K.topRightCorner(n, m) = C.transpose();
  K.bottomLeftCorner(m, n) = C;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + m);
  rhs.tail(m) = d;
  const Eigen::VectorXd sol = K.completeOrthogonalDecomposition().solve(rhs);
  const Eigen::VectorXd alpha_all = sol.head(n);
  const double residual = (C * alpha_all - d).lpNorm<Eigen::Infinity>();
  require(residual <= 1e-8 * (1.0 + d.lpNorm<Eigen::Infinity>()),
          "initial guess: the boundary conditions cannot all be met (residual " +
              std::to_string(residual) + ")");
  std::array<Eigen::VectorXd, 3> alpha;
  for (int a = 0; a < 3; ++a) alpha[static_cast<std::size_t>(a)] = alpha_all.segment(a * nc, nc);
  return alpha;
}

/// The straight segment start -> goal.
inline GuessPath straight_line_path(const PlanningProblem& problem) {
  const Eigen::Vector3d p0 = problem.start.position, p1 = problem.goal.position;
  return [p0, p1](double s) -> Eigen::Vector3d { return p0 + s * (p1 - p0); };
}

/// The polyline start -> waypoints -> goal, parametrized by normalized arc length.
inline GuessPath polyline_path(const PlanningProblem& problem,
                               const std::vector<Eigen::Vector3d>& waypoints) {
  std::vector<Eigen::Vector3d> pts;
  pts.push_back(problem.start.position);
  for (const Eigen::Vector3d& w : waypoints) {
    require(w.allFinite(), "initial guess: waypoints must be finite");
    pts.push_back(w);
  }
  pts.push_back(problem.goal.position);
  std::vector<double> cumulative(pts.size(), 0.0);
  for (std::size_t i = 1; i < pts.size(); ++i) {
    cumulative[i] = cumulative[i - 1] + (pts[i] - pts[i - 1]).norm();
  }
  const double total = cumulative.back();
  if (!(total > 0.0)) return straight_line_path(problem);
  return [pts, cumulative, total](double s) -> Eigen::Vector3d {
    const double L = std::clamp(s, 0.0, 1.0) * total;
    std::size_t i = 1;
    while (i + 1 < pts.size() && cumulative[i] < L) ++i;
    const double len = cumulative[i] - cumulative[i - 1];
    const double u = len > 0.0 ? (L - cumulative[i - 1]) / len : 0.0;
    return pts[i - 1] + u * (pts[i] - pts[i - 1]);
  };
}

/// One obstacle the straight line crosses, with the two detour waypoints beside it.
struct DetourCandidate {
  int obstacle = 0;
  double along = 0.0;  ///< position of the closest approach along the line, in [0, 1]
  Eigen::Vector3d left, right;
};

/// Obstacles whose constraint surface (margin included) the straight line enters, in order along
/// the line, with waypoints beside them: `clearance` [m] beyond the obstacle's extent along the
/// horizontal normal of the line.
inline std::vector<DetourCandidate> detour_candidates(const PlanningProblem& problem,
                                                      double clearance = 0.3) {
  std::vector<DetourCandidate> out;
  const Eigen::Vector3d p0 = problem.start.position, p1 = problem.goal.position;
  const Eigen::Vector3d d = p1 - p0;
  if (!(d.norm() > 0.0)) return out;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ().cross(d);
  if (normal.norm() < 1e-9 * d.norm()) normal = Eigen::Vector3d::UnitX();
  normal.normalize();
  const int samples = 400;
  for (std::size_t i = 0; i < problem.obstacles.size(); ++i) {
    const ConstraintSurface s = constraint_surface(problem.obstacles[i], problem.safety_margin);
    double worst = kUnbounded, worst_u = 0.0;
    for (int k = 0; k <= samples; ++k) {
      const double u = static_cast<double>(k) / samples;
      const Eigen::Vector3d p = p0 + u * d;
      const double h = level_set<PowerMethod::kStdPow>(s, p[0], p[1], p[2]);
      if (h < worst) worst = h, worst_u = u;
    }
    if (!(worst < 0.0)) continue;
    DetourCandidate c;
    c.obstacle = static_cast<int>(i);
    c.along = worst_u;
    // half-extent of the constraint surface along the normal (bounding box)
    double extent = 0.0;
    for (int a = 0; a < 3; ++a) {
      extent += std::abs(normal[a]) * axis_coordinate(s, a, s.level);
    }
    // offset from the line's closest point to the centre, along the normal
    const Eigen::Vector3d q = p0 + worst_u * d;
    const double centre_offset = (s.center - q).dot(normal);
    const Eigen::Vector3d base = q + centre_offset * normal;
    c.left = base + (extent + clearance) * normal;
    c.right = base - (extent + clearance) * normal;
    // stay inside the position box
    for (Eigen::Vector3d* w : {&c.left, &c.right}) {
      for (int a = 0; a < 3; ++a) {
        (*w)[a] =
            std::clamp((*w)[a], problem.bounds.position_min[a], problem.bounds.position_max[a]);
      }
    }
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(),
            [](const DetourCandidate& a, const DetourCandidate& b) { return a.along < b.along; });
  return out;
}

/// Up to `count` detour waypoint lists (left/right choices for each crossed obstacle, in the
/// order all-left, all-right, then the other combinations). Empty when the line is clear.
inline std::vector<std::vector<Eigen::Vector3d>> detour_waypoint_sets(
    const PlanningProblem& problem, int count) {
  std::vector<std::vector<Eigen::Vector3d>> out;
  if (count <= 0) return out;  // no multi-start: skip the candidates' obstacle crossings
  const std::vector<DetourCandidate> c = detour_candidates(problem);
  if (c.empty()) return out;
  const int k = static_cast<int>(std::min<std::size_t>(c.size(), 16));
  const unsigned long combinations = 1ul << k;
  std::vector<unsigned long> order;
  order.push_back(0);                                       // all left
  if (combinations > 1) order.push_back(combinations - 1);  // all right
  for (unsigned long mask = 1; mask + 1 < combinations; ++mask) order.push_back(mask);
  for (unsigned long mask : order) {
    if (static_cast<int>(out.size()) >= count) break;
    std::vector<Eigen::Vector3d> w;
    for (int i = 0; i < k; ++i) {
      w.push_back(((mask >> i) & 1ul) ? c[static_cast<std::size_t>(i)].right
                                      : c[static_cast<std::size_t>(i)].left);
    }
    out.push_back(w);
  }
  return out;
}

}  // namespace flatquad

// Helpers shared by the planning tests: a random planning problem that exercises every
// constraint family and a free horizon, finite-difference twins of an nlp::Problem's
// derivatives, and independent dense checks of a trajectory.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "flatquad/nlp/problem.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"
#include "flatquad/geometry/distance.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/planning/planning_problem.hpp"

namespace flatquad::testing {

/// A random problem: random boundary states (moving, tilted, rotating), random obstacles off the
/// straight line's ends, attitude/thrust/torque/rate/speed bounds, free horizon, effort cost.
inline PlanningProblem random_planning_problem(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PlanningProblem p;
  p.name = "random-" + std::to_string(seed);
  p.horizon.free = true;
  p.horizon.duration = 5.0;
  p.horizon.min = 2.0;
  p.horizon.max = 12.0;
  p.cost.kind = CostKind::kMinEffort;
  p.cost.effort_quadrature_points = 8;
  p.spline = SplineSpec{2, 7, 5};
  p.collocation.points = 9;
  p.start.position = Eigen::Vector3d(1.0 + 0.5 * u(rng), 1.0 + 0.5 * u(rng), 2.0 + 0.5 * u(rng));
  p.goal.position = Eigen::Vector3d(6.0 + 0.5 * u(rng), 8.0 + 0.5 * u(rng), 3.0 + 0.5 * u(rng));
  for (BoundaryState* s : {&p.start, &p.goal}) {
    s->velocity = 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    s->pitch = 0.2 * u(rng);
    s->roll = 0.2 * u(rng);
    s->pitch_rate = 0.3 * u(rng);
    s->roll_rate = 0.3 * u(rng);
  }
  p.bounds.position_min = Eigen::Vector3d(-5, -5, -5);
  p.bounds.position_max = Eigen::Vector3d(15, 15, 15);
  p.bounds.pitch = Interval{-1.2, 1.2};
  p.bounds.roll = Interval{-1.2, 1.2};
  p.bounds.thrust = Interval{1.0, 15.0};
  p.bounds.pitch_torque = Interval{-0.5, 0.5};
  p.bounds.roll_torque = Interval{-0.5, 0.5};
  p.bounds.pitch_rate = Interval{-4.0, 4.0};
  p.bounds.roll_rate = Interval{-4.0, 4.0};
  p.bounds.max_speed = 8.0;
  for (int i = 0; i < 3; ++i) {
    Superellipsoid ob;
    ob.name = "random " + std::to_string(i + 1);
    const double s = 0.25 + 0.5 * i;  // along the line, away from its ends
    ob.center = p.start.position + s * (p.goal.position - p.start.position) +
                Eigen::Vector3d(u(rng), u(rng), 0.5 * u(rng));
    ob.semi_axes = Eigen::Vector3d(0.6 + 0.3 * u(rng), 0.6 + 0.3 * u(rng), 1.0 + 0.5 * u(rng));
    ob.exponents = Eigen::Vector3d(2.0 + 2.0 * std::floor(2.0 + 2.0 * u(rng)), 2.0,
                                   4.0 + 2.0 * std::floor(1.5 + 1.5 * u(rng)));
    p.obstacles.push_back(ob);
  }
  p.safety_margin = SafetyMargin{0.1, SafetyMarginKind::kDistance};
  return p;
}

/// Worst absolute error of the analytic gradient, Jacobian and Lagrangian Hessian of `problem`
/// at x against central differences with step cbrt(eps) max(1, |x_j|), each relative to
/// max(1, largest entry); sigma and lambda as given.
struct DerivativeErrors {
  double gradient = 0.0;
  double jacobian = 0.0;
  double jacobian_outside_pattern = 0.0;  ///< finite-difference mass outside the sparsity
  double hessian = 0.0;
  double hessian_asymmetry_outside_pattern = 0.0;
};

inline Eigen::MatrixXd dense_jacobian(nlp::Problem& p, const Eigen::VectorXd& x) {
  const nlp::Sparsity& s = p.jacobian_sparsity();
  std::vector<double> v(static_cast<std::size_t>(s.nonzeros()));
  p.jacobian(x.data(), true, v.data());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(p.num_constraints(), p.num_variables());
  for (int k = 0; k < s.nonzeros(); ++k)
    J(s.rows[static_cast<std::size_t>(k)], s.cols[static_cast<std::size_t>(k)]) +=
        v[static_cast<std::size_t>(k)];
  return J;
}

inline Eigen::MatrixXd dense_hessian(nlp::Problem& p, const Eigen::VectorXd& x, double sigma,
                                     const Eigen::VectorXd& lambda) {
  const nlp::Sparsity& s = p.hessian_sparsity();
  std::vector<double> v(static_cast<std::size_t>(s.nonzeros()));
  p.hessian(x.data(), true, sigma, lambda.data(), v.data());
  const int n = p.num_variables();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < s.nonzeros(); ++k) {
    const int i = s.rows[static_cast<std::size_t>(k)], j = s.cols[static_cast<std::size_t>(k)];
    H(i, j) += v[static_cast<std::size_t>(k)];
    if (i != j) H(j, i) += v[static_cast<std::size_t>(k)];
  }
  return H;
}

inline Eigen::VectorXd lagrangian_gradient(nlp::Problem& p, const Eigen::VectorXd& x, double sigma,
                                           const Eigen::VectorXd& lambda) {
  Eigen::VectorXd g(p.num_variables());
  p.gradient(x.data(), true, g.data());
  return sigma * g + dense_jacobian(p, x).transpose() * lambda;
}

inline DerivativeErrors finite_difference_errors(nlp::Problem& p, const Eigen::VectorXd& x,
                                                 double sigma, const Eigen::VectorXd& lambda) {
  const int n = p.num_variables(), m = p.num_constraints();
  DerivativeErrors e;
  const double eps = std::cbrt(std::numeric_limits<double>::epsilon());
  Eigen::VectorXd grad(n);
  p.gradient(x.data(), true, grad.data());
  const Eigen::MatrixXd J = dense_jacobian(p, x);
  const Eigen::MatrixXd H = dense_hessian(p, x, sigma, lambda);
  Eigen::VectorXd grad_fd(n);
  Eigen::MatrixXd J_fd(m, n), H_fd(n, n);
  for (int j = 0; j < n; ++j) {
    const double h = eps * std::max(1.0, std::abs(x[j]));
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    double fp = 0, fm = 0;
    p.objective(xp.data(), true, &fp);
    p.objective(xm.data(), true, &fm);
    grad_fd[j] = (fp - fm) / (2 * h);
    Eigen::VectorXd gp(m), gm(m);
    p.constraints(xp.data(), true, gp.data());
    p.constraints(xm.data(), true, gm.data());
    J_fd.col(j) = (gp - gm) / (2 * h);
    H_fd.col(j) =
        (lagrangian_gradient(p, xp, sigma, lambda) - lagrangian_gradient(p, xm, sigma, lambda)) /
        (2 * h);
  }
  e.gradient = (grad - grad_fd).cwiseAbs().maxCoeff() / std::max(1.0, grad.cwiseAbs().maxCoeff());
  if (m > 0) {
    e.jacobian = (J - J_fd).cwiseAbs().maxCoeff() / std::max(1.0, J.cwiseAbs().maxCoeff());
    // entries outside the declared pattern must vanish
    Eigen::MatrixXd mask = Eigen::MatrixXd::Zero(m, n);
    const nlp::Sparsity& s = p.jacobian_sparsity();
    for (int k = 0; k < s.nonzeros(); ++k)
      mask(s.rows[static_cast<std::size_t>(k)], s.cols[static_cast<std::size_t>(k)]) = 1.0;
    e.jacobian_outside_pattern = (J_fd.array() * (1.0 - mask.array())).abs().maxCoeff() /
                                 std::max(1.0, J.cwiseAbs().maxCoeff());
  }
  e.hessian = (H - H_fd).cwiseAbs().maxCoeff() / std::max(1.0, H.cwiseAbs().maxCoeff());
  return e;
}

/// Largest violation of every obstacle's constraint (20) (margin included, level-set units)
/// over `samples` uniform times, computed directly from FlatTrajectory::jet and
/// level_set<PowerMethod::kStdPow> (independent of verification.hpp).
inline double worst_obstacle_violation(const PlanningProblem& p, const FlatTrajectory& traj,
                                       int samples, double* depth_m = nullptr) {
  double worst = -std::numeric_limits<double>::infinity();
  if (depth_m) *depth_m = 0.0;
  for (const Superellipsoid& ob : p.obstacles) {
    const ConstraintSurface s = constraint_surface(ob, p.safety_margin);
    for (int k = 0; k <= samples; ++k) {
      const double t = traj.t0() + traj.duration() * k / samples;
      const Eigen::Vector3d q = traj.jet<0>(t).col(0);
      const double v = -level_set<PowerMethod::kStdPow>(s, q[0], q[1], q[2]);
      if (v > worst) worst = v;
      if (depth_m && v > 0.0) *depth_m = std::max(*depth_m, -signed_distance(s, q));
    }
  }
  return worst;
}

}  // namespace flatquad::testing

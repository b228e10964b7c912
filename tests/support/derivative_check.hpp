// Finite-difference twins for nlp::Problem derivatives: gradient, Jacobian (dense, so entries
// missing from the sparsity pattern are caught) and Hessian of the Lagrangian (central
// differences of the exact Lagrangian gradient), step cbrt(eps) * max(1, |x_j|).
//
// Errors are relative, |exact - FD| / (1 + |FD|), after subtracting the differencing noise floor
// 100 eps |value| / h of the differenced function (obstacle level sets reach 1e9 far from the
// obstacle, where their FD is rounding noise).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "flatquad/nlp/problem.hpp"

namespace flatquad::testing {

struct DerivativeErrors {
  double gradient = 0.0;  ///< max |exact - FD| / (1 + |FD|)
  double jacobian = 0.0;
  double hessian = 0.0;
  double jacobian_outside_pattern = 0.0;  ///< largest FD entry not in the pattern
  double hessian_outside_pattern = 0.0;
  std::string worst_jacobian, worst_hessian;
};

inline Eigen::MatrixXd dense_jacobian(nlp::Problem& p, const Eigen::VectorXd& x) {
  const nlp::Sparsity& s = p.jacobian_sparsity();
  Eigen::VectorXd v(s.nonzeros());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(p.num_constraints(), p.num_variables());
  if (!p.jacobian(x.data(), true, v.data())) return J * std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < s.nonzeros(); ++k) J(s.rows[k], s.cols[k]) += v[k];
  return J;
}

inline Eigen::VectorXd lagrangian_gradient(nlp::Problem& p, const Eigen::VectorXd& x, double sigma,
                                           const Eigen::VectorXd& lambda) {
  Eigen::VectorXd g(p.num_variables());
  p.gradient(x.data(), true, g.data());
  return sigma * g + dense_jacobian(p, x).transpose() * lambda;
}

inline double excess(double exact, double fd, double noise_floor) {
  return std::max(0.0, std::abs(exact - fd) - noise_floor) / (1.0 + std::abs(fd));
}

inline DerivativeErrors check_derivatives(nlp::Problem& p, const Eigen::VectorXd& x, double sigma,
                                          const Eigen::VectorXd& lambda) {
  const int n = p.num_variables(), m = p.num_constraints();
  DerivativeErrors e;
  const double h0 = std::cbrt(std::numeric_limits<double>::epsilon());
  Eigen::VectorXd grad(n);
  p.gradient(x.data(), true, grad.data());
  const Eigen::MatrixXd J = dense_jacobian(p, x);

  // Hessian, symmetric, from the lower triangle.
  const nlp::Sparsity& hs = p.hessian_sparsity();
  Eigen::VectorXd hv(hs.nonzeros());
  p.hessian(x.data(), true, sigma, lambda.data(), hv.data());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXi in_h = Eigen::MatrixXi::Zero(n, n);
  for (int k = 0; k < hs.nonzeros(); ++k) {
    H(hs.rows[k], hs.cols[k]) += hv[k];
    if (hs.rows[k] != hs.cols[k]) H(hs.cols[k], hs.rows[k]) += hv[k];
    in_h(hs.rows[k], hs.cols[k]) = in_h(hs.cols[k], hs.rows[k]) = 1;
  }
  Eigen::MatrixXi in_j = Eigen::MatrixXi::Zero(m, n);
  const nlp::Sparsity& js = p.jacobian_sparsity();
  for (int k = 0; k < js.nonzeros(); ++k) in_j(js.rows[k], js.cols[k]) = 1;

  double f0 = 0.0;
  Eigen::VectorXd g0(m);
  p.objective(x.data(), true, &f0);
  p.constraints(x.data(), true, g0.data());
  const Eigen::VectorXd l0 = lagrangian_gradient(p, x, sigma, lambda);
  const double noise = 100.0 * std::numeric_limits<double>::epsilon();
  Eigen::VectorXd xp = x, xm = x, gp(m), gm(m);
  for (int j = 0; j < n; ++j) {
    const double h = h0 * std::max(1.0, std::abs(x[j]));
    xp[j] = x[j] + h;
    xm[j] = x[j] - h;
    double fp = 0.0, fm = 0.0;
    p.objective(xp.data(), true, &fp);
    p.objective(xm.data(), true, &fm);
    const double fd = (fp - fm) / (2.0 * h);
    e.gradient = std::max(e.gradient, excess(grad[j], fd, noise * std::abs(f0) / h));
    p.constraints(xp.data(), true, gp.data());
    p.constraints(xm.data(), true, gm.data());
    for (int i = 0; i < m; ++i) {
      const double d = (gp[i] - gm[i]) / (2.0 * h);
      const double err = excess(J(i, j), d, noise * std::abs(g0[i]) / h);
      if (err > e.jacobian) {
        e.jacobian = err;
        e.worst_jacobian = p.constraint_name(i) + " / " + p.variable_name(j);
      }
      if (!in_j(i, j))
        e.jacobian_outside_pattern = std::max(e.jacobian_outside_pattern, std::abs(d));
    }
    const Eigen::VectorXd lp = lagrangian_gradient(p, xp, sigma, lambda);
    const Eigen::VectorXd lm = lagrangian_gradient(p, xm, sigma, lambda);
    for (int i = 0; i < n; ++i) {
      const double d = (lp[i] - lm[i]) / (2.0 * h);
      const double err = excess(H(i, j), d, noise * std::abs(l0[i]) / h);
      if (err > e.hessian) {
        e.hessian = err;
        e.worst_hessian = p.variable_name(i) + " / " + p.variable_name(j);
      }
      if (!in_h(i, j)) e.hessian_outside_pattern = std::max(e.hessian_outside_pattern, std::abs(d));
    }
    xp[j] = xm[j] = x[j];
  }
  return e;
}

}  // namespace flatquad::testing

// The flat planning NLP of a problem with every constraint family at every CGL collocation point,
// at the straight-line first guess, and the finite-difference check of its derivatives at a
// random point near that guess (shared by the planning tests).
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "derivative_check.hpp"
#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/planning/flat/flat_planning_nlp.hpp"
#include "flatquad/planning/initial_guess.hpp"
#include "flatquad/spline/collocation.hpp"

namespace flatquad::testing {

inline std::vector<double> cgl(int n) {
  const Eigen::VectorXd t = chebyshev_gauss_lobatto_points(n);
  return std::vector<double>(t.data(), t.data() + t.size());
}

struct BuiltFlatNlp {
  std::unique_ptr<FlatPlanningNlp> nlp;
  Eigen::VectorXd x0;  ///< the straight-line guess
};

/// Every family of `p` at every collocation point, at the straight-line guess.
inline BuiltFlatNlp build_flat_nlp(const PlanningProblem& p, const FlatNlpOptions& options = {}) {
  BuiltFlatNlp b;
  const auto families = constraint_families(p);
  b.nlp =
      std::make_unique<FlatPlanningNlp>(p, all_sites(families, cgl(p.collocation.points)), options);
  const auto alpha =
      fit_control_points(p, b.nlp->knots(), straight_line_path(p), p.horizon.duration);
  b.x0 = b.nlp->pack(alpha, p.horizon.duration);
  return b;
}

/// The gradient, Jacobian and Hessian of the Lagrangian (random multipliers, objective factor
/// 0.7) against central differences at x0 perturbed by 5 % (seeded), the horizon at 5.3 s when it
/// is free; entries outside the declared patterns must vanish.
inline void expect_derivatives_match_finite_differences(const BuiltFlatNlp& b, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01;
  Eigen::VectorXd x = b.x0;
  for (int j = 0; j < x.size(); ++j) x[j] += 0.05 * n01(rng) * std::max(1.0, std::abs(x[j]));
  if (b.nlp->free_horizon()) x[x.size() - 1] = 5.3;
  Eigen::VectorXd lambda(b.nlp->num_constraints());
  for (int i = 0; i < lambda.size(); ++i) lambda[i] = n01(rng);
  const DerivativeErrors e = check_derivatives(*b.nlp, x, 0.7, lambda);
  EXPECT_LT(e.gradient, 1e-6);
  EXPECT_LT(e.jacobian, 1e-6) << e.worst_jacobian;
  EXPECT_LT(e.jacobian_outside_pattern, 1e-9);
  EXPECT_LT(e.hessian, 1e-5) << e.worst_hessian;
  EXPECT_LT(e.hessian_outside_pattern, 1e-5);
}

}  // namespace flatquad::testing

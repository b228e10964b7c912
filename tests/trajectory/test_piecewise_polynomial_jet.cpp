// PiecewisePolynomialJet (trajectory/piecewise_polynomial_jet.hpp) against the B-spline it copies:
// FlatTrajectory::jet, evaluated independently by the basis recursion.
#include <algorithm>
#include <array>
#include <random>

#include <gtest/gtest.h>

#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/spline/knot_vector.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"
#include "flatquad/trajectory/piecewise_polynomial_jet.hpp"

namespace {

using namespace flatquad;

TEST(PiecewisePolynomialJet, MatchesTheBSplineJetEverywhere) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (const SplineSpec& s : {SplineSpec{1, 12, 11}, SplineSpec{4, 8, 5}, SplineSpec{7, 6, 3}}) {
    const KnotVector kv = KnotVector::clamped_uniform(s.intervals, s.order, s.smoothness);
    std::array<Eigen::VectorXd, 3> alpha;
    for (auto& a : alpha) {
      a.resize(kv.num_control_points());
      for (int j = 0; j < a.size(); ++j) a[j] = u(rng);
    }
    const FlatTrajectory traj(kv, alpha, 1.0, 4.5);
    const PiecewisePolynomialJet poly(traj);
    for (int k = 0; k <= 500; ++k) {
      const double t = 1.0 + 3.5 * k / 500.0;
      const FlatJet a = traj.jet<4>(t), b = poly.jet_at_tau(poly.to_tau(t));
      for (int c = 0; c < 5; ++c) {
        const double scale = std::max(1.0, a.col(c).cwiseAbs().maxCoeff());
        EXPECT_LT((a.col(c) - b.col(c)).cwiseAbs().maxCoeff(), 1e-10 * scale)
            << "N = " << s.intervals << " t = " << t << " derivative " << c;
      }
    }
  }
}

// Per-axis jet orders give bit for bit the entries of the full jet (the dense check asks each
// axis only for the orders its families read).
TEST(PiecewisePolynomialJet, PerAxisOrdersMatchTheFullJetBitForBit) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  const KnotVector kv = KnotVector::clamped_uniform(3, 10, 7);
  std::array<Eigen::VectorXd, 3> alpha;
  for (auto& a : alpha) {
    a.resize(kv.num_control_points());
    for (int j = 0; j < a.size(); ++j) a[j] = u(rng);
  }
  const PiecewisePolynomialJet poly(FlatTrajectory(kv, alpha, 0.0, 5.0));
  for (int k = 0; k <= 200; ++k) {
    const double tau = -1.0 + 2.0 * k / 200.0;
    const FlatJet full = poly.jet_at_tau(tau, 4);
    const FlatJet part = poly.jet_at_tau(tau, std::array<int, 3>{0, 3, 2});
    for (int a = 0; a < 3; ++a) {
      const int top = a == 0 ? 0 : (a == 1 ? 3 : 2);
      for (int o = 0; o <= 4; ++o) {
        if (o <= top) {
          EXPECT_EQ(part(a, o), full(a, o)) << "tau = " << tau << ", axis " << a << ", order " << o;
        } else {
          EXPECT_EQ(part(a, o), 0.0);
        }
      }
    }
  }
}

}  // namespace

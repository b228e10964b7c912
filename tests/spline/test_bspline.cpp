// B-spline basis, knot vectors and collocation matrices (paper eqs. (33)-(37)).
#include <cmath>
#include <random>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "flatquad/spline/bspline.hpp"
#include "flatquad/spline/collocation.hpp"

namespace {

using flatquad::basis_derivatives;
using flatquad::BSpline;
using flatquad::KnotVector;

struct Config {
  int intervals, order, smoothness;
};
std::ostream& operator<<(std::ostream& os, const Config& c) {
  return os << "N=" << c.intervals << " r=" << c.order << " s=" << c.smoothness;
}

class BSplineBasisTest : public ::testing::TestWithParam<Config> {};
/// The configurations with interior breakpoints (N >= 2).
class BSplineBreakpointTest : public ::testing::TestWithParam<Config> {};

std::vector<double> dense_taus(int count) {
  std::vector<double> t;
  for (int i = 0; i <= count; ++i) t.push_back(-1.0 + 2.0 * i / count);
  return t;
}

TEST_P(BSplineBasisTest, ControlPointCountIsNTimesROrderMinusSPlusS) {
  const Config c = GetParam();
  const KnotVector kv = KnotVector::clamped_uniform(c.intervals, c.order, c.smoothness);
  EXPECT_EQ(kv.num_control_points(), c.intervals * (c.order - c.smoothness) + c.smoothness);
  EXPECT_EQ(static_cast<int>(kv.knots().size()), kv.num_control_points() + c.order);
}

TEST_P(BSplineBasisTest, PartitionOfUnityAndNonNegativity) {
  const Config c = GetParam();
  const KnotVector kv = KnotVector::clamped_uniform(c.intervals, c.order, c.smoothness);
  std::vector<double> out(static_cast<std::size_t>(c.order * c.order));
  for (double tau : dense_taus(997)) {
    basis_derivatives(kv, tau, c.order - 1, out.data());
    double sum = 0.0;
    for (int j = 0; j < c.order; ++j) {
      EXPECT_GE(out[static_cast<std::size_t>(j)], -1e-15);
      sum += out[static_cast<std::size_t>(j)];
    }
    EXPECT_NEAR(sum, 1.0, 1e-13);
    for (int k = 1; k < c.order; ++k) {  // derivatives of a constant vanish
      double dsum = 0.0;
      for (int j = 0; j < c.order; ++j) dsum += out[static_cast<std::size_t>(k * c.order + j)];
      EXPECT_NEAR(dsum, 0.0, 1e-7 * std::pow(10.0 * c.intervals, k));
    }
  }
}

TEST_P(BSplineBasisTest, DerivativesMatchCentralFiniteDifferences) {
  const Config c = GetParam();
  const KnotVector kv = KnotVector::clamped_uniform(c.intervals, c.order, c.smoothness);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd alpha(kv.num_control_points());
  for (auto& a : alpha) a = u(rng);
  const BSpline spline(kv, alpha, 0.0, 2.0);  // c = 1: tau and t derivatives coincide in scale
  // Fourth-order central differences: (8 (f(t+h) - f(t-h)) - (f(t+2h) - f(t-2h))) / (12 h).
  const double h = 2e-4;
  std::vector<double> d(static_cast<std::size_t>(c.order)), dp(d.size()), dm(d.size()),
      dp2(d.size()), dm2(d.size());
  for (int i = 0; i < 200; ++i) {
    double t = 2.0 * (i + 0.5) / 200.0;
    // keep away from breakpoints, where derivatives of order >= s may jump
    bool near_break = false;
    for (double b : kv.breakpoints()) near_break |= std::abs(spline.to_tau(t) - b) < 3 * h;
    if (near_break) continue;
    spline.evaluate(t, c.order - 1, d.data());
    spline.evaluate(t + h, c.order - 1, dp.data());
    spline.evaluate(t - h, c.order - 1, dm.data());
    spline.evaluate(t + 2 * h, c.order - 1, dp2.data());
    spline.evaluate(t - 2 * h, c.order - 1, dm2.data());
    for (int k = 0; k + 1 < c.order; ++k) {
      const double fd = (8.0 * (dp[k] - dm[k]) - (dp2[k] - dm2[k])) / (12.0 * h);
      const double scale = std::max({1.0, std::abs(d[k + 1]), std::abs(d[k])});
      EXPECT_NEAR(d[k + 1], fd, 1e-6 * scale) << "derivative " << k + 1 << " at t=" << t;
    }
  }
}

TEST_P(BSplineBasisTest, ReproducesPolynomialsOfDegreeBelowOrder) {
  const Config c = GetParam();
  const KnotVector kv = KnotVector::clamped_uniform(c.intervals, c.order, c.smoothness);
  // Fit the spline to p(tau) = sum a_i tau^i (degree r-1) by least squares on a dense grid; if p
  // lies in the spline space the fit is exact, with all derivatives, everywhere.
  const int nc = kv.num_control_points();
  std::vector<double> coeff(static_cast<std::size_t>(c.order));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto& a : coeff) a = u(rng);
  const auto poly = [&](double x, int k) {
    double s = 0.0;
    for (int i = k; i < c.order; ++i) {
      double f = 1.0;
      for (int m = 0; m < k; ++m) f *= (i - m);
      s += coeff[static_cast<std::size_t>(i)] * f * std::pow(x, i - k);
    }
    return s;
  };
  const Eigen::VectorXd nodes = flatquad::uniform_points(5 * nc);
  const Eigen::MatrixXd B = Eigen::MatrixXd(flatquad::collocation_matrix(kv, nodes, 0));
  Eigen::VectorXd rhs(nodes.size());
  for (int i = 0; i < nodes.size(); ++i) rhs[i] = poly(nodes[i], 0);
  const Eigen::VectorXd alpha = B.colPivHouseholderQr().solve(rhs);
  EXPECT_LT((B * alpha - rhs).norm(), 1e-10 * rhs.norm());
  const BSpline spline(kv, alpha, -1.0, 1.0);
  std::vector<double> d(static_cast<std::size_t>(c.order));
  for (double tau : dense_taus(311)) {
    spline.evaluate(tau, c.order - 1, d.data());
    for (int k = 0; k < c.order; ++k) {
      EXPECT_NEAR(d[k], poly(tau, k), 1e-8 * std::pow(3.0 * c.order, k)) << "k=" << k;
    }
  }
}

TEST_P(BSplineBreakpointTest, ContinuityAtBreakpointsIsExactlySMinusOne) {
  const Config c = GetParam();
  ASSERT_GE(c.intervals, 2);
  const KnotVector kv = KnotVector::clamped_uniform(c.intervals, c.order, c.smoothness);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd alpha(kv.num_control_points());
  for (auto& a : alpha) a = u(rng);
  const BSpline spline(kv, alpha, -1.0, 1.0);
  std::vector<double> left(static_cast<std::size_t>(c.order)), right(left.size());
  for (std::size_t b = 1; b + 1 < kv.breakpoints().size(); ++b) {
    const double tb = kv.breakpoints()[b];
    const double h = 1e-9;
    spline.evaluate(tb - h, c.order - 1, left.data());
    spline.evaluate(tb + h, c.order - 1, right.data());
    for (int k = 0; k < c.smoothness; ++k) {
      const double scale = std::max(1.0, std::abs(left[k]));
      EXPECT_NEAR(left[k], right[k], 1e-5 * scale) << "C^" << k << " at " << tb;
    }
    // derivative s jumps for random control points
    const double jump = std::abs(left[c.smoothness] - right[c.smoothness]);
    EXPECT_GT(jump, 1e-3 * std::max(1.0, std::abs(left[c.smoothness]))) << "no jump in d^s";
  }
}

TEST_P(BSplineBasisTest, CollocationMatrixRowsEqualDirectEvaluation) {
  const Config c = GetParam();
  const KnotVector kv = KnotVector::clamped_uniform(c.intervals, c.order, c.smoothness);
  const Eigen::VectorXd tau = flatquad::chebyshev_gauss_lobatto_points(25);
  const int kmax = std::min(4, c.order - 1);
  const auto Bc = flatquad::collocation_matrix(kv, tau, kmax);
  ASSERT_EQ(Bc.rows(), 25 * (kmax + 1));
  ASSERT_EQ(Bc.cols(), kv.num_control_points());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd alpha(kv.num_control_points());
  for (auto& a : alpha) a = u(rng);
  const Eigen::VectorXd stacked = Bc * alpha;
  const BSpline spline(kv, alpha, -1.0, 1.0);
  std::vector<double> d(static_cast<std::size_t>(kmax + 1));
  for (int j = 0; j < 25; ++j) {
    spline.evaluate(tau[j], kmax, d.data());
    for (int k = 0; k <= kmax; ++k) {
      EXPECT_NEAR(stacked[j * (kmax + 1) + k], d[k], 1e-10 * std::max(1.0, std::abs(d[k])));
    }
  }
  // Local support: no row has more than r nonzeros.
  for (int row = 0; row < Bc.rows(); ++row) EXPECT_LE(Bc.row(row).nonZeros(), c.order);
}

INSTANTIATE_TEST_SUITE_P(Configs, BSplineBasisTest,
                         ::testing::Values(Config{1, 12, 11}, Config{1, 6, 5}, Config{2, 6, 4},
                                           Config{4, 8, 5}, Config{3, 5, 3}, Config{8, 7, 6},
                                           Config{16, 6, 5}, Config{5, 12, 6}, Config{2, 4, 1}));
INSTANTIATE_TEST_SUITE_P(Configs, BSplineBreakpointTest,
                         ::testing::Values(Config{2, 6, 4}, Config{4, 8, 5}, Config{3, 5, 3},
                                           Config{8, 7, 6}, Config{16, 6, 5}, Config{5, 12, 6},
                                           Config{2, 4, 1}));

TEST(BSpline, SingleIntervalEqualsBernsteinBasis) {
  for (int r : {2, 5, 8, 12, 16}) {
    const KnotVector kv = KnotVector::clamped_uniform(1, r, r - 1);
    ASSERT_EQ(kv.num_control_points(), r);
    std::vector<double> out(static_cast<std::size_t>(r));
    const int p = r - 1;
    for (double tau : dense_taus(101)) {
      const int first = basis_derivatives(kv, tau, 0, out.data());
      EXPECT_EQ(first, 0);
      const double s = 0.5 * (tau + 1.0);
      for (int i = 0; i <= p; ++i) {
        const double binom =
            std::tgamma(p + 1.0) / (std::tgamma(i + 1.0) * std::tgamma(p - i + 1.0));
        const double bern = binom * std::pow(s, i) * std::pow(1.0 - s, p - i);
        EXPECT_NEAR(out[static_cast<std::size_t>(i)], bern, 1e-13) << "r=" << r << " i=" << i;
      }
    }
  }
}

template <int R>
void expect_compile_time_order_matches_dynamic() {
  for (int intervals : {1, 3}) {
    const KnotVector kv = KnotVector::clamped_uniform(intervals, R, R - 2);
    std::vector<double> a(static_cast<std::size_t>(R * R)), b(a.size());
    for (double tau : dense_taus(53)) {
      const int fa = basis_derivatives<R>(kv, tau, R - 1, a.data());
      const int fb = basis_derivatives(kv, tau, R - 1, b.data());
      ASSERT_EQ(fa, fb);
      for (std::size_t i = 0; i < a.size(); ++i) ASSERT_DOUBLE_EQ(a[i], b[i]);
    }
  }
}

TEST(BSpline, EveryCompileTimeOrderMatchesTheRuntimeOrder) {
  expect_compile_time_order_matches_dynamic<3>();
  expect_compile_time_order_matches_dynamic<4>();
  expect_compile_time_order_matches_dynamic<5>();
  expect_compile_time_order_matches_dynamic<6>();
  expect_compile_time_order_matches_dynamic<8>();
  expect_compile_time_order_matches_dynamic<10>();
  expect_compile_time_order_matches_dynamic<12>();
  expect_compile_time_order_matches_dynamic<16>();
}

TEST(BSpline, TimeScalingFollowsEquation34) {
  const KnotVector kv = KnotVector::clamped_uniform(2, 6, 5);
  Eigen::VectorXd alpha = Eigen::VectorXd::LinSpaced(kv.num_control_points(), 0.0, 3.0);
  const BSpline in_tau(kv, alpha, -1.0, 1.0);
  const BSpline in_t(kv, alpha, 2.0, 7.0);
  EXPECT_DOUBLE_EQ(in_t.to_tau(2.0), -1.0);
  EXPECT_DOUBLE_EQ(in_t.to_tau(7.0), 1.0);
  EXPECT_DOUBLE_EQ(in_t.to_tau(4.5), 0.0);
  EXPECT_DOUBLE_EQ(in_t.to_time(in_t.to_tau(3.3)), 3.3);
  const double c = 2.0 / 5.0;
  for (double t : {2.0, 3.1, 5.5, 7.0}) {
    for (int k = 0; k < 6; ++k) {
      EXPECT_NEAR(in_t.evaluate(t, k), std::pow(c, k) * in_tau.evaluate(in_t.to_tau(t), k), 1e-12);
    }
  }
}

TEST(KnotVector, RejectsInconsistentParameters) {
  EXPECT_THROW(KnotVector::clamped_uniform(0, 6, 5), flatquad::Error);
  EXPECT_THROW(KnotVector::clamped_uniform(2, 6, 6), flatquad::Error);
  EXPECT_THROW(KnotVector::clamped_uniform(2, 1, 0), flatquad::Error);
  EXPECT_THROW(KnotVector::clamped_uniform(2, 17, 3), flatquad::Error);
  try {
    KnotVector::clamped_uniform(2, 6, 7);
    FAIL();
  } catch (const flatquad::Error& e) {
    EXPECT_NE(std::string(e.what()).find("smoothness"), std::string::npos);
  }
}

TEST(Collocation, ChebyshevGaussLobattoPointsAreChebyshevExtrema) {
  for (int n : {2, 3, 5, 25, 100}) {
    const Eigen::VectorXd tau = flatquad::chebyshev_gauss_lobatto_points(n);
    ASSERT_EQ(tau.size(), n);
    EXPECT_EQ(tau[0], -1.0);
    EXPECT_EQ(tau[n - 1], 1.0);
    for (int k = 0; k + 1 < n; ++k) EXPECT_LT(tau[k], tau[k + 1]);
    // interior points are the zeros of T'_{n-1}: |T_{n-1}(tau_k)| = 1 at every point (eq. (36))
    for (int k = 0; k < n; ++k) {
      EXPECT_NEAR(std::abs(std::cos((n - 1) * std::acos(tau[k]))), 1.0, 1e-12);
    }
  }
  const Eigen::VectorXd u = flatquad::uniform_points(5);
  EXPECT_NEAR(u[1], -0.5, 1e-15);
  EXPECT_NEAR(u[2], 0.0, 1e-15);
  EXPECT_THROW(flatquad::chebyshev_gauss_lobatto_points(1), flatquad::Error);
}

}  // namespace

// Chebyshev pseudospectral tools (spline/chebyshev.hpp) against exact polynomial calculus.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "flatquad/spline/chebyshev.hpp"

namespace flatquad {
namespace {

// p(x) = sum_m c_m x^m with its exact derivative and integral over [-1, 1].
struct Monomials {
  std::vector<double> c;
  double value(double x) const {
    double s = 0.0;
    for (std::size_t m = c.size(); m-- > 0;) s = s * x + c[m];
    return s;
  }
  double derivative(double x) const {
    double s = 0.0;
    for (std::size_t m = c.size(); m-- > 1;) s = s * x + static_cast<double>(m) * c[m];
    return s;
  }
  double integral() const {
    double s = 0.0;
    for (std::size_t m = 0; m < c.size(); m += 2) s += 2.0 * c[m] / static_cast<double>(m + 1);
    return s;
  }
  static Monomials random(int degree, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Monomials p;
    for (int m = 0; m <= degree; ++m) p.c.push_back(u(rng));
    return p;
  }
};

// Chebyshev polynomial T_m(x) = cos(m acos x) and its derivative m sin(m t) / sin(t), x = cos t.
double chebyshev_t(int m, double x) { return std::cos(m * std::acos(std::clamp(x, -1.0, 1.0))); }
double chebyshev_t_derivative(int m, double x) {
  if (x >= 1.0) return 1.0 * m * m;
  if (x <= -1.0) return (m % 2 == 0 ? -1.0 : 1.0) * m * m;
  const double t = std::acos(x);
  return m * std::sin(m * t) / std::sin(t);
}

class ChebyshevSizes : public ::testing::TestWithParam<int> {};

TEST_P(ChebyshevSizes, DifferentiationMatrixIsExactBelowDegreeN) {
  const int n = GetParam();
  const Eigen::VectorXd tau = chebyshev_gauss_lobatto_points(n);
  const Eigen::MatrixXd D = chebyshev_differentiation_matrix(n);
  for (int degree = 0; degree < n; ++degree) {
    const Monomials p = Monomials::random(degree, 100u * n + degree);
    Eigen::VectorXd f(n), exact(n);
    for (int k = 0; k < n; ++k) {
      f[k] = p.value(tau[k]);
      exact[k] = p.derivative(tau[k]);
    }
    const Eigen::VectorXd df = D * f;
    // D has norm O(n^2); rounding in f is amplified by that much at most.
    const double tol = 1e-13 * n * n * (1.0 + exact.cwiseAbs().maxCoeff());
    for (int k = 0; k < n; ++k) {
      EXPECT_NEAR(df[k], exact[k], tol) << "n=" << n << " degree=" << degree << " k=" << k;
    }
  }
  // Rows sum to zero: constants have zero derivative.
  EXPECT_LT((D * Eigen::VectorXd::Ones(n)).cwiseAbs().maxCoeff(), 1e-12 * n * n);
}

TEST_P(ChebyshevSizes, DifferentiationMatrixIsNotExactAtDegreeN) {
  // The reverse property: T_n is not in the interpolation space (it aliases on the n points), so
  // D must miss its derivative badly (the test above could not pass with a D that was, say,
  // exact for everything).
  const int n = GetParam();
  const Eigen::VectorXd tau = chebyshev_gauss_lobatto_points(n);
  const Eigen::MatrixXd D = chebyshev_differentiation_matrix(n);
  Eigen::VectorXd f(n), exact(n);
  for (int k = 0; k < n; ++k) {
    f[k] = chebyshev_t(n, tau[k]);
    exact[k] = chebyshev_t_derivative(n, tau[k]);
  }
  EXPECT_GT((D * f - exact).cwiseAbs().maxCoeff(), 0.1 * n);
}

TEST_P(ChebyshevSizes, ClenshawCurtisIsExactBelowDegreeN) {
  const int n = GetParam();
  const Eigen::VectorXd tau = chebyshev_gauss_lobatto_points(n);
  const Eigen::VectorXd c = clenshaw_curtis_weights(n);
  EXPECT_NEAR(c.sum(), 2.0, 1e-14 * n);
  EXPECT_GT(c.minCoeff(), 0.0);  // Clenshaw-Curtis weights are positive
  for (int degree = 0; degree < n; ++degree) {
    const Monomials p = Monomials::random(degree, 7u * n + degree);
    double q = 0.0;
    for (int k = 0; k < n; ++k) q += c[k] * p.value(tau[k]);
    EXPECT_NEAR(q, p.integral(), 1e-14 * n) << "n=" << n << " degree=" << degree;
  }
  for (int degree = 0; degree < n; ++degree) {  // each monomial on its own
    double q = 0.0;
    for (int k = 0; k < n; ++k) q += c[k] * std::pow(tau[k], degree);
    const double exact = degree % 2 == 1 ? 0.0 : 2.0 / (degree + 1);
    EXPECT_NEAR(q, exact, 1e-14 * n) << "n=" << n << " x^" << degree;
  }
}

TEST_P(ChebyshevSizes, ClenshawCurtisIsNotExactForHighDegree) {
  // T_m with m even and m >= n + 1 aliases to a lower-degree polynomial on the points, whose
  // integral differs from integral T_m = 2 / (1 - m^2).
  const int n = GetParam();
  const Eigen::VectorXd tau = chebyshev_gauss_lobatto_points(n);
  const Eigen::VectorXd c = clenshaw_curtis_weights(n);
  const int m = (n + 1) % 2 == 0 ? n + 1 : n + 2;
  double q = 0.0;
  for (int k = 0; k < n; ++k) q += c[k] * chebyshev_t(m, tau[k]);
  EXPECT_GT(std::abs(q - 2.0 / (1.0 - m * m)), 1e-4) << "n=" << n << " T_" << m;
}

TEST_P(ChebyshevSizes, InterpolantReproducesPolynomialsAndTheirTimeDerivatives) {
  const int n = GetParam();
  const double t0 = 1.5, tf = 6.5;  // tau = (2t - (tf + t0)) / (tf - t0), eq. (34)
  const Monomials p = Monomials::random(n - 1, 31u * n);
  Eigen::MatrixXd values(1, n);
  const Eigen::VectorXd tau = chebyshev_gauss_lobatto_points(n);
  for (int k = 0; k < n; ++k) values(0, k) = p.value(tau[k]);
  const ChebyshevInterpolant f(values, t0, tf);
  const ChebyshevInterpolant df = f.derivative(1);
  for (int i = 0; i <= 40; ++i) {
    const double t = t0 + (tf - t0) * i / 40.0 + (i % 3 == 1 ? 1e-3 : 0.0);
    const double s = (2.0 * t - (tf + t0)) / (tf - t0);
    if (s > 1.0) continue;
    EXPECT_NEAR(f(t)[0], p.value(s), 1e-12 * n) << "t=" << t;
    // d/dt = (2 / (tf - t0)) d/dtau
    EXPECT_NEAR(df(t)[0], 2.0 / (tf - t0) * p.derivative(s), 1e-11 * n * n) << "t=" << t;
  }
  EXPECT_DOUBLE_EQ(f.node_time(0), t0);
  EXPECT_DOUBLE_EQ(f.node_time(n - 1), tf);
}

INSTANTIATE_TEST_SUITE_P(Points, ChebyshevSizes, ::testing::Values(2, 3, 4, 5, 8, 13, 25, 40));

TEST(Chebyshev, RejectsTooFewPoints) {
  EXPECT_THROW(chebyshev_differentiation_matrix(1), Error);
  EXPECT_THROW(clenshaw_curtis_weights(0), Error);
  EXPECT_THROW(ChebyshevInterpolant(Eigen::MatrixXd::Zero(2, 1), 0.0, 1.0), Error);
  EXPECT_THROW(ChebyshevInterpolant(Eigen::MatrixXd::Zero(2, 3), 1.0, 1.0), Error);
}

TEST(Chebyshev, KnownSmallCases) {
  // n = 3: points -1, 0, 1; Simpson's rule; D of the quadratic interpolant.
  const Eigen::VectorXd c = clenshaw_curtis_weights(3);
  EXPECT_NEAR(c[0], 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(c[1], 4.0 / 3.0, 1e-15);
  EXPECT_NEAR(c[2], 1.0 / 3.0, 1e-15);
  const Eigen::MatrixXd D = chebyshev_differentiation_matrix(3);
  Eigen::Matrix3d expected;
  expected << -1.5, 2.0, -0.5, -0.5, 0.0, 0.5, 0.5, -2.0, 1.5;
  EXPECT_LT((D - expected).cwiseAbs().maxCoeff(), 1e-14);
}

}  // namespace
}  // namespace flatquad

// Dual2 against finite differences: every elementary function and a composite of them; Dual1
// against Dual2 and finite differences.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "flatquad/detail/autodiff/dual1.hpp"
#include "flatquad/detail/autodiff/dual2.hpp"
#include "flatquad/geometry/power.hpp"

namespace {

namespace autodiff = flatquad::autodiff;
using flatquad::autodiff::Dual2;
constexpr int kN = 3;
using D = Dual2<kN>;

template <class F>
void check_against_finite_differences(F f, std::array<double, kN> x, double tol_grad,
                                      double tol_hess) {
  std::array<D, kN> xd;
  for (int i = 0; i < kN; ++i) xd[i] = D::variable(x[i], i);
  const D y = f(xd);
  const auto fv = [&](std::array<double, kN> p) { return f(p); };
  EXPECT_NEAR(y.v, fv(x), 1e-14 * (1.0 + std::abs(y.v)));
  for (int i = 0; i < kN; ++i) {
    const double h = std::cbrt(2.2e-16) * std::max(1.0, std::abs(x[i]));
    auto xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    const double fd = (fv(xp) - fv(xm)) / (2 * h);
    EXPECT_NEAR(y.g[i], fd, tol_grad * (1.0 + std::abs(fd))) << "gradient " << i;
  }
  for (int i = 0; i < kN; ++i) {
    for (int j = 0; j <= i; ++j) {
      const double hi = 1e-4 * std::max(1.0, std::abs(x[i]));
      const double hj = 1e-4 * std::max(1.0, std::abs(x[j]));
      auto at = [&](double si, double sj) {
        auto p = x;
        p[i] += si * hi;
        p[j] += sj * hj;
        return fv(p);
      };
      const double fd = (at(1, 1) - at(1, -1) - at(-1, 1) + at(-1, -1)) / (4 * hi * hj);
      EXPECT_NEAR(y.hessian(i, j), fd, tol_hess * (1.0 + std::abs(fd))) << "hessian " << i << j;
    }
  }
}

TEST(Dual2, ElementaryFunctionsMatchFiniteDifferences) {
  using flatquad::autodiff::pow_abs;
  using std::asin, std::atan, std::atan2, std::cos, std::exp, std::log, std::sin, std::sqrt,
      std::tan;
  const std::array<double, kN> x{0.3, -0.7, 1.4};
  check_against_finite_differences([](auto a) { return a[0] * a[1] + a[2] / a[0]; }, x, 1e-8, 1e-5);
  check_against_finite_differences([](auto a) { return sqrt(a[2] * a[2] + a[0]); }, x, 1e-8, 1e-5);
  check_against_finite_differences([](auto a) { return sin(a[0] * a[1]) + cos(a[2]); }, x, 1e-8,
                                   1e-5);
  check_against_finite_differences([](auto a) { return tan(a[0]) * exp(a[1]) - log(a[2]); }, x,
                                   1e-8, 1e-5);
  check_against_finite_differences([](auto a) { return atan(a[0] * a[2]) + asin(a[1] / 2.0); }, x,
                                   1e-8, 1e-5);
  check_against_finite_differences([](auto a) { return atan2(a[1], a[2] - a[0]); }, x, 1e-8, 1e-5);
  check_against_finite_differences([](auto a) { return atan2(-a[0], a[1]); }, x, 1e-8, 1e-5);
  check_against_finite_differences(
      [](auto a) { return pow_abs(a[1], 10.0) + pow_abs(a[2] - 1.0, 2.5); }, x, 1e-8, 1e-5);
  check_against_finite_differences([](auto a) { return 3.0 / (a[0] - a[1]) - 2.0 * a[2] + 1.0; }, x,
                                   1e-8, 1e-5);
}

TEST(Dual2, RandomCompositesMatchFiniteDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int trial = 0; trial < 50; ++trial) {
    const std::array<double, kN> x{u(rng), u(rng), u(rng)};
    check_against_finite_differences(
        [](auto a) {
          using std::atan2, std::sqrt;
          using flatquad::autodiff::pow_abs;
          const auto w = a[2] * a[2] + 9.81;
          const auto r = sqrt(a[0] * a[0] + w * w);
          return atan2(-a[1], r) * w + pow_abs(a[0] / 0.9, 2.0) + pow_abs(a[1], 10.0);
        },
        x, 1e-7, 1e-4);
  }
}

TEST(Dual2, PowAbsIsSmoothAtZeroForEvenExponents) {
  const D a = D::variable(0.0, 0);
  const D p2 = flatquad::autodiff::pow_abs(a, 2.0);
  EXPECT_EQ(p2.v, 0.0);
  EXPECT_EQ(p2.g[0], 0.0);
  EXPECT_EQ(p2.hessian(0, 0), 2.0);
  const D p10 = flatquad::autodiff::pow_abs(a, 10.0);
  EXPECT_EQ(p10.hessian(0, 0), 0.0);
}

// Dual1 against Dual2 (same gradients) and central differences, on a composite of every
// operation it implements.
template <class S>
S composite(const S& a, const S& b, const S& c) {
  using std::atan2;
  using std::exp;
  using std::log;
  using std::sqrt;
  const S r = sqrt(a * a + b * b + 1.0);
  return atan2(-b, r) * (2.0 - c) / (1.0 + a * a) + log(3.0 + c * c) * exp(0.1 * b) -
         4.0 / (2.0 + r) + atan2(c, S(2.0)) + atan2(S(1.5), a + 3.0) +
         flatquad::pow_abs(a - 0.3, 3.5) + flatquad::pow_abs(c, 10.0) - (-a);
}

TEST(Dual1, GradientsEqualDual2AndFiniteDifferences) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int k = 0; k < 200; ++k) {
    const std::array<double, 3> x{u(rng), u(rng), u(rng)};
    using D1 = autodiff::Dual1<3>;
    using D2 = autodiff::Dual2<3>;
    const D1 f1 = composite(D1::variable(x[0], 0), D1::variable(x[1], 1), D1::variable(x[2], 2));
    const D2 f2 = composite(D2::variable(x[0], 0), D2::variable(x[1], 1), D2::variable(x[2], 2));
    EXPECT_NEAR(f1.v, f2.v, 1e-15 * std::max(1.0, std::abs(f2.v)));
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(f1.g[static_cast<std::size_t>(i)], f2.g[static_cast<std::size_t>(i)],
                  1e-14 * std::max(1.0, std::abs(f2.g[static_cast<std::size_t>(i)])));
      std::array<double, 3> xp = x, xm = x;
      const double h = 1e-6;
      xp[static_cast<std::size_t>(i)] += h;
      xm[static_cast<std::size_t>(i)] -= h;
      const double fd = (composite(xp[0], xp[1], xp[2]) - composite(xm[0], xm[1], xm[2])) / (2 * h);
      EXPECT_NEAR(f1.g[static_cast<std::size_t>(i)], fd, 1e-6 * std::max(1.0, std::abs(fd)));
    }
  }
}

}  // namespace

// Superellipsoid obstacles (19)-(20): the |a|^p kernel's two methods against each other, the
// level set against hand-computed surfaces and finite differences, and the Euclidean distance
// against exact spheres, brute force and an independent bisection solver.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "flatquad/detail/autodiff/dual1.hpp"
#include "flatquad/detail/autodiff/dual2.hpp"
#include "flatquad/geometry/distance.hpp"
#include "flatquad/geometry/power.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "paper_scenarios.hpp"
#include "superellipsoid_reference.hpp"

namespace {

using namespace flatquad;
namespace fqt = flatquad::testing;
constexpr PowerMethod kStdPow = PowerMethod::kStdPow;
constexpr PowerMethod kSquaring = PowerMethod::kIntegerSquaring;

Superellipsoid paper_block() {  // eq. (105)
  return fqt::make_obstacle("block", {2, 7, 5}, {2, 1, 5}, {10, 10, 10});
}
Superellipsoid paper_cylinder() {  // eq. (108)
  return fqt::make_obstacle("cylinder", {2, 3, 5}, {0.9, 0.9, 5}, {2, 2, 10});
}

// ---- the kernel ----------------------------------------------------------------------------

// Repeated squaring against std::pow, and the value-only form bit for bit the value of the
// derivative form (the NLP's value passes and its derivative passes must agree exactly).
TEST(PowAbs, SquaringEqualsStdPowAndItsDerivativeFormBitForBit) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> a_dist(-3.0, 3.0);
  for (double p : {2.0, 3.0, 4.0, 10.0, 2.5, 7.3, 64.0, 65.0}) {
    const Exponent e(p);
    for (int k = 0; k < 2000; ++k) {
      const double a = k == 0 ? 0.0 : a_dist(rng);
      double f0, f1, f2;
      detail::pow_abs_with_derivatives(a, e, &f0, &f1, &f2);
      const double fast = pow_abs<kSquaring>(a, e);
      EXPECT_EQ(fast, f0) << "a = " << a << ", p = " << p;
      const double reference = pow_abs<kStdPow>(a, e);
      EXPECT_EQ(reference, std::pow(std::abs(a), p));
      EXPECT_NEAR(fast, reference, 1e-13 * std::max(1.0, reference))
          << "a = " << a << ", p = " << p;
    }
  }
}

TEST(PowAbs, ExponentsAreClassifiedOnce) {
  EXPECT_EQ(Exponent(2.0).squarings, 0);
  EXPECT_EQ(Exponent(10.0).squarings, 8);
  EXPECT_EQ(Exponent(64.0).squarings, 62);
  EXPECT_EQ(Exponent(65.0).squarings, -1);  // beyond the squaring range: std::pow
  EXPECT_EQ(Exponent(2.5).squarings, -1);
}

// Both methods on Dual2 (value, gradient, Hessian) and Dual1 (gradient), for integer and
// non-integer exponents.
TEST(LevelSet, SquaringEqualsStdPowWithDerivatives) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (const Eigen::Vector3d& e :
       {Eigen::Vector3d(10, 10, 10), Eigen::Vector3d(2, 2, 10), Eigen::Vector3d(2.5, 3.7, 4.0)}) {
    const ConstraintSurface s{{1.0, -0.5, 2.0}, {1.5, 0.7, 2.5}, e, 1.1};
    for (int i = 0; i < 100; ++i) {
      using D = autodiff::Dual2<3>;
      const D x = D::variable(1.0 + u(rng), 0), y = D::variable(-0.5 + u(rng), 1),
              z = D::variable(2.0 + u(rng), 2);
      const D a = level_set<kSquaring>(s, x, y, z), b = level_set<kStdPow>(s, x, y, z);
      EXPECT_NEAR(a.v, b.v, 1e-12 * std::max(1.0, std::abs(b.v)));
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(a.g[k], b.g[k], 1e-11 * std::max(1.0, std::abs(b.g[k])));
      for (int k = 0; k < D::kHessianSize; ++k) {
        EXPECT_NEAR(a.h[k], b.h[k], 1e-10 * std::max(1.0, std::abs(b.h[k])));
      }
      EXPECT_NEAR(level_set<kSquaring>(s, x.v, y.v, z.v), b.v,
                  1e-12 * std::max(1.0, std::abs(b.v)));
      using D1 = autodiff::Dual1<3>;
      const D1 c =
          level_set<kSquaring>(s, D1::variable(x.v, 0), D1::variable(y.v, 1), D1::variable(z.v, 2));
      EXPECT_EQ(c.v, a.v);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(c.g[k], a.g[k]);
    }
  }
}

// The precomputed evaluator is bit for bit the squaring level set.
TEST(LevelSet, PrecomputedEvaluatorEqualsTheFunctionBitForBit) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  for (const Eigen::Vector3d& e : {Eigen::Vector3d(2, 2, 10), Eigen::Vector3d(10, 10, 10),
                                   Eigen::Vector3d(3, 4.5, 64), Eigen::Vector3d(2.25, 6, 9)}) {
    const ConstraintSurface s{{1.0, -0.5, 2.0}, {0.9, 1.7, 3.0}, e, 1.1};
    const LevelSet h(s);
    for (int k = 0; k < 3000; ++k) {
      const Eigen::Vector3d p = k == 0 ? s.center : Eigen::Vector3d(u(rng), u(rng), u(rng));
      EXPECT_EQ(h(p[0], p[1], p[2]), level_set<kSquaring>(s, p[0], p[1], p[2]));
      const double fast = h.first_order_distance<kSquaring>(p);
      const double reference = h.first_order_distance<kStdPow>(p);
      if (k == 0) {  // the centre: no gradient
        EXPECT_EQ(fast, -std::numeric_limits<double>::infinity());
        EXPECT_EQ(reference, -std::numeric_limits<double>::infinity());
      } else {
        EXPECT_NEAR(fast, reference, 1e-12 * std::max(1.0, std::abs(reference)));
      }
    }
  }
}

// ---- the level set -------------------------------------------------------------------------

TEST(LevelSet, PaperConstraintsShrinkAtZeroAltitude) {
  // At z = 0 the z-term ((0 - 5)/5)^10 = 1, so (114) reads ((x-2)/0.9)^2 + ((y-3)/0.9)^2 >= 0.1:
  // the cylinder's constraint radius there is 0.9 sqrt(0.1) = 0.2846 m.
  const ConstraintSurface s =
      constraint_surface(paper_cylinder(), {0.1, SafetyMarginKind::kLevelSet});
  const double r = 0.9 * std::sqrt(0.1);
  EXPECT_NEAR(level_set<kStdPow>(s, 2.0 + r, 3.0, 0.0), 0.0, 1e-12);
  EXPECT_LT(level_set<kStdPow>(s, 2.0 + 0.9 * r, 3.0, 0.0), 0.0);
  EXPECT_GT(level_set<kStdPow>(s, 2.0 + 1.1 * r, 3.0, 0.0), 0.0);
  // Mid-height the full 0.9 m radius (plus the level-set margin) applies.
  EXPECT_NEAR(level_set<kStdPow>(s, 2.0 + 0.9 * std::sqrt(1.1), 3.0, 5.0), 0.0, 1e-12);
  // The bounding box of the margin surface: 0.9 sqrt(1.1) across, 5 * 1.1^(1/10) up.
  EXPECT_NEAR(axis_coordinate(s, 0, s.level), 0.9 * std::sqrt(1.1), 1e-15);
  EXPECT_NEAR(axis_coordinate(s, 2, s.level), 5.0 * std::pow(1.1, 0.1), 1e-14);
}

TEST(LevelSet, DistanceMarginInflatesSemiAxes) {
  const ConstraintSurface s =
      constraint_surface(paper_cylinder(), {0.25, SafetyMarginKind::kDistance});
  EXPECT_NEAR(level_set<kStdPow>(s, 2.0 + 1.15, 3.0, 5.0), 0.0, 1e-12);
}

TEST(LevelSet, GradientMatchesCentralDifferences) {
  using D = autodiff::Dual2<3>;
  const ConstraintSurface s = constraint_surface(paper_block(), {0.1, SafetyMarginKind::kLevelSet});
  const Eigen::Vector3d p(3.1, 8.2, 0.0);
  for (PowerMethod m : {kStdPow, kSquaring}) {
    auto h = [&](const auto& x, const auto& y, const auto& z) {
      return m == kStdPow ? level_set<kStdPow>(s, x, y, z) : level_set<kSquaring>(s, x, y, z);
    };
    const D value = h(D::variable(p[0], 0), D::variable(p[1], 1), D::variable(p[2], 2));
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector3d a = p, b = p;
      const double step = 1e-6;
      a[i] += step;
      b[i] -= step;
      const double fd = (h(a[0], a[1], a[2]) - h(b[0], b[1], b[2])) / (2 * step);
      EXPECT_NEAR(value.g[i], fd, 1e-6 * std::max(1.0, std::abs(fd)));
    }
  }
}

// ---- the distance --------------------------------------------------------------------------

TEST(SignedDistance, OfASphereIsExact) {
  const ConstraintSurface s =
      nominal_surface(fqt::make_obstacle("sphere", {1, -2, 0.5}, {1.5, 1.5, 1.5}, {2, 2, 2}));
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-4, 4);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const double exact = (p - s.center).norm() - 1.5;
    EXPECT_NEAR(signed_distance(s, p), exact, 1e-9) << p.transpose();
  }
}

TEST(SignedDistance, OutsideAnEllipsoidMatchesBruteForce) {
  const ConstraintSurface s =
      nominal_surface(fqt::make_obstacle("ellipsoid", {0, 0, 0}, {2.0, 1.0, 0.5}, {2, 2, 2}));
  // brute force over a fine parametrization of the surface
  auto brute = [&](const Eigen::Vector3d& p) {
    double best = 1e9;
    for (int i = 0; i <= 400; ++i) {
      const double th = M_PI * i / 400;
      for (int j = 0; j <= 800; ++j) {
        const double ph = 2 * M_PI * j / 800;
        const Eigen::Vector3d q(2.0 * std::sin(th) * std::cos(ph),
                                1.0 * std::sin(th) * std::sin(ph), 0.5 * std::cos(th));
        best = std::min(best, (q - p).norm());
      }
    }
    return best;
  };
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(3, 1, 0.2), Eigen::Vector3d(-1, 2, 1), Eigen::Vector3d(0.5, -0.3, 1.5)}) {
    EXPECT_NEAR(signed_distance(s, p), brute(p), 2e-3) << p.transpose();
  }
}

// The Newton/Illinois projection against the nested-bisection reference, on the paper's
// obstacles, nominal and with the level-set margin.
TEST(SignedDistance, OutsideMatchesTheBisectionReference) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-6.0, 6.0);
  int outside = 0;
  for (const Superellipsoid& ob : fqt::paper_obstacles()) {
    for (double level : {1.0, 1.1}) {
      ConstraintSurface s = nominal_surface(ob);
      s.level = level;
      for (int i = 0; i < 60; ++i) {
        const Eigen::Vector3d p = ob.center + Eigen::Vector3d(u(rng), u(rng), u(rng));
        if (!(fqt::reference_sum(s, p - s.center) > s.level)) continue;
        ++outside;
        const double reference = fqt::reference_outside_distance(s, p);
        EXPECT_NEAR(signed_distance(s, p), reference, 1e-8 * std::max(1.0, reference))
            << ob.name << " at " << p.transpose();
      }
    }
  }
  EXPECT_GT(outside, 300);  // most samples are outside: the comparison ran
}

TEST(SignedDistance, DepthInsideABlockIsTheDistanceToTheNearestFace) {
  const ConstraintSurface s = nominal_surface(paper_block());
  // 0.3 m inside the y = 8 face at mid-height and mid-length: the x- and z-terms are ~0
  EXPECT_NEAR(signed_distance(s, Eigen::Vector3d(2.0, 7.7, 5.0)), -0.3, 1e-6);
  // outside straight across the face
  EXPECT_NEAR(signed_distance(s, Eigen::Vector3d(2.0, 8.4, 5.0)), 0.4, 1e-6);
}

// Near the surface the first-order estimate the clearance search ranks with approaches the
// distance (error of second order in the offset).
TEST(SignedDistance, FirstOrderEstimateIsFirstOrderAccurate) {
  const ConstraintSurface s =
      nominal_surface(fqt::make_obstacle("ellipsoid", {0, 0, 0}, {2.0, 1.0, 0.5}, {2, 2, 2}));
  const LevelSet h(s);
  const Eigen::Vector3d on_surface(2.0 * std::cos(0.3), 1.0 * std::sin(0.3), 0.0);
  for (double offset : {1e-2, 1e-3}) {
    const Eigen::Vector3d p = on_surface * (1.0 + offset);
    const double d = signed_distance(s, p);
    EXPECT_NEAR(h.first_order_distance(p), d, 10.0 * d * offset);
  }
}

}  // namespace

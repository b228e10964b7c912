// Superellipsoid constraints (19)-(20) and the metric clearance used in reports.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "flatquad/planning/obstacle.hpp"

namespace {

using namespace flatquad;

Superellipsoid paper_block() {  // eq. (105)
  Superellipsoid b;
  b.center = {2, 7, 5};
  b.semi_axes = {2, 1, 5};
  b.exponents = {10, 10, 10};
  return b;
}
Superellipsoid paper_cylinder() {  // eq. (108)
  Superellipsoid c;
  c.center = {2, 3, 5};
  c.semi_axes = {0.9, 0.9, 5};
  c.exponents = {2, 2, 10};
  return c;
}

TEST(Obstacle, PaperConstraintsShrinkAtZeroAltitude) {
  // At z = 0 the z-term ((0 - 5)/5)^10 = 1, so (114) reads ((x-2)/0.9)^2 + ((y-3)/0.9)^2 >= 0.1:
  // the cylinder's constraint radius there is 0.9 sqrt(0.1) = 0.2846 m.
  const ConstraintSurface s = constraint_surface(paper_cylinder(), {0.1, SafetyMarginKind::kLevelSet});
  const double r = 0.9 * std::sqrt(0.1);
  EXPECT_NEAR(obstacle_constraint(s, 2.0 + r, 3.0, 0.0), 0.0, 1e-12);
  EXPECT_LT(obstacle_constraint(s, 2.0 + 0.9 * r, 3.0, 0.0), 0.0);
  EXPECT_GT(obstacle_constraint(s, 2.0 + 1.1 * r, 3.0, 0.0), 0.0);
  // Mid-height the full 0.9 m radius (plus the level-set margin) applies.
  EXPECT_NEAR(obstacle_constraint(s, 2.0 + 0.9 * std::sqrt(1.1), 3.0, 5.0), 0.0, 1e-12);
}

TEST(Obstacle, DistanceMarginInflatesSemiAxes) {
  const ConstraintSurface s = constraint_surface(paper_cylinder(), {0.25, SafetyMarginKind::kDistance});
  EXPECT_NEAR(obstacle_constraint(s, 2.0 + 1.15, 3.0, 5.0), 0.0, 1e-12);
}

TEST(Obstacle, SignedDistanceOfASphereIsExact) {
  Superellipsoid sphere;
  sphere.center = {1, -2, 0.5};
  sphere.semi_axes = {1.5, 1.5, 1.5};
  sphere.exponents = {2, 2, 2};
  const ConstraintSurface s = nominal_surface(sphere);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-4, 4);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const double exact = (p - sphere.center).norm() - 1.5;
    EXPECT_NEAR(signed_distance(s, p), exact, 1e-9) << p.transpose();
  }
}

TEST(Obstacle, SignedDistanceOutsideAnEllipsoidMatchesBruteForce) {
  Superellipsoid e;
  e.center = {0, 0, 0};
  e.semi_axes = {2.0, 1.0, 0.5};
  e.exponents = {2, 2, 2};
  const ConstraintSurface s = nominal_surface(e);
  // brute force over a fine parametrization of the surface
  auto brute = [&](const Eigen::Vector3d& p) {
    double best = 1e9;
    for (int i = 0; i <= 400; ++i) {
      const double th = M_PI * i / 400;
      for (int j = 0; j <= 800; ++j) {
        const double ph = 2 * M_PI * j / 800;
        const Eigen::Vector3d q(2.0 * std::sin(th) * std::cos(ph), 1.0 * std::sin(th) * std::sin(ph),
                                0.5 * std::cos(th));
        best = std::min(best, (q - p).norm());
      }
    }
    return best;
  };
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(3, 1, 0.2), Eigen::Vector3d(-1, 2, 1), Eigen::Vector3d(0.5, -0.3, 1.5)}) {
    EXPECT_NEAR(signed_distance(s, p), brute(p), 2e-3) << p.transpose();
  }
}

TEST(Obstacle, DepthInsideABlockIsTheDistanceToTheNearestFace) {
  const Superellipsoid b = paper_block();
  const ConstraintSurface s = nominal_surface(b);
  // 0.3 m inside the y = 8 face at mid-height and mid-length: the x- and z-terms are ~0
  const Eigen::Vector3d p(2.0, 7.7, 5.0);
  EXPECT_NEAR(signed_distance(s, p), -0.3, 1e-6);
  // outside straight across the face
  EXPECT_NEAR(signed_distance(s, Eigen::Vector3d(2.0, 8.4, 5.0)), 0.4, 1e-6);
}

TEST(Obstacle, ConstraintIsDifferentiableWithDual2) {
  using D = autodiff::Dual2<3>;
  const ConstraintSurface s = constraint_surface(paper_block(), {0.1, SafetyMarginKind::kLevelSet});
  const Eigen::Vector3d p(3.1, 8.2, 0.0);
  const D h = obstacle_constraint(s, D::variable(p[0], 0), D::variable(p[1], 1), D::variable(p[2], 2));
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d a = p, b = p;
    const double step = 1e-6;
    a[i] += step;
    b[i] -= step;
    const double fd = (obstacle_constraint(s, a[0], a[1], a[2]) - obstacle_constraint(s, b[0], b[1], b[2])) / (2 * step);
    EXPECT_NEAR(h.g[i], fd, 1e-6 * std::max(1.0, std::abs(fd)));
  }
}

}  // namespace

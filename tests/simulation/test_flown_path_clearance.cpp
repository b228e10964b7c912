// The flown path's clearance (simulation/flown_path_clearance.hpp) against independent answers:
// a brute-force minimum over a dense set of points on each surface and a dense set of points on
// the path (the analytic path the samples come from), the exact depth inside a sphere, and an
// analytic excursion out of the position box between two samples.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "flatquad/simulation/flown_path_clearance.hpp"

namespace {

using namespace flatquad;
namespace si = state_index;

/// An analytic flight: position and velocity at t.
struct Path {
  Eigen::Vector3d (*position)(double);
  Eigen::Vector3d (*velocity)(double);
};

Eigen::Vector3d pass_position(double t) {
  return {-2.0 + 1.3 * t, 0.35 * std::sin(1.7 * t) + 0.1 * t, 1.0 + 0.4 * std::cos(0.9 * t)};
}
Eigen::Vector3d pass_velocity(double t) {
  return {1.3, 0.35 * 1.7 * std::cos(1.7 * t) + 0.1, -0.4 * 0.9 * std::sin(0.9 * t)};
}

/// Output samples of the flight at `rate` Hz on [0, duration].
std::vector<TrackingSample> samples_of(const Path& path, double duration, double rate) {
  std::vector<TrackingSample> out;
  const int n = static_cast<int>(std::round(duration * rate));
  for (int i = 0; i <= n; ++i) {
    TrackingSample s;
    s.t = i / rate;
    const Eigen::Vector3d p = path.position(s.t), v = path.velocity(s.t);
    s.state[si::kX] = p[0];
    s.state[si::kY] = p[1];
    s.state[si::kZ] = p[2];
    s.state[si::kVx] = v[0];
    s.state[si::kVy] = v[1];
    s.state[si::kVz] = v[2];
    out.push_back(s);
  }
  return out;
}

/// Points on sum |(q_i - c_i)/a_i|^e_i = level, as graphs over the three coordinate planes: for
/// each (q_a, q_b) on an n x n grid inside the semi-axes, the two q_c that close the sum. Where
/// the surface is steep over one plane it is flat over another, so the union covers it densely
/// whatever the exponents (a parametrization by angles leaves the flat faces of large exponents
/// nearly empty).
std::vector<Eigen::Vector3d> surface_points(const ConstraintSurface& s, int n) {
  std::vector<Eigen::Vector3d> pts;
  for (int c = 0; c < 3; ++c) {
    const int a = (c + 1) % 3, b = (c + 2) % 3;
    const double ra = s.semi_axes[a] * std::pow(s.level, 1.0 / s.exponents[a]);
    const double rb = s.semi_axes[b] * std::pow(s.level, 1.0 / s.exponents[b]);
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j <= n; ++j) {
        const double qa = -ra + 2.0 * ra * i / n, qb = -rb + 2.0 * rb * j / n;
        const double rest = s.level - std::pow(std::abs(qa) / s.semi_axes[a], s.exponents[a]) -
                            std::pow(std::abs(qb) / s.semi_axes[b], s.exponents[b]);
        if (rest < 0.0) continue;
        const double qc = s.semi_axes[c] * std::pow(rest, 1.0 / s.exponents[c]);
        for (const double sign : {-1.0, 1.0}) {
          Eigen::Vector3d q;
          q[a] = qa;
          q[b] = qb;
          q[c] = sign * qc;
          pts.push_back(s.center + q);
        }
      }
    }
  }
  return pts;
}

double brute_force(const Path& path, double duration, const ConstraintSurface& s) {
  const auto pts = surface_points(s, 100);
  double best = 1e300;
  for (int k = 0; k <= 300; ++k) {
    const Eigen::Vector3d p = path.position(duration * k / 300.0);
    for (const auto& q : pts) best = std::min(best, (p - q).squaredNorm());
  }
  return std::sqrt(best);
}

TEST(FlownPathClearance, DistancesAgreeWithBruteForceOverBothSurfaces) {
  const Path path{pass_position, pass_velocity};
  const double duration = 3.0;
  const auto samples = samples_of(path, duration, 100.0);
  std::vector<Superellipsoid> obstacles(3);
  obstacles[0].name = "ball";
  obstacles[0].center = {0.0, 1.0, 1.0};
  obstacles[0].semi_axes = {0.5, 0.5, 0.5};
  obstacles[1].name = "column";
  obstacles[1].center = {1.0, -0.9, 1.0};
  obstacles[1].semi_axes = {0.4, 0.4, 3.0};
  obstacles[1].exponents = {2.0, 2.0, 10.0};
  obstacles[2].center = {-1.0, -0.8, 1.2};  // unnamed: "obstacle 3"
  obstacles[2].semi_axes = {0.3, 0.25, 0.4};
  obstacles[2].exponents = {4.0, 4.0, 4.0};
  const SafetyMargin margin{0.1, SafetyMarginKind::kLevelSet};
  const Eigen::Vector3d inf = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  const FlownPathClearance c = flown_path_clearance(samples, obstacles, margin, -inf, inf);
  ASSERT_EQ(c.obstacles.size(), 3u);
  EXPECT_EQ(c.obstacles[2].name, "obstacle 3");
  double closest = 1e300;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    SCOPED_TRACE(c.obstacles[i].name);
    for (const bool with_margin : {false, true}) {
      const ConstraintSurface s =
          with_margin ? constraint_surface(obstacles[i], margin) : nominal_surface(obstacles[i]);
      const ClosestApproach& a = with_margin ? c.obstacles[i].margin : c.obstacles[i].nominal;
      const double brute = brute_force(path, duration, s);
      ASSERT_GT(brute, 0.01);  // outside: the exact distance must not exceed any sampled one
      EXPECT_LE(a.distance, brute + 1e-9);
      EXPECT_NEAR(a.distance, brute, 3e-3);  // the brute force's own resolution
      // the reported time is where the path is that close
      EXPECT_NEAR(signed_distance(s, path.position(a.t)), a.distance, 1e-7);
      if (!with_margin) closest = std::min(closest, brute);
    }
  }
  EXPECT_NEAR(c.nominal.distance, closest, 3e-3);
  EXPECT_FALSE(c.collided);
  EXPECT_EQ(c.box_violation, 0.0);
  EXPECT_EQ(c.box_violation_axis, -1);
}

TEST(FlownPathClearance, EnteringASphereIsACollisionWithItsExactDepth) {
  const Path path{pass_position, pass_velocity};
  std::vector<Superellipsoid> obstacles(1);
  obstacles[0].name = "ball";
  obstacles[0].center = pass_position(1.234) + Eigen::Vector3d(0.0, 0.05, 0.0);
  obstacles[0].semi_axes = {0.3, 0.3, 0.3};
  const Eigen::Vector3d inf = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  const FlownPathClearance c =
      flown_path_clearance(samples_of(path, 3.0, 100.0), obstacles, SafetyMargin{}, -inf, inf);
  EXPECT_TRUE(c.collided);
  // inside a sphere the depth is the radius minus the distance to the centre
  double nearest = 1e300;
  for (int k = 0; k <= 300000; ++k) {
    nearest = std::min(nearest, (pass_position(3.0 * k / 300000.0) - obstacles[0].center).norm());
  }
  EXPECT_NEAR(c.nominal.distance, nearest - 0.3, 1e-6);
  EXPECT_EQ(c.nominal_obstacle, "ball");
}

TEST(FlownPathClearance, BoxExcursionBetweenSamplesIsFound) {
  // z = 1 + 0.4 cos(0.9 t) peaks at 1.4 at t = 0 and dips to 0.6 at t = pi / 0.9 = 3.49 s;
  // a box z <= 1.3 is left by 0.1 at t = 0, z >= 0.62 by 0.02 at the dip, between samples.
  const Path path{pass_position, pass_velocity};
  const auto samples = samples_of(path, 4.0, 3.0);  // 3 Hz: the dip falls between samples
  const Eigen::Vector3d lo(-10.0, -10.0, 0.62), hi(10.0, 10.0, 1.3);
  const FlownPathClearance c = flown_path_clearance(samples, {}, SafetyMargin{}, lo, hi);
  EXPECT_EQ(c.box_violation_axis, 2);
  EXPECT_NEAR(c.box_violation, 0.1, 1e-12);
  EXPECT_NEAR(c.box_violation_t, 0.0, 1e-12);
  const FlownPathClearance d =
      flown_path_clearance(samples, {}, SafetyMargin{}, lo, Eigen::Vector3d(10, 10, 10));
  // cubic Hermite between 3.33 s and 3.67 s: close to the true dip, not exact
  EXPECT_NEAR(d.box_violation, 0.02, 2e-4);
  EXPECT_NEAR(d.box_violation_t, 3.14159265358979 / 0.9, 2e-2);
  EXPECT_TRUE(std::isnan(flown_path_clearance({}, {}, SafetyMargin{}, lo, hi).nominal.t));
}

}  // namespace

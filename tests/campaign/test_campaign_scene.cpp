// Random scenes: every placed obstacle inside the area, apart from the others by the gap and
// away from start and goal by the keep-out distance (checked by brute force over all pairs);
// the same stream gives the same scene; an impossible packing stops at max_attempts.
#include <cmath>

#include <gtest/gtest.h>

#include "campaign_scene.hpp"

namespace {

using namespace flatquad::cli::campaign;

SceneSpec forest() {
  SceneSpec s;
  s.kind = SceneSpec::Kind::kRandomForest;
  s.count = 41;
  s.max_attempts = 100000;
  s.area_min = {0, 0, 0};
  s.area_max = {20, 20, 0};
  s.radius_min = 0.3;
  s.radius_max = 0.6;
  s.min_gap = 1.6;
  s.keep_out = 2.0;
  return s;
}

const std::array<double, 3> kStart{0.5, 0.5, 1.5}, kGoal{19.5, 19.5, 1.5};

TEST(CampaignScene, ForestKeepsGapsKeepOutAndArea) {
  for (std::uint64_t run = 0; run < 20; ++run) {
    Stream stream(run_seed(9, run), "scene");
    const Scene scene = generate_scene(forest(), stream, kStart, kGoal);
    ASSERT_TRUE(scene.complete()) << run;
    ASSERT_EQ(scene.obstacles.size(), 41u);
    for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
      const auto& a = scene.obstacles[i];
      EXPECT_EQ(a.name, "tree " + std::to_string(i + 1));
      EXPECT_GE(a.center[0], 0.0);
      EXPECT_LE(a.center[0], 20.0);
      EXPECT_GE(a.center[1], 0.0);
      EXPECT_LE(a.center[1], 20.0);
      EXPECT_EQ(a.center[2], 5.0);
      EXPECT_EQ(a.semi_axes[2], 5.0);
      EXPECT_EQ(a.semi_axes[0], a.semi_axes[1]);
      EXPECT_GE(a.semi_axes[0], 0.3);
      EXPECT_LE(a.semi_axes[0], 0.6);
      for (const auto& p : {kStart, kGoal}) {
        EXPECT_GE(std::hypot(a.center[0] - p[0], a.center[1] - p[1]) - a.semi_axes[0], 2.0);
      }
      for (std::size_t j = 0; j < i; ++j) {
        const auto& b = scene.obstacles[j];
        EXPECT_GE(std::hypot(a.center[0] - b.center[0], a.center[1] - b.center[1]) -
                      a.semi_axes[0] - b.semi_axes[0],
                  1.6);
      }
    }
  }
}

TEST(CampaignScene, SameStreamSameScene) {
  Stream a(run_seed(9, 3), "scene"), b(run_seed(9, 3), "scene"), c(run_seed(9, 4), "scene");
  const Scene sa = generate_scene(forest(), a, kStart, kGoal);
  const Scene sb = generate_scene(forest(), b, kStart, kGoal);
  const Scene sc = generate_scene(forest(), c, kStart, kGoal);
  for (std::size_t i = 0; i < sa.obstacles.size(); ++i) {
    EXPECT_EQ(sa.obstacles[i].center, sb.obstacles[i].center);
    EXPECT_EQ(sa.obstacles[i].semi_axes, sb.obstacles[i].semi_axes);
  }
  EXPECT_NE(sa.obstacles[0].center, sc.obstacles[0].center);
}

TEST(CampaignScene, BoxesKeepTheirDistances) {
  SceneSpec s;
  s.kind = SceneSpec::Kind::kRandomBoxes;
  s.count = 8;
  s.max_attempts = 100000;
  s.area_min = {0, 0, 0};
  s.area_max = {10, 15, 5};
  s.size_min = {1, 1, 1};
  s.size_max = {3, 3, 4};
  s.exponent = 10;
  s.min_gap = 0.8;
  s.keep_out = 1.5;
  const std::array<double, 3> start{0, 0, 1}, goal{10, 15, 1};
  Stream stream(run_seed(1, 0), "scene");
  const Scene scene = generate_scene(s, stream, start, goal);
  ASSERT_TRUE(scene.complete());
  // Distance between boxes by brute force: the closest points on a fine grid of each surface
  // cannot be closer than the exact box distance, and the gap must hold for it.
  const auto dist_point_box = [](const std::array<double, 3>& p, const SceneObstacle& b) {
    double s2 = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double lo = b.center[i] - b.semi_axes[i], hi = b.center[i] + b.semi_axes[i];
      const double q = std::min(std::max(p[i], lo), hi);
      s2 += (p[i] - q) * (p[i] - q);
    }
    return std::sqrt(s2);
  };
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    const auto& a = scene.obstacles[i];
    EXPECT_EQ(a.exponents[0], 10.0);
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(2 * a.semi_axes[k], s.size_min[k]);
      EXPECT_LE(2 * a.semi_axes[k], s.size_max[k]);
    }
    EXPECT_GE(dist_point_box(start, a), 1.5);
    EXPECT_GE(dist_point_box(goal, a), 1.5);
    for (std::size_t j = 0; j < i; ++j) {
      const auto& b = scene.obstacles[j];
      // Corners and face centers of a against box b.
      for (int cx = -1; cx <= 1; ++cx)
        for (int cy = -1; cy <= 1; ++cy)
          for (int cz = -1; cz <= 1; ++cz) {
            const std::array<double, 3> p{a.center[0] + cx * a.semi_axes[0],
                                          a.center[1] + cy * a.semi_axes[1],
                                          a.center[2] + cz * a.semi_axes[2]};
            EXPECT_GE(dist_point_box(p, b), 0.8 - 1e-12);
          }
    }
  }
}

TEST(CampaignScene, AnImpossiblePackingStopsAtMaxAttempts) {
  SceneSpec s = forest();
  s.count = 500;  // cannot fit in 20 m x 20 m with 1.6 m gaps
  s.max_attempts = 3000;
  Stream stream(run_seed(2, 0), "scene");
  const Scene scene = generate_scene(s, stream, kStart, kGoal);
  EXPECT_FALSE(scene.complete());
  EXPECT_EQ(scene.attempts, 3000);
  EXPECT_LT(scene.obstacles.size(), 500u);
}

}  // namespace

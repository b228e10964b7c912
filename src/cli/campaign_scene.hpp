// Random obstacle scenes of a planning campaign (docs/campaign.md, "scene"): a forest of
// vertical cylinders or a set of boxes, placed by dart throwing with gaps between obstacles and
// a keep-out distance around the start and the goal.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "campaign_random.hpp"

namespace flatquad::cli::campaign {

struct SceneSpec {
  enum class Kind { kRandomForest, kRandomBoxes };
  Kind kind = Kind::kRandomForest;
  int count = 0;               ///< obstacles wanted
  long long max_attempts = 0;  ///< darts thrown at most
  /// Where centers go: x, y (forest) or x, y, z (boxes) uniform in [area_min, area_max] [m].
  std::array<double, 3> area_min{0, 0, 0};
  std::array<double, 3> area_max{0, 0, 0};
  double min_gap = 0.0;  ///< between obstacle surfaces (forest: in x-y; boxes: boxes' distance) [m]
  double keep_out = 0.0;  ///< from the start and the goal position to any obstacle [m]
  // Forest: trunk radius uniform in [radius_min, radius_max], trunks from z = 0 to `height`.
  double radius_min = 0.0;
  double radius_max = 0.0;
  double height = 10.0;
  std::array<double, 3> exponents{2, 2, 10};
  // Boxes: edge lengths uniform per axis in [size_min, size_max]; all three exponents `exponent`.
  std::array<double, 3> size_min{0, 0, 0};
  std::array<double, 3> size_max{0, 0, 0};
  double exponent = 10.0;
};

/// One generated obstacle, as plan.obstacles takes it (superellipsoid center, semi-axes,
/// exponents).
struct SceneObstacle {
  std::string name;
  std::array<double, 3> center{};
  std::array<double, 3> semi_axes{};
  std::array<double, 3> exponents{};
};

struct Scene {
  std::vector<SceneObstacle> obstacles;
  long long attempts = 0;  ///< darts thrown
  bool complete() const { return obstacles.size() >= wanted; }
  std::size_t wanted = 0;
};

/// Throws darts from `stream` until `spec.count` obstacles are placed or `spec.max_attempts`
/// darts are used. Each dart takes 3 uniform01() (forest: x, y, radius) or 6 (boxes: center x,
/// y, z, then edge lengths x, y, z), in that order.
Scene generate_scene(const SceneSpec& spec, Stream& stream, const std::array<double, 3>& start,
                     const std::array<double, 3>& goal);

}  // namespace flatquad::cli::campaign

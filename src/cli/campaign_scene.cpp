// Random scenes; see campaign_scene.hpp.
#include "campaign_scene.hpp"

#include <algorithm>
#include <cmath>

namespace flatquad::cli::campaign {

namespace {

double lerp(double lo, double hi, double u) { return lo + (hi - lo) * u; }

// Euclidean distance between two axis-aligned boxes given by centers and half-extents (0 when
// they overlap).
double box_distance(const SceneObstacle& a, const SceneObstacle& b) {
  double s = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double gap = std::abs(a.center[i] - b.center[i]) - a.semi_axes[i] - b.semi_axes[i];
    if (gap > 0.0) s += gap * gap;
  }
  return std::sqrt(s);
}

double point_box_distance(const std::array<double, 3>& p, const SceneObstacle& b) {
  double s = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double gap = std::abs(p[i] - b.center[i]) - b.semi_axes[i];
    if (gap > 0.0) s += gap * gap;
  }
  return std::sqrt(s);
}

double xy_distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}

}  // namespace

Scene generate_scene(const SceneSpec& spec, Stream& stream, const std::array<double, 3>& start,
                     const std::array<double, 3>& goal) {
  Scene scene;
  scene.wanted = static_cast<std::size_t>(std::max(spec.count, 0));
  const bool forest = spec.kind == SceneSpec::Kind::kRandomForest;
  while (scene.obstacles.size() < scene.wanted && scene.attempts < spec.max_attempts) {
    ++scene.attempts;
    SceneObstacle o;
    if (forest) {
      const double x = lerp(spec.area_min[0], spec.area_max[0], stream.uniform01());
      const double y = lerp(spec.area_min[1], spec.area_max[1], stream.uniform01());
      const double r = lerp(spec.radius_min, spec.radius_max, stream.uniform01());
      o.center = {x, y, 0.5 * spec.height};
      o.semi_axes = {r, r, 0.5 * spec.height};
      o.exponents = spec.exponents;
      bool ok = xy_distance(o.center, start) - r >= spec.keep_out &&
                xy_distance(o.center, goal) - r >= spec.keep_out;
      for (const auto& p : scene.obstacles) {
        if (!ok) break;
        ok = xy_distance(o.center, p.center) - r - p.semi_axes[0] >= spec.min_gap;
      }
      if (!ok) continue;
      o.name = "tree " + std::to_string(scene.obstacles.size() + 1);
    } else {
      for (int i = 0; i < 3; ++i) {
        o.center[i] = lerp(spec.area_min[i], spec.area_max[i], stream.uniform01());
      }
      for (int i = 0; i < 3; ++i) {
        o.semi_axes[i] = 0.5 * lerp(spec.size_min[i], spec.size_max[i], stream.uniform01());
      }
      o.exponents = {spec.exponent, spec.exponent, spec.exponent};
      bool ok = point_box_distance(start, o) >= spec.keep_out &&
                point_box_distance(goal, o) >= spec.keep_out;
      for (const auto& p : scene.obstacles) {
        if (!ok) break;
        ok = box_distance(o, p) >= spec.min_gap;
      }
      if (!ok) continue;
      o.name = "box " + std::to_string(scene.obstacles.size() + 1);
    }
    scene.obstacles.push_back(o);
  }
  return scene;
}

}  // namespace flatquad::cli::campaign

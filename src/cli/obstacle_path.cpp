#include "obstacle_path.hpp"

#include <memory>
#include <mutex>
#include <utility>

#include "flatquad/simulation/disturbance_expression.hpp"

namespace flatquad::cli {

namespace {

struct ExpressionPath {
  ExpressionPath(const std::array<std::string, 3>& expressions, const std::string& key)
      : axes{DisturbanceExpression(expressions[0], key + ".x"),
             DisturbanceExpression(expressions[1], key + ".y"),
             DisturbanceExpression(expressions[2], key + ".z")} {}
  std::array<DisturbanceExpression, 3> axes;
  std::mutex mutex;
};

}  // namespace

ObstaclePath expression_obstacle_path(const std::array<std::string, 3>& expressions,
                                      const std::string& key) {
  auto path = std::make_shared<ExpressionPath>(expressions, key);
  return [path](double t) {
    constexpr double h = 1e-3;
    std::lock_guard<std::mutex> lock(path->mutex);
    ObstaclePathSample s;
    for (int a = 0; a < 3; ++a) {
      const DisturbanceExpression& f = path->axes[static_cast<std::size_t>(a)];
      const double f0 = f(t), fp1 = f(t + h), fm1 = f(t - h), fp2 = f(t + 2 * h),
                   fm2 = f(t - 2 * h);
      s.displacement[a] = f0;
      s.velocity[a] = (-fp2 + 8.0 * fp1 - 8.0 * fm1 + fm2) / (12.0 * h);
      s.acceleration[a] = (-fp2 + 16.0 * fp1 - 30.0 * f0 + 16.0 * fm1 - fm2) / (12.0 * h * h);
    }
    return s;
  };
}

}  // namespace flatquad::cli

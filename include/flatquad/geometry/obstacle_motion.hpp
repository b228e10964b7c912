// How an obstacle's centre moves: standing still (the default), at constant velocity, or along a
// path given as a function of time with its first two derivatives.
//
//   constant velocity:  c(t) = center + v (t - reference_time)
//   path:               c(t) = center + d(t), d(t) from ObstaclePath (metres, seconds)
//
// The planner imposes the obstacle at each constraint site's time t = t0 + (tau + 1) T / 2
// with c(t); with a free horizon T, c depends on T through t and the NLP differentiates it with
// dc/dT = c'(t) (tau + 1) / 2 and d2c/dT2 = c''(t) ((tau + 1) / 2)^2, so the path's velocity
// and acceleration must be its derivatives (exact for a constant velocity; for a path, as exact
// as the ObstaclePath that supplies them). The dense check and the clearance report evaluate the
// obstacle at each dense time.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include <Eigen/Core>

namespace flatquad {

/// The displacement d(t) of a path motion and its first two time derivatives.
struct ObstaclePathSample {
  Eigen::Vector3d displacement = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      ///< [m/s]
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  ///< [m/s^2]
};

/// d(t) with its derivatives; must be deterministic, finite and callable from const code.
using ObstaclePath = std::function<ObstaclePathSample(double t)>;

enum class ObstacleMotionKind {
  kStatic,            ///< c(t) = center
  kConstantVelocity,  ///< c(t) = center + velocity (t - reference_time)
  kPath,              ///< c(t) = center + path(t).displacement
};

struct ObstacleMotion {
  ObstacleMotionKind kind = ObstacleMotionKind::kStatic;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< kConstantVelocity [m/s]
  double reference_time = 0.0;  ///< kConstantVelocity: when the centre is at `center` [s]
  std::shared_ptr<const ObstaclePath> path;  ///< kPath
  std::string description;                   ///< for reports, e.g. the path's expressions

  bool moving() const { return kind != ObstacleMotionKind::kStatic; }

  static ObstacleMotion constant_velocity(const Eigen::Vector3d& v, double reference_time) {
    ObstacleMotion m;
    m.kind = ObstacleMotionKind::kConstantVelocity;
    m.velocity = v;
    m.reference_time = reference_time;
    return m;
  }
  static ObstacleMotion along(ObstaclePath path, std::string description = "") {
    ObstacleMotion m;
    m.kind = ObstacleMotionKind::kPath;
    m.path = std::make_shared<const ObstaclePath>(std::move(path));
    m.description = std::move(description);
    return m;
  }

  /// The centre's offset from `center` at t, its velocity and its acceleration.
  ObstaclePathSample offset_at(double t) const {
    ObstaclePathSample s;
    switch (kind) {
      case ObstacleMotionKind::kStatic:
        break;
      case ObstacleMotionKind::kConstantVelocity:
        s.displacement = velocity * (t - reference_time);
        s.velocity = velocity;
        break;
      case ObstacleMotionKind::kPath:
        if (path && *path) s = (*path)(t);
        break;
    }
    return s;
  }
};

}  // namespace flatquad

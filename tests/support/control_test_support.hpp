// References and helpers shared by the control and simulation tests.
#pragma once

#include <array>
#include <cmath>

#include <Eigen/Core>

#include "flat_test_trajectories.hpp"
#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/simulation/plant_options.hpp"
#include "flatquad/spline/knot_vector.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"

namespace flatquad::testing {

/// Adapts a PolynomialTrajectory (exact derivatives of any order) to the tracker's reference
/// interface on [0, duration].
struct PolynomialReference {
  PolynomialTrajectory polynomial;
  double duration = 5.0;

  double t0() const { return 0.0; }
  double tf() const { return duration; }
  template <int K>
  FlatJetN<K> jet(double t) const {
    return polynomial.jet<K>(t);
  }
};

/// Hover at (1, 2, 3) m on [0, duration].
struct HoverReference {
  double duration = 6.0;
  double t0() const { return 0.0; }
  double tf() const { return duration; }
  template <int K>
  FlatJetN<K> jet(double) const {
    FlatJetN<K> J = FlatJetN<K>::Zero();
    J(0, 0) = 1.0;
    J(1, 0) = 2.0;
    J(2, 0) = 3.0;
    return J;
  }
};

/// A random smooth polynomial reference (moderate accelerations, see PolynomialTrajectory).
inline PolynomialReference random_reference(unsigned seed, double duration = 5.0,
                                            double scale = 1.0) {
  return PolynomialReference{PolynomialTrajectory::random(seed, duration, scale), duration};
}

/// A rest-to-rest FlatTrajectory of the paper's Simulation 1 shape: one interval of order 12
/// (degree 11, 12 control points, as in Sec. 7.1) from `start` to `goal` over [0, tf]. The first
/// and last five control points coincide, so derivatives 1..4 vanish at both ends; the two
/// middle ones are on the straight line, so the path is a straight segment with a smooth timing.
inline FlatTrajectory rest_to_rest_trajectory(const Eigen::Vector3d& start,
                                              const Eigen::Vector3d& goal, double tf) {
  const KnotVector knots = KnotVector::clamped_uniform(1, 12, 11);
  std::array<Eigen::VectorXd, 3> cp;
  for (int a = 0; a < 3; ++a) {
    cp[static_cast<std::size_t>(a)].resize(12);
    for (int i = 0; i < 12; ++i) {
      const double s = i < 5 ? 0.0 : (i > 6 ? 1.0 : (i == 5 ? 5.0 / 11.0 : 6.0 / 11.0));
      cp[static_cast<std::size_t>(a)][i] = start[a] + s * (goal[a] - start[a]);
    }
  }
  return FlatTrajectory(knots, cp, 0.0, tf);
}

/// A curved FlatTrajectory (order 12, one interval) through arbitrary control points: x, y, z
/// wander smoothly; start and end at rest.
inline FlatTrajectory curved_trajectory(double tf) {
  const KnotVector knots = KnotVector::clamped_uniform(1, 12, 11);
  std::array<Eigen::VectorXd, 3> cp;
  const double xs[12] = {0, 0, 0, 0, 0, 2, 4, 5, 5, 5, 5, 5};
  const double ys[12] = {0, 0, 0, 0, 0, 8, 3, 11, 11, 11, 11, 11};
  const double zs[12] = {1, 1, 1, 1, 1, 3, 0, 1, 1, 1, 1, 1};
  for (int a = 0; a < 3; ++a) cp[static_cast<std::size_t>(a)].resize(12);
  for (int i = 0; i < 12; ++i) {
    cp[0][i] = xs[i];
    cp[1][i] = ys[i];
    cp[2][i] = zs[i];
  }
  return FlatTrajectory(knots, cp, 0.0, tf);
}

/// The plant of the paper's Simulation 1 (Sec. 7.1): the arm 40 % longer than the controllers
/// know, d_x = d_y = d_z = cos(2 t) + 1 N, no torque disturbance.
inline PlantOptions simulation_one_plant() {
  PlantOptions plant;
  plant.arm_length_error = 0.4;
  plant.disturbance = [](double t) {
    Disturbance d = Disturbance::Zero();
    d[0] = d[1] = d[2] = std::cos(2.0 * t) + 1.0;
    return d;
  };
  return plant;
}

}  // namespace flatquad::testing

// FlatTrajectory: the planner's output, three B-spline flat outputs x(t), y(t), z(t) on [t0, tf].
//
// It is exactly what the planner optimized (same knots, same control points), so a plan reloaded
// from its control points reproduces the optimized trajectory to the last bit. Controllers ask it
// for reference jets (derivatives up to order 6) at every step; evaluation does not allocate.
#pragma once

#include <algorithm>
#include <array>
#include <utility>

#include <Eigen/Core>

#include "flatquad/core/error.hpp"
#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/spline/bspline.hpp"

namespace flatquad {

class FlatTrajectory {
 public:
  FlatTrajectory() = default;

  /// Control points per axis (x, y, z), each of knots.num_control_points() entries.
  FlatTrajectory(const KnotVector& knots, const std::array<Eigen::VectorXd, 3>& control_points,
                 double t0, double tf)
      : axes_{BSpline(knots, control_points[0], t0, tf), BSpline(knots, control_points[1], t0, tf),
              BSpline(knots, control_points[2], t0, tf)} {}

  double t0() const { return axes_[0].t0(); }
  double tf() const { return axes_[0].tf(); }
  double duration() const { return axes_[0].duration(); }
  const KnotVector& knots() const { return axes_[0].knots(); }
  const BSpline& axis(int a) const { return axes_[static_cast<std::size_t>(a)]; }
  const Eigen::VectorXd& control_points(int a) const { return axis(a).control_points(); }

  /// Jet at t: column k = d^k/dt^k (x, y, z). Outside [t0, tf] the trajectory is held at its end
  /// value with zero derivatives (hover), which is continuous for rest-to-rest plans.
  template <int MaxDerivative = 4>
  FlatJetN<MaxDerivative> jet(double t) const {
    FlatJetN<MaxDerivative> J;
    jet(t, MaxDerivative, J.data(), 3);
    return J;
  }

  /// Dynamic version: out is column-major with leading dimension `ld` (>= 3), column k holds the
  /// k-th derivative.
  void jet(double t, int max_derivative, double* out, int ld) const {
    std::array<double, kMaxSplineOrder> d{};
    const bool outside = t < t0() || t > tf();
    const double tc = std::clamp(t, t0(), tf());
    const int computed = std::min(max_derivative, kMaxSplineOrder - 1);
    for (int a = 0; a < 3; ++a) {
      axes_[static_cast<std::size_t>(a)].evaluate(tc, computed, d.data());
      for (int k = 0; k <= max_derivative; ++k) {
        out[k * ld + a] = (k > computed || (outside && k > 0)) ? 0.0 : d[static_cast<std::size_t>(k)];
      }
    }
  }

 private:
  std::array<BSpline, 3> axes_;
};

}  // namespace flatquad

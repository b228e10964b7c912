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
  /// k-th derivative. The three axes share knots and time scaling, so the basis functions and
  /// their derivatives are evaluated once for all of them; each axis then sums exactly as
  /// BSpline::evaluate does, so the result equals axis(a).evaluate bit for bit.
  void jet(double t, int max_derivative, double* out, int ld) const noexcept {
    const BSpline& x = axes_[0];
    const int r = x.knots().order();
    const bool outside = t < x.t0() || t > x.tf();
    const double tc = std::clamp(t, x.t0(), x.tf());
    const int computed = std::min(max_derivative, r - 1);
    std::array<double, kMaxSplineOrder * kMaxSplineOrder> basis;  // rows 0..computed written
    const int first = basis_derivatives(x.knots(), x.to_tau(tc), computed, basis.data());
    const double c = x.time_scale();
    for (int a = 0; a < 3; ++a) {
      const double* cp = axes_[static_cast<std::size_t>(a)].control_points().data() + first;
      double scale = 1.0;
      for (int k = 0; k <= max_derivative; ++k) {
        double value = 0.0;
        if (k <= computed && (k == 0 || !outside)) {
          double sum = 0.0;
          for (int j = 0; j < r; ++j) sum += basis[static_cast<std::size_t>(k * r + j)] * cp[j];
          value = scale * sum;
        }
        out[k * ld + a] = value;
        scale *= c;
      }
    }
  }

 private:
  std::array<BSpline, 3> axes_;
};

}  // namespace flatquad

// PiecewisePolynomialJet: a FlatTrajectory as polynomial pieces, one per knot interval, for fast
// dense evaluation (the planner's verification grid evaluates it at thousands of points).
//
// Each piece holds the Taylor coefficients of the three flat outputs at its knot interval's
// midpoint; jets are evaluated by Horner's rule with derivatives. Exact up to rounding: the
// tests compare it with the B-spline's own evaluation.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/spline/bspline.hpp"
#include "flatquad/spline/knot_vector.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"

namespace flatquad {

/// The flat trajectory as polynomial pieces, one per knot interval, for fast dense evaluation.
class PiecewisePolynomialJet {
 public:
  explicit PiecewisePolynomialJet(const FlatTrajectory& trajectory)
      : t0_(trajectory.t0()), duration_(trajectory.duration()) {
    const KnotVector& kv = trajectory.knots();
    degree_ = kv.order() - 1;
    breaks_ = kv.breakpoints();
    const int r = kv.order();
    std::array<double, kMaxSplineOrder * kMaxSplineOrder> b{};
    std::vector<double> factorial(static_cast<std::size_t>(r), 1.0);
    for (int k = 1; k < r; ++k)
      factorial[static_cast<std::size_t>(k)] = factorial[static_cast<std::size_t>(k - 1)] * k;
    for (std::size_t i = 0; i + 1 < breaks_.size(); ++i) {
      const double m = 0.5 * (breaks_[i] + breaks_[i + 1]);
      const double h = 0.5 * (breaks_[i + 1] - breaks_[i]);
      const int first = basis_derivatives(kv, m, r - 1, b.data());
      Piece piece;
      piece.mid = m;
      piece.half = h;
      for (int a = 0; a < 3; ++a) {
        const Eigen::VectorXd& alpha = trajectory.control_points(a);
        double hk = 1.0;
        for (int k = 0; k < r; ++k) {
          double d = 0.0;
          for (int j = 0; j < r; ++j)
            d += b[static_cast<std::size_t>(k * r + j)] * alpha[first + j];
          piece.c[static_cast<std::size_t>(a)][static_cast<std::size_t>(k)] =
              d * hk / factorial[static_cast<std::size_t>(k)];
          hk *= h;
        }
      }
      pieces_.push_back(piece);
    }
  }

  double t0() const { return t0_; }
  double tf() const { return t0_ + duration_; }

  /// Normalized time of t.
  double to_tau(double t) const { return 2.0 * (t - t0_) / duration_ - 1.0; }
  double to_time(double tau) const { return t0_ + 0.5 * (tau + 1.0) * duration_; }

  /// Jet at normalized time tau (clamped to [-1, 1]), column k = d^k/dt^k for k = 0..max_order
  /// (at most 4; higher columns are zero).
  FlatJet jet_at_tau(double tau, int max_order = 4) const {
    max_order = std::clamp(max_order, 0, 4);
    return jet_at_tau(tau, {max_order, max_order, max_order});
  }

  /// The same with a highest order per axis (x, y, z): entries up to an axis's order are bit for
  /// bit those of jet_at_tau(tau, k) for any k >= it; higher ones are zero.
  FlatJet jet_at_tau(double tau, const std::array<int, 3>& axis_order) const {
    tau = std::clamp(tau, -1.0, 1.0);
    std::size_t i = static_cast<std::size_t>(std::upper_bound(breaks_.begin(), breaks_.end(), tau) -
                                             breaks_.begin());
    i = std::clamp<std::size_t>(i == 0 ? 0 : i - 1, 0, pieces_.size() - 1);
    const Piece& p = pieces_[i];
    const double u = (tau - p.mid) / p.half;
    const double scale = (2.0 / duration_) / p.half;  // d/dt = scale d/du
    FlatJet J = FlatJet::Zero();
    for (int a = 0; a < 3; ++a) {
      const int max_order = std::clamp(axis_order[static_cast<std::size_t>(a)], 0, 4);
      // Horner with derivatives: d[k] = k-th derivative / k!
      std::array<double, 5> d{};
      const auto& c = p.c[static_cast<std::size_t>(a)];
      for (int k = degree_; k >= 0; --k) {
        for (int j = max_order; j >= 1; --j) {
          d[static_cast<std::size_t>(j)] =
              d[static_cast<std::size_t>(j)] * u + d[static_cast<std::size_t>(j - 1)];
        }
        d[0] = d[0] * u + c[static_cast<std::size_t>(k)];
      }
      double f = 1.0, sc = 1.0;
      for (int k = 0; k <= max_order; ++k) {
        J(a, k) = d[static_cast<std::size_t>(k)] * f * sc;
        f *= (k + 1);
        sc *= scale;
      }
    }
    return J;
  }

 private:
  struct Piece {
    double mid = 0.0, half = 1.0;
    std::array<std::array<double, kMaxSplineOrder>, 3> c{};
  };
  double t0_ = 0.0, duration_ = 1.0;
  int degree_ = 0;
  std::vector<double> breaks_;
  std::vector<Piece> pieces_;
};

}  // namespace flatquad

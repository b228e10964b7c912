// Clamped B-spline knot vectors built from (N intervals, order r, smoothness s), paper Sec. 4.2.
//
// The spline lives on the normalized time tau in [-1, 1] (paper eq. (34)). The N intervals are
// uniform; every interior breakpoint carries a knot of multiplicity r - s, so the spline is
// C^(s-1) there, and both ends are clamped (multiplicity r). This gives
//
//   Nc = N (r - s) + s            control points (paper, below eq. (33)),
//
// since a clamped knot vector with Nc + r knots has 2 r end knots and (N - 1)(r - s) interior ones.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "flatquad/core/error.hpp"

namespace flatquad {

/// Largest spline order (degree + 1) supported by the runtime-order code paths; stack buffers are
/// sized by it, so evaluation never allocates.
inline constexpr int kMaxSplineOrder = 16;

class KnotVector {
 public:
  /// Number of control points of a spline with `intervals` N, `order` r and `smoothness` s.
  static constexpr int control_point_count(int intervals, int order, int smoothness) {
    return intervals * (order - smoothness) + smoothness;
  }

  /// Clamped knot vector on [-1, 1] with `intervals` uniform pieces, order r (degree r - 1) and
  /// C^(s-1) continuity at interior breakpoints. Requires N >= 1, 2 <= r <= kMaxSplineOrder and
  /// 0 <= s < r.
  static KnotVector clamped_uniform(int intervals, int order, int smoothness) {
    require(intervals >= 1,
            "spline intervals: expected an integer >= 1, got " + std::to_string(intervals));
    require(order >= 2 && order <= kMaxSplineOrder, "spline order: expected an integer in [2, " +
                                                        std::to_string(kMaxSplineOrder) +
                                                        "], got " + std::to_string(order));
    require(smoothness >= 0 && smoothness < order,
            "spline smoothness: expected an integer in [0, order - 1] = [0, " +
                std::to_string(order - 1) + "], got " + std::to_string(smoothness));
    KnotVector kv;
    kv.intervals_ = intervals;
    kv.order_ = order;
    kv.smoothness_ = smoothness;
    kv.breakpoints_.resize(static_cast<std::size_t>(intervals) + 1);
    for (int i = 0; i <= intervals; ++i) {
      kv.breakpoints_[static_cast<std::size_t>(i)] =
          (i == intervals) ? 1.0 : -1.0 + 2.0 * static_cast<double>(i) / intervals;
    }
    kv.knots_.assign(static_cast<std::size_t>(order), -1.0);
    for (int i = 1; i < intervals; ++i) {
      for (int m = 0; m < order - smoothness; ++m) {
        kv.knots_.push_back(kv.breakpoints_[static_cast<std::size_t>(i)]);
      }
    }
    kv.knots_.insert(kv.knots_.end(), static_cast<std::size_t>(order), 1.0);
    return kv;
  }

  int intervals() const { return intervals_; }
  int order() const { return order_; }
  int degree() const { return order_ - 1; }
  int smoothness() const { return smoothness_; }
  int num_control_points() const { return static_cast<int>(knots_.size()) - order_; }
  const std::vector<double>& knots() const { return knots_; }
  const std::vector<double>& breakpoints() const { return breakpoints_; }
  double knot(int i) const { return knots_[static_cast<std::size_t>(i)]; }

  /// Knot span index mu with knots[mu] <= tau < knots[mu + 1], restricted to the non-empty spans
  /// of [-1, 1]; tau = 1 belongs to the last span and values outside are clamped to the ends.
  int find_span(double tau) const {
    const int p = degree();
    const int n = num_control_points() - 1;  // last control point index
    if (!(tau > knots_[static_cast<std::size_t>(p)])) return p;
    if (tau >= knots_[static_cast<std::size_t>(n + 1)]) return n;
    // upper_bound gives the first knot > tau; the span starts one before it.
    const auto it = std::upper_bound(knots_.begin() + p, knots_.begin() + n + 2, tau);
    return static_cast<int>(it - knots_.begin()) - 1;
  }

 private:
  int intervals_ = 0;
  int order_ = 0;
  int smoothness_ = 0;
  std::vector<double> knots_;
  std::vector<double> breakpoints_;
};

}  // namespace flatquad

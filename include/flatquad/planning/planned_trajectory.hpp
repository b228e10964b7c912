// PlannedTrajectory: the trajectory a plan returns, whatever the method: the B-spline flat
// outputs of the flat method (trajectory/flat_trajectory.hpp) or the interpolated node values of
// the full-collocation baseline (full_collocation/full_collocation_trajectory.hpp). Either way
// jet(t) gives the flat outputs and their derivatives up to snap; the B-spline, which a plan
// summary stores exactly and the controllers track, is bspline().
#pragma once

#include <string>
#include <utility>
#include <variant>

#include "flatquad/core/error.hpp"
#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/planning/full_collocation/full_collocation_trajectory.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"

namespace flatquad {

class PlannedTrajectory {
 public:
  PlannedTrajectory() = default;  ///< empty: no trajectory
  explicit PlannedTrajectory(FlatTrajectory bspline) : v_(std::move(bspline)) {}
  explicit PlannedTrajectory(FullCollocationTrajectory nodes) : v_(std::move(nodes)) {}

  bool empty() const { return std::holds_alternative<std::monostate>(v_); }
  explicit operator bool() const { return !empty(); }

  double t0() const {
    return visit([](const auto& t) { return t.t0(); });
  }
  double tf() const {
    return visit([](const auto& t) { return t.tf(); });
  }
  double duration() const { return tf() - t0(); }

  /// The flat outputs at t: column k = k-th derivative, k = 0..4. B-splines hold their end
  /// values outside [t0, tf] (FlatTrajectory::jet); the full-collocation interpolant clamps t.
  FlatJet jet(double t) const {
    if (const FlatTrajectory* b = std::get_if<FlatTrajectory>(&v_)) return b->jet<4>(t);
    return full_collocation().jet(t);
  }

  bool is_bspline() const { return std::holds_alternative<FlatTrajectory>(v_); }
  /// The B-spline (flat method); throws Error for another kind.
  const FlatTrajectory& bspline() const {
    const FlatTrajectory* b = std::get_if<FlatTrajectory>(&v_);
    require(b != nullptr,
            std::string("planned trajectory: expected the B-spline of a flat plan, ") +
                (empty() ? "got no trajectory" : "got a full-collocation one"));
    return *b;
  }

  bool is_full_collocation() const { return std::holds_alternative<FullCollocationTrajectory>(v_); }
  /// The node interpolant (full-collocation method); throws Error for another kind.
  const FullCollocationTrajectory& full_collocation() const {
    const FullCollocationTrajectory* f = std::get_if<FullCollocationTrajectory>(&v_);
    require(f != nullptr, std::string("planned trajectory: expected a full-collocation one, ") +
                              (empty() ? "got no trajectory" : "got a B-spline"));
    return *f;
  }

 private:
  template <class F>
  double visit(F&& f) const {
    require(!empty(), "planned trajectory: empty (the plan has no trajectory)");
    if (const FlatTrajectory* b = std::get_if<FlatTrajectory>(&v_)) return f(*b);
    return f(std::get<FullCollocationTrajectory>(v_));
  }

  std::variant<std::monostate, FlatTrajectory, FullCollocationTrajectory> v_;
};

}  // namespace flatquad

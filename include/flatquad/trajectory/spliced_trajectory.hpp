// SplicedTrajectory: a reference made of flat trajectories that take over from each other at
// splice times, the reference a replanning autopilot tracks (planning/replanner.hpp).
//
// Segment k is valid from its splice time begin_k to its own end tf_k; begin_0 = t0 of the first
// segment and the splice times increase. At time t the reference is the newest segment with
// begin_k <= t <= tf_k (a receding-window segment that ends before the goal hands back to the
// older segment it was joined to there), or the newest segment started when none covers t (held
// at its end, as FlatTrajectory is). A replanner makes every splice C^4 (the jet from position to
// snap continues; PlanningProblem::start_jet), so a controller sees a smooth reference.
//
// Evaluation allocates nothing and never throws: the tracker's reference type
// (control/trajectory_tracker.hpp) for every controller.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

#include "flatquad/core/error.hpp"
#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"

namespace flatquad {

class SplicedTrajectory {
 public:
  struct Segment {
    FlatTrajectory trajectory;
    double begin = 0.0;  ///< splice time [s]: the segment is the reference from here
  };

  SplicedTrajectory() = default;
  explicit SplicedTrajectory(FlatTrajectory first) {
    segments_.push_back({std::move(first), 0.0});
    segments_.back().begin = segments_.back().trajectory.t0();
  }

  /// Adds a segment that takes over at `begin` (>= the last splice, inside the new segment's
  /// span). Throws Error otherwise.
  void splice(FlatTrajectory next, double begin) {
    require(!segments_.empty(), "spliced trajectory: expected a first segment before a splice");
    require(begin >= segments_.back().begin && begin >= next.t0() - 1e-12 && begin <= next.tf(),
            "spliced trajectory: expected splice times that increase, inside the new segment");
    segments_.push_back({std::move(next), begin});
  }

  bool empty() const { return segments_.empty(); }
  const std::vector<Segment>& segments() const { return segments_; }
  double t0() const { return segments_.front().trajectory.t0(); }
  /// The end of the newest segment (the goal's arrival time of the last replan).
  double tf() const { return segments_.back().trajectory.tf(); }

  /// The index in segments() of the segment that is the reference at t: the newest one that
  /// has begun and not ended at t, else the newest one that has begun, else the first.
  std::size_t segment_index_at(double t) const noexcept {
    for (std::size_t k = segments_.size(); k-- > 0;) {
      const Segment& s = segments_[k];
      if (s.begin <= t && t <= s.trajectory.tf()) return k;
    }
    for (std::size_t k = segments_.size(); k-- > 0;) {
      if (segments_[k].begin <= t) return k;
    }
    return 0;
  }

  /// The segment that is the reference at t.
  const Segment& segment_at(double t) const noexcept { return segments_[segment_index_at(t)]; }

  template <int MaxDerivative = 4>
  FlatJetN<MaxDerivative> jet(double t) const {
    FlatJetN<MaxDerivative> J;
    jet(t, MaxDerivative, J.data(), 3);
    return J;
  }
  void jet(double t, int max_derivative, double* out, int ld) const noexcept {
    segment_at(t).trajectory.jet(t, max_derivative, out, ld);
  }

 private:
  std::vector<Segment> segments_;
};

}  // namespace flatquad

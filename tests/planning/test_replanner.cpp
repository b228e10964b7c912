// The Replanner (planning/replanner.hpp): every accepted splice continues the reference's jet to
// snap; a replan that fails (fault injection) keeps the previous plan and says so; a world that
// does not change flies the single plan; replans are deterministic; a receding window ends on
// the reference; a moving obstacle whose prediction changes is avoided by every accepted segment.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "flatquad/geometry/distance.hpp"
#include "flatquad/planning/planner.hpp"
#include "flatquad/planning/replanner.hpp"
#include "planning_test_helpers.hpp"

namespace {

using namespace flatquad;
namespace fqt = flatquad::testing;

double max_relative_jet_gap(const FlatJet& a, const FlatJet& b) {
  double gap = 0.0;
  for (int k = 0; k <= 4; ++k) {
    for (int ax = 0; ax < 3; ++ax) {
      gap = std::max(gap, std::abs(a(ax, k) - b(ax, k)) / (1.0 + std::abs(b(ax, k))));
    }
  }
  return gap;
}

TEST(Replanner, EverySpliceContinuesTheJetToSnap) {
  // the obstacle's predicted velocity changes at every update, so every update solves
  PlanningProblem p = fqt::crossing_problem(true);
  ReplannerOptions o;
  o.keep_valid_plan = false;
  Replanner r(p, o);
  ASSERT_TRUE(r.initialize().accepted);
  int accepted = 0;
  for (int k = 1; k <= 30; ++k) {
    const double t = 0.15 * k;
    std::vector<Superellipsoid> known = p.obstacles;
    known[0].center = p.obstacles[0].center_at(t);
    known[0].motion =
        ObstacleMotion::constant_velocity(fqt::crossing_velocity() * (1.0 + 0.02 * std::sin(k)), t);
    const FlatJet before = r.reference().jet<4>(t);
    const ReplanResult u = r.update(t, before, known);
    if (!u.attempted) continue;
    ASSERT_FALSE(u.kept);
    if (!u.accepted) continue;
    ++accepted;
    const FlatJet after = r.reference().jet<4>(t);
    EXPECT_LT(max_relative_jet_gap(after, before), 1e-8) << "splice at t = " << t;
    // just after the splice the reference is the new segment
    EXPECT_EQ(r.reference().segments().back().begin, t);
  }
  EXPECT_GE(accepted, 25);
}

TEST(Replanner, ARejectedReplanKeepsThePreviousPlan) {
  PlanningProblem p = fqt::crossing_problem(true);
  ReplannerOptions o;
  o.keep_valid_plan = false;
  o.customize = [](int index, PlanningProblem& q, PlannerOptions&) {
    if (index == 3) q.solver.max_iterations = 1;  // the solver fails at the third update
  };
  Replanner r(p, o);
  ASSERT_TRUE(r.initialize().accepted);
  for (int k = 1; k <= 5; ++k) {
    const double t = 0.4 * k;
    const std::size_t segments = r.reference().segments().size();
    std::vector<FlatJet> before;
    for (int i = 0; i <= 20; ++i) before.push_back(r.reference().jet<4>(t + 0.1 * i));
    const ReplanResult u = r.update(t, r.reference().jet<4>(t), p.obstacles);
    if (k == 3) {
      EXPECT_TRUE(u.attempted);
      EXPECT_FALSE(u.accepted);
      EXPECT_EQ(u.status, PlanStatus::kSolverFailed);
      EXPECT_FALSE(u.message.empty());
      EXPECT_EQ(r.reference().segments().size(), segments);
      for (int i = 0; i <= 20; ++i) {
        EXPECT_EQ(r.reference().jet<4>(t + 0.1 * i), before[static_cast<std::size_t>(i)]);
      }
    } else {
      EXPECT_TRUE(u.accepted) << u.message;
      EXPECT_EQ(r.reference().segments().size(), segments + 1);
    }
  }
}

TEST(Replanner, AnUnchangedWorldFliesTheSinglePlan) {
  // static obstacle, any rate: the reference stays the first plan bit for bit
  const PlanningProblem p = fqt::crossing_problem(false);
  const PlanResult single = plan(p, PlannerOptions::every_row());
  ASSERT_EQ(single.status, PlanStatus::kVerified);
  for (const double rate : {2.0, 10.0, 50.0}) {
    Replanner r(p);
    ASSERT_TRUE(r.initialize().accepted);
    for (double t = 1.0 / rate; t < 5.0; t += 1.0 / rate) {
      const ReplanResult u = r.update(t, p.obstacles);
      EXPECT_TRUE(!u.attempted || u.kept) << u.message;
    }
    for (int i = 0; i <= 500; ++i) {
      const double t = 0.01 * i;
      EXPECT_EQ(r.reference().jet<4>(t), single.trajectory.bspline().jet<4>(t));
    }
  }
}

TEST(Replanner, SolvingAtEveryUpdateStaysNearTheSinglePlan) {
  // without keep_valid_plan each update re-optimizes the rest of the flight from the jet at t;
  // the tail of the current plan is feasible for it, so every replan costs at most that tail.
  // The optimum of the rest of a degree-11 polynomial with its jet fixed to snap is not the
  // tail of the whole flight's optimum, so the flight drifts (0.18 m over 49 replans here,
  // docs/replanning.md) but stays near.
  const PlanningProblem p = fqt::crossing_problem(false);
  const PlanResult single = plan(p, PlannerOptions::every_row());
  ASSERT_EQ(single.status, PlanStatus::kVerified);
  ReplannerOptions o;
  o.keep_valid_plan = false;
  Replanner r(p, o);
  ASSERT_TRUE(r.initialize().accepted);
  for (int k = 1; k < 50; ++k) {
    const double t = 0.1 * k;
    double tail = 0.0;
    for (int i = 0; i < 4000; ++i) {
      const double s = t + (5.0 - t) * (i + 0.5) / 4000;
      tail += r.reference().jet<3>(s).col(3).squaredNorm() * (5.0 - t) / 4000;
    }
    const ReplanResult u = r.update(t, p.obstacles);
    EXPECT_TRUE(!u.attempted || u.accepted) << u.message;
    // the current reference's tail is feasible for the replan (one polynomial piece of the
    // same order, the same jet at t): the replan's optimum is no worse than its jerk integral
    // (midpoint rule here, 4000 points)
    if (u.accepted) {
      EXPECT_LE(u.cost, tail * (1.0 + 1e-5)) << "t = " << t;
    }
  }
  double gap = 0.0;
  for (int i = 0; i <= 500; ++i) {
    const double t = 0.01 * i;
    gap = std::max(gap, (r.reference().jet<0>(t) - single.trajectory.bspline().jet<0>(t)).norm());
  }
  EXPECT_LT(gap, 0.5);
  std::printf("largest distance to the single plan: %.3g m\n", gap);
}

TEST(Replanner, IsDeterministic) {
  auto run = [] {
    PlanningProblem p = fqt::crossing_problem(true, "nlopt");
    ReplannerOptions o;
    o.keep_valid_plan = false;
    Replanner r(p, o);
    r.initialize();
    std::vector<double> costs;
    for (int k = 1; k <= 10; ++k) costs.push_back(r.update(0.3 * k, p.obstacles).cost);
    return std::make_pair(costs, r.reference().jet<4>(3.3));
  };
  const auto a = run(), b = run();
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
}

TEST(Replanner, ARecedingWindowEndsOnTheReference) {
  PlanningProblem p = fqt::crossing_problem(false);
  p.obstacles.clear();
  ReplannerOptions o;
  o.window = 1.5;
  o.keep_valid_plan = false;
  Replanner r(p, o);
  ASSERT_TRUE(r.initialize().accepted);
  const FlatJet at_end = r.reference().jet<4>(2.5);
  const ReplanResult u = r.update(1.0, p.obstacles);
  ASSERT_TRUE(u.accepted) << u.message;
  EXPECT_DOUBLE_EQ(u.horizon, 1.5);
  EXPECT_LT(max_relative_jet_gap(r.reference().segments().back().trajectory.jet<4>(2.5), at_end),
            1e-8);
  // after the window the reference is the older plan it was joined to
  EXPECT_EQ(r.reference().jet<4>(3.0), r.reference().segments().front().trajectory.jet<4>(3.0));
}

TEST(Replanner, EveryAcceptedSegmentAvoidsTheMovingObstacle) {
  // the obstacle curves; the replanner only knows its position and velocity at each update
  PlanningProblem p = fqt::crossing_problem(true, "nlopt");
  const Eigen::Vector3d v = fqt::crossing_velocity();
  auto truth = [&](double t) {
    return Eigen::Vector3d(p.obstacles[0].center + v * t + Eigen::Vector3d(0, 0.15 * t * t, 0));
  };
  Replanner r(p);
  ASSERT_TRUE(r.initialize().accepted);
  for (int k = 1; k * 0.05 < 4.8; ++k) {
    const double t = 0.05 * k;
    std::vector<Superellipsoid> known = p.obstacles;
    known[0].center = truth(t);
    known[0].motion = ObstacleMotion::constant_velocity(v + Eigen::Vector3d(0, 0.3 * t, 0), t);
    const ReplanResult u = r.update(t, known);
    if (!u.accepted) continue;
    // the new segment against the predicted motion, checked here on a fine grid
    const FlatTrajectory& seg = r.reference().segments().back().trajectory;
    for (int i = 0; i <= 400; ++i) {
      const double s = seg.t0() + seg.duration() * i / 400;
      Superellipsoid there = known[0];
      there.motion = ObstacleMotion{};
      there.center = known[0].center_at(s);
      EXPECT_GT(signed_distance(nominal_surface(there), seg.jet<0>(s).col(0)), 0.05);
    }
  }
}

}  // namespace

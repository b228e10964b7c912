// The Replanner's rows (planning/replanner.hpp): the rows it predicts on the warm start are where
// an independent dense check of that warm start finds the new problem violated (every peak, every
// stride-th point of each violated run); predicting them lets a replan around an obstacle that
// just appeared verify in no more solves at the same optimum; pruning the last plan's idle obstacle
// rows keeps the NLP from growing from replan to replan and the flight within a centimetre.
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/planning/replanner.hpp"
#include "flatquad/planning/verification.hpp"
#include "flatquad/spline/collocation.hpp"
#include "planning_test_helpers.hpp"

namespace {

using namespace flatquad;
namespace fqt = flatquad::testing;

// (0, 0, 1) -> (5, 11, 1) in 5 s with a 2 m-wide pillar on the straight line at 2/3 of the way,
// unknown to the first plan.
PlanningProblem open_field() {
  PlanningProblem p;
  p.name = "open-field";
  p.horizon.duration = 5.0;
  p.start.position = {0, 0, 1};
  p.goal.position = {5, 11, 1};
  p.safety_margin = SafetyMargin{0.2, SafetyMarginKind::kDistance};
  p.verify.points_per_interval = 100;
  return p;
}

Superellipsoid pillar() {
  Superellipsoid ob;
  ob.name = "pillar";
  ob.center = {3.4, 7.2, 1.0};
  ob.semi_axes = {0.5, 0.5, 3.0};
  ob.exponents = {2, 2, 10};
  return ob;
}

struct Captured {
  PlanningProblem problem;
  std::optional<FlatTrajectory> guess;
  std::vector<PlanRowSite> rows;
};

ReplannerOptions capturing(Captured* out, bool predict) {
  ReplannerOptions o;
  o.planner = PlannerOptions{};
  o.predict_rows = predict;
  o.customize = [out](int index, PlanningProblem& q, PlannerOptions& po) {
    if (index != 1) return;
    out->problem = q;
    out->guess = po.initial_trajectory;
    out->rows = po.initial_rows;
  };
  return o;
}

TEST(ReplannerRows, PredictedRowsAreWhereTheWarmStartViolatesTheNewProblem) {
  Captured c;
  ReplannerOptions o = capturing(&c, true);
  Replanner r(open_field(), o);
  ASSERT_TRUE(r.initialize().accepted);
  const double t = 1.0;
  const ReplanResult u = r.update(t, {pillar()});
  ASSERT_TRUE(u.attempted);
  ASSERT_TRUE(c.guess.has_value());
  EXPECT_GT(u.predicted_rows, 0);
  // an independent dense check of the warm start on the new problem
  const PlanningProblem& q = c.problem;
  const std::vector<ConstraintFamily> families = constraint_families(q);
  const Eigen::VectorXd taus = collocation_points(q.collocation.points, q.collocation.nodes);
  const std::vector<double> grid = dense_grid(
      std::vector<double>(taus.data(), taus.data() + taus.size()), q.verify.points_per_interval);
  const DenseCheck check = check_dense_grid(q, families, *c.guess, grid, q.verify.tolerance, false);
  ASSERT_FALSE(check.report.passed) << "the pillar must stand across the warm start";
  const double T = q.horizon.duration;
  auto has_row = [&](int f, double tau) {
    const double time = q.t0 + 0.5 * (tau + 1.0) * T;
    return std::any_of(c.rows.begin(), c.rows.end(), [&](const PlanRowSite& s) {
      return s.family == f && std::abs(s.time - time) < 1e-9;
    });
  };
  const int stride = std::max(1, q.verify.points_per_interval / 10);
  int flagged = 0;
  for (std::size_t f = 0; f < families.size(); ++f) {
    for (double tau : check.violation_peaks[f]) {
      EXPECT_TRUE(has_row(static_cast<int>(f), tau)) << families[f].name << " peak " << tau;
    }
    // every violated grid point has a row within `stride` grid points of it
    for (double tau : check.violated[f]) {
      ++flagged;
      const auto g = std::lower_bound(grid.begin(), grid.end(), tau) - grid.begin();
      bool near = false;
      for (auto h = std::max<std::ptrdiff_t>(0, g - stride);
           h <= std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(grid.size()) - 1, g + stride);
           ++h) {
        near = near || has_row(static_cast<int>(f), grid[static_cast<std::size_t>(h)]);
      }
      EXPECT_TRUE(near) << families[f].name << " violated at " << tau;
    }
  }
  EXPECT_GT(flagged, 0);
}

TEST(ReplannerRows, PredictedRowsKeepThePopUpOptimumInNoMoreSolves) {
  for (const char* solver : {"ipopt", "nlopt"}) {
    ReplanResult with, without;
    for (const bool predict : {true, false}) {
      ReplannerOptions o;
      o.planner = PlannerOptions{};
      o.predict_rows = predict;
      o.customize = [solver](int index, PlanningProblem& q, PlannerOptions&) {
        if (index > 0) q.solver.name = solver;
      };
      Replanner r(open_field(), o);
      ASSERT_TRUE(r.initialize().accepted);
      (predict ? with : without) = r.update(1.0, {pillar()});
    }
    ASSERT_TRUE(with.accepted) << solver << ": " << with.message;
    ASSERT_TRUE(without.accepted) << solver << ": " << without.message;
    EXPECT_GT(with.predicted_rows, 0) << solver;
    EXPECT_EQ(without.predicted_rows, 0) << solver;
    EXPECT_LE(with.solves, without.solves) << solver;
    EXPECT_NEAR(with.cost, without.cost, 1e-6 * std::abs(without.cost)) << solver;
  }
}

// An obstacle moving at constant velocity across the flight, its prediction changing at every
// update (the velocity off by up to 2 %), replanned every 0.1 s, every update solving.
struct MovingFlight {
  int solves = 0, accepted = 0, max_rows = 0;
  SplicedTrajectory reference;
};

MovingFlight fly_past_moving_obstacle(const ReplannerOptions& options) {
  PlanningProblem p = open_field();
  Superellipsoid ob = pillar();
  ob.center = {0.6793, 6.3276, 1.0};
  ob.motion = ObstacleMotion::constant_velocity(fqt::crossing_velocity(), 0.0);
  p.obstacles = {ob};
  ReplannerOptions o = options;
  o.planner = PlannerOptions{};
  o.keep_valid_plan = false;
  Replanner r(p, o);
  MovingFlight out;
  if (!r.initialize().accepted) return out;
  for (int k = 1; k <= 40; ++k) {
    const double t = 0.1 * k;
    std::vector<Superellipsoid> known = p.obstacles;
    known[0].center = ob.center_at(t);
    known[0].motion =
        ObstacleMotion::constant_velocity(fqt::crossing_velocity() * (1.0 + 0.02 * std::sin(k)), t);
    const ReplanResult u = r.update(t, known);
    if (!u.attempted) continue;
    out.solves += u.solves;
    out.max_rows = std::max(out.max_rows, u.rows);
    if (u.accepted) ++out.accepted;
  }
  out.reference = r.reference();
  return out;
}

double max_path_gap(const SplicedTrajectory& a, const SplicedTrajectory& b) {
  double gap = 0.0;
  for (int i = 0; i <= 500; ++i) {
    const double t = 0.01 * i;
    gap = std::max(gap, (a.jet<0>(t).col(0) - b.jet<0>(t).col(0)).norm());
  }
  return gap;
}

TEST(ReplannerRows, PredictedRowsTakeNoMoreSolvesPastAMovingObstacle) {
  ReplannerOptions on, off;
  off.predict_rows = false;
  const MovingFlight with = fly_past_moving_obstacle(on);
  const MovingFlight without = fly_past_moving_obstacle(off);
  ASSERT_GT(with.accepted, 30);
  EXPECT_EQ(with.accepted, without.accepted);
  EXPECT_LE(with.solves, without.solves);
  const double gap = max_path_gap(with.reference, without.reference);
  EXPECT_LT(gap, 0.01) << "the flights differ by " << gap << " m";
}

TEST(ReplannerRows, PruningIdleRowsBoundsTheNlpAndKeepsTheFlight) {
  ReplannerOptions pruned, kept;
  kept.keep_rows_distance = kUnbounded;
  const MovingFlight a = fly_past_moving_obstacle(pruned);
  const MovingFlight b = fly_past_moving_obstacle(kept);
  ASSERT_GT(a.accepted, 30);
  EXPECT_EQ(a.accepted, b.accepted);
  EXPECT_LT(a.max_rows, b.max_rows) << "pruned " << a.max_rows << ", kept " << b.max_rows;
  // rows at other times make the discretized problems differ slightly (both verified on the
  // dense grid), not the path
  const double gap = max_path_gap(a.reference, b.reference);
  EXPECT_LT(gap, 0.01) << "the flights differ by " << gap << " m";
}

}  // namespace

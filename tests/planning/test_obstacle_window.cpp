// PlannerOptions::obstacle_refinement_window (scenario key plan.verify.obstacle_window): after a
// failed dense check, refinement imposes a violated obstacle's rows along its whole pass, not
// only at the violated grid points. Checked here against an independent evaluation of the rule
// (exact signed distances of the path on the dense grid): every grid point within 1 cm of the
// margin surface gets a row, rows along each stretch within the window are at most a stride
// apart, no row lies outside a window, obstacles without a violation get none; the option is
// off by default (the refined NLP is exactly the one without it) and the plan it gives is
// verified on the dense grid. The campaign-sized case (a forest where the default refinement
// slides the cut round after round) is in tests/cli (test_cli_commands, obstacle window).
#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "flatquad/geometry/distance.hpp"
#include "flatquad/planning/flat/flat_method.hpp"
#include "flatquad/planning/planner.hpp"
#include "paper_scenarios.hpp"

namespace {

using namespace flatquad;
namespace fqt = flatquad::testing;

struct Refined {
  std::vector<ConstraintSite> sites;
  DenseCheck check;
  FlatTrajectory trajectory;
};

// The NLP after the first refinement of the straight-line start (which crosses block 1).
Refined refine_guess(const PlanningProblem& p, const PlannerOptions& o,
                     const detail::FlatMethod& m) {
  const std::vector<detail::PlanStart> starts = detail::plan_starts(m, p, o);
  EXPECT_FALSE(starts.empty());
  const std::unique_ptr<FlatPlanningNlp> nlp = m.first_nlp(starts[0]);
  Eigen::VectorXd x0(nlp->num_variables());
  nlp->initial_point(x0.data());
  Refined out{{}, {}, nlp->trajectory(x0)};
  out.check = m.check(out.trajectory);
  std::string note;
  out.sites = m.refine(*nlp, x0, out.trajectory, out.check, &note)->sites();
  return out;
}

TEST(ObstacleWindow, RowsFollowTheRuleOnTheDenseGrid) {
  const PlanningProblem p = fqt::paper_simulation_1();
  PlannerOptions o = PlannerOptions::every_row();
  o.obstacle_refinement_window = 0.3;
  const detail::FlatMethod with(p, o);
  const Refined r = refine_guess(p, o, with);
  ASSERT_FALSE(r.check.report.passed);
  PlannerOptions plain_options = PlannerOptions::every_row();
  const detail::FlatMethod plain(p, plain_options);
  const Refined base = refine_guess(p, plain_options, plain);
  const std::set<ConstraintSite> rows(r.sites.begin(), r.sites.end());
  const std::set<ConstraintSite> base_rows(base.sites.begin(), base.sites.end());
  for (const ConstraintSite& s : base_rows) EXPECT_TRUE(rows.count(s)) << s.family << " " << s.tau;

  const std::vector<ConstraintFamily> families = constraint_families(p);
  const std::vector<double>& grid = with.grid();
  const int stride = std::max(1, p.verify.points_per_interval / 10);
  int violated_obstacles = 0, window_rows = 0, arc_rows = 0;
  for (std::size_t f = 0; f < families.size(); ++f) {
    if (families[f].kind != ConstraintFamilyKind::kObstacle) continue;
    const int family = static_cast<int>(f);
    const bool violated = !r.check.violated[f].empty();
    violated_obstacles += violated ? 1 : 0;
    // the signed distance to the margin surface at each grid point, computed here
    const ConstraintSurface& surface = families[f].function.surface;
    int last_row = -1;
    bool in_window = false;
    for (std::size_t g = 0; g < grid.size(); ++g) {
      const double t = r.trajectory.t0() + 0.5 * (grid[g] + 1.0) * r.trajectory.duration();
      const Eigen::Vector3d position = r.trajectory.jet<0>(t).col(0);
      const double d = signed_distance(surface, position);
      const ConstraintSite site{family, grid[g]};
      const bool row = rows.count(site) > 0, new_row = row && !base_rows.count(site);
      if (!violated) {
        EXPECT_FALSE(new_row) << "obstacle " << f << " has no violation but a window row at " << g;
        continue;
      }
      if (d < 0.01 - 1e-9) {
        EXPECT_TRUE(row) << "grid point " << g << " is " << d << " m from the margin surface";
        ++arc_rows;
      }
      if (new_row) {
        EXPECT_LT(d, o.obstacle_refinement_window + 1e-9) << "a row outside the window at " << g;
        ++window_rows;
      }
      const bool inside = d < o.obstacle_refinement_window - 1e-9;
      if (inside && !in_window) last_row = static_cast<int>(g) - 1;  // a stretch starts
      if (inside && row) {
        EXPECT_LE(static_cast<int>(g) - last_row, stride) << "rows too far apart at " << g;
        last_row = static_cast<int>(g);
      }
      in_window = inside;
    }
  }
  EXPECT_GT(violated_obstacles, 0);
  EXPECT_GT(window_rows, 0);
  EXPECT_GT(arc_rows, 0);
  EXPECT_GT(r.sites.size(), base.sites.size());
}

TEST(ObstacleWindow, OffByDefaultAndItsPlanIsVerified) {
  const PlanningProblem p = fqt::paper_simulation_1();
  const PlannerOptions defaults;
  EXPECT_EQ(defaults.obstacle_refinement_window, 0.0);
  const PlannerOptions every = PlannerOptions::every_row();
  EXPECT_EQ(every.obstacle_refinement_window, 0.0);

  PlannerOptions o = PlannerOptions::every_row();
  o.obstacle_refinement_window = 0.5;
  const PlanResult r = plan(p, o);
  ASSERT_EQ(r.status, PlanStatus::kVerified) << r.message;
  // verified on the planner's dense grid, checked again here from the returned trajectory
  const detail::FlatMethod method(p, o);
  const VerificationReport check =
      check_dense_grid(p, constraint_families(p), r.trajectory.bspline(), method.grid(),
                       p.verify.tolerance)
          .report;
  EXPECT_TRUE(check.passed) << describe(check.worst);
  // a local optimum at least as good as without the window (measured: 44.1405 against 44.1604,
  // the window's first re-solve lands nearer the obstacle's active arc)
  const PlanResult plain = plan(p, PlannerOptions::every_row());
  ASSERT_EQ(plain.status, PlanStatus::kVerified);
  EXPECT_LE(r.objective, plain.objective * (1.0 + 1e-6));
  EXPECT_GT(r.objective, 0.99 * plain.objective);

  PlannerOptions bad;
  bad.obstacle_refinement_window = -0.1;
  EXPECT_THROW(validate_planner_options(bad), Error);
  bad.obstacle_refinement_window = std::nan("");
  EXPECT_THROW(validate_planner_options(bad), Error);
}

}  // namespace

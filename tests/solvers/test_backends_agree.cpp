// Ipopt and NLopt on the same nlp::Problem reach the same optimum: Hock-Schittkowski 71 (known
// optimum) and the flat NLP of the paper's Simulation 1 from the same start.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "classic_problems.hpp"
#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/planning/flat/flat_planning_nlp.hpp"
#include "flatquad/planning/initial_guess.hpp"
#include "flatquad/solvers/ipopt_solver.hpp"
#include "flatquad/solvers/nlopt_solver.hpp"
#include "flatquad/solvers/solve.hpp"
#include "flatquad/spline/collocation.hpp"
#include "paper_scenarios.hpp"

namespace flatquad {
namespace {

nlp::SolverOptions options(const std::string& name, const std::string& algorithm = "slsqp") {
  nlp::SolverOptions o;
  o.name = name;
  o.nlopt_algorithm = algorithm;
  o.tolerance = name == "nlopt" ? 1e-12 : 1e-10;
  o.constraint_tolerance = 1e-9;
  o.max_iterations = name == "nlopt" ? 5000 : 500;
  return o;
}

TEST(BackendsAgree, Hs071) {
  testing::Hs071 problem;
  const nlp::SolveResult ipopt = solve_with_ipopt(problem, options("ipopt"));
  const nlp::SolveResult nlopt = solve_with_nlopt(problem, options("nlopt"));
  ASSERT_TRUE(nlp::succeeded(ipopt.status)) << ipopt.message;
  ASSERT_TRUE(nlp::succeeded(nlopt.status)) << nlopt.message;
  EXPECT_NEAR(ipopt.objective, testing::Hs071::kOptimum, 1e-8 * testing::Hs071::kOptimum);
  EXPECT_NEAR(nlopt.objective, ipopt.objective, 1e-8 * ipopt.objective);
  EXPECT_LT((nlopt.x - ipopt.x).cwiseAbs().maxCoeff(), 1e-5);
}

// The paper's formulation literally: every family at every one of the 25 points.
FlatPlanningNlp paper_flat_nlp(const PlanningProblem& problem) {
  const Eigen::VectorXd tau =
      collocation_points(problem.collocation.points, problem.collocation.nodes);
  return FlatPlanningNlp(problem,
                         all_sites(constraint_families(problem),
                                   std::vector<double>(tau.data(), tau.data() + tau.size())));
}

// A start: the planner's guess along `path` (fitted to the spline, boundary conditions exact).
Eigen::VectorXd start_along(const FlatPlanningNlp& nlp, const PlanningProblem& problem,
                            const GuessPath& path) {
  const double T = problem.horizon.duration;
  return nlp.pack(fit_control_points(problem, nlp.knots(), path, T), T);
}

double max_distance(const FlatTrajectory& a, const FlatTrajectory& b) {
  double d = 0.0;
  for (int i = 0; i <= 200; ++i) {
    const double t = a.t0() + a.duration() * i / 200;
    d = std::max(d, (a.jet<0>(t) - b.jet<0>(t)).norm());
  }
  return d;
}

TEST(BackendsAgree, FlatPaperSimulation1SameOptimumFromTheSameStart) {
  // The starts of the planner's multi-start (detours around the obstacles the straight line
  // crosses): both backends must end at the same optimum from each.
  const PlanningProblem problem = testing::paper_simulation_1();
  FlatPlanningNlp nlp = paper_flat_nlp(problem);
  const auto detours = detour_waypoint_sets(problem, 2);
  ASSERT_EQ(detours.size(), 2u);
  for (const auto& waypoints : detours) {
    nlp::WarmStart start;
    start.x = start_along(nlp, problem, polyline_path(problem, waypoints));
    const nlp::SolveResult ipopt = solve_with_ipopt(nlp, options("ipopt"), &start);
    const nlp::SolveResult nlopt = solve_with_nlopt(nlp, options("nlopt"), &start);
    ASSERT_EQ(ipopt.status, nlp::SolveStatus::kSuccess) << ipopt.message;
    ASSERT_TRUE(nlp::succeeded(nlopt.status)) << nlopt.message;
    // issue 3: objective within 1e-6 relative (measured 1e-8)
    EXPECT_NEAR(nlopt.objective, ipopt.objective, 1e-6 * ipopt.objective);
    EXPECT_LT(nlopt.max_constraint_violation, 1e-8);
    // the same trajectory, not only the same value
    EXPECT_LT(max_distance(nlp.trajectory(ipopt.x), nlp.trajectory(nlopt.x)), 1e-3);
  }
}

TEST(BackendsAgree, EachBackendAcceptsTheOthersOptimum) {
  // From the straight line (which runs through block 1) SLSQP and Ipopt end in different local
  // minima of the same homotopy class (measured 41.68 and 39.80: the same route, timed
  // differently). Both are KKT points of the one problem: each backend started at the other's
  // optimum stays there.
  const PlanningProblem problem = testing::paper_simulation_1();
  FlatPlanningNlp nlp = paper_flat_nlp(problem);
  nlp::WarmStart line;
  line.x = start_along(nlp, problem, straight_line_path(problem));
  const nlp::SolveResult ipopt = solve_with_ipopt(nlp, options("ipopt"), &line);
  const nlp::SolveResult nlopt = solve_with_nlopt(nlp, options("nlopt"), &line);
  ASSERT_TRUE(nlp::succeeded(ipopt.status)) << ipopt.message;
  ASSERT_TRUE(nlp::succeeded(nlopt.status)) << nlopt.message;
  nlp::WarmStart at_ipopt, at_nlopt;
  at_ipopt.x = ipopt.x;
  at_nlopt.x = nlopt.x;
  const nlp::SolveResult nlopt_again = solve_with_nlopt(nlp, options("nlopt"), &at_ipopt);
  const nlp::SolveResult ipopt_again = solve_with_ipopt(nlp, options("ipopt"), &at_nlopt);
  ASSERT_TRUE(nlp::succeeded(nlopt_again.status)) << nlopt_again.message;
  ASSERT_TRUE(nlp::succeeded(ipopt_again.status)) << ipopt_again.message;
  EXPECT_NEAR(nlopt_again.objective, ipopt.objective, 1e-6 * ipopt.objective);
  EXPECT_NEAR(ipopt_again.objective, nlopt.objective, 1e-6 * nlopt.objective);
  EXPECT_LT(max_distance(nlp.trajectory(nlopt_again.x), nlp.trajectory(ipopt.x)), 1e-3);
  EXPECT_LT(max_distance(nlp.trajectory(ipopt_again.x), nlp.trajectory(nlopt.x)), 1e-3);
}

TEST(BackendsAgree, OtherNloptAlgorithmsOnTheFlatProblem) {
  // AUGLAG + SLSQP reaches the optimum too; AUGLAG + LBFGS may end with NLopt's generic failure
  // (its line search runs out of progress), which the adapter then reports as such.
  const PlanningProblem problem = testing::paper_simulation_1();
  FlatPlanningNlp nlp = paper_flat_nlp(problem);
  nlp::WarmStart start;
  start.x = start_along(nlp, problem, polyline_path(problem, detour_waypoint_sets(problem, 1)[0]));
  nlp.set_initial_point(start.x);
  const nlp::SolveResult ipopt = solve_with_ipopt(nlp, options("ipopt"));
  ASSERT_TRUE(nlp::succeeded(ipopt.status));
  const nlp::SolveResult auglag = solve_with_nlopt(nlp, options("nlopt", "auglag_slsqp"));
  ASSERT_TRUE(nlp::succeeded(auglag.status)) << auglag.message;
  EXPECT_NEAR(auglag.objective, ipopt.objective, 1e-6 * ipopt.objective);
  const nlp::SolveResult lbfgs = solve_with_nlopt(nlp, options("nlopt", "auglag_lbfgs"));
  EXPECT_FALSE(lbfgs.message.empty());
  if (nlp::succeeded(lbfgs.status)) {
    EXPECT_NEAR(lbfgs.objective, ipopt.objective, 1e-6 * ipopt.objective);
  } else {
    EXPECT_NE(lbfgs.message.find("NLOPT_"), std::string::npos) << lbfgs.message;
  }
}

TEST(BackendsAgree, DispatcherRoutesByName) {
  testing::Hs071 problem;
  const nlp::SolveResult a = solve(problem, options("nlopt"));
  EXPECT_EQ(a.solver, "nlopt:slsqp");
  EXPECT_TRUE(nlp::succeeded(a.status)) << a.message;
  const nlp::SolveResult b = solve(problem, options("ipopt"));
  EXPECT_EQ(b.solver, "ipopt");
  EXPECT_TRUE(nlp::succeeded(b.status)) << b.message;
  const nlp::SolveResult c = solve(problem, options("snopt"));
  EXPECT_EQ(c.status, nlp::SolveStatus::kInvalidProblem);
  EXPECT_NE(c.message.find("snopt"), std::string::npos) << c.message;
}

}  // namespace
}  // namespace flatquad

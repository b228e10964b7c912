// The full-collocation baseline solved: paper Simulation 1 with its literal 25 nodes satisfies
// model (7)-(11) (checked by integrating it with CVODE under the interpolated inputs), and the
// verified plan lies in the flat planner's homotopy class with a comparable cost. Also Ipopt's own
// second-order derivative checker on the NLP.
#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "comparison_helpers.hpp"
#include "flatquad/model/quadrotor_model.hpp"
#include "flatquad/planning/full_collocation/full_collocation_nlp.hpp"
#include "flatquad/planning/planner.hpp"
#include "flatquad/simulation/cvode_integrator.hpp"
#include "flatquad/solvers/ipopt_solver.hpp"
#include "paper_scenarios.hpp"

namespace flatquad {
namespace {

nlp::SolverOptions ipopt_options() {
  nlp::SolverOptions o;
  o.name = "ipopt";
  o.tolerance = 1e-8;
  o.max_iterations = 500;
  return o;
}

TEST(FullCollocationSolve, PaperSimulation1SatisfiesTheModelBetweenNodes) {
  const PlanningProblem problem = testing::paper_simulation_1();
  FullCollocationNlp nlp(problem);
  ASSERT_EQ(nlp.num_variables(), 325);  // (10 + 3) * 25, paper Sec. 7.1
  const nlp::SolveResult r = solve_with_ipopt(nlp, ipopt_options());
  ASSERT_EQ(r.status, nlp::SolveStatus::kSuccess) << r.message;
  // Ipopt meets its tolerance (8e-12 here), then projects x onto the original bounds
  // (honor_original_bounds): z at 0 moves by about 1e-8, the z defects by 2e-7.
  EXPECT_LT(r.max_constraint_violation, 1e-6);
  const FullCollocationTrajectory trajectory = nlp.trajectory(r.x);

  // Independent check: integrate (7)-(11) from X(t0) under the interpolated inputs U(t) and
  // compare with the node states. An open chain of integrators amplifies any inconsistency
  // between states and inputs (a torque error reaches the position through four integrations).
  auto rhs = [&](double t, const double* y, double* ydot) {
    const State Xdot =
        quadrotor_dynamics(Eigen::Map<const State>(y), trajectory.input(t), problem.vehicle);
    for (int i = 0; i < 10; ++i) ydot[i] = Xdot[i];
    return 0;
  };
  IntegratorOptions io;
  io.relative_tolerance = 1e-11;
  io.absolute_tolerance = 1e-12;
  io.max_step = 0.01;
  CvodeIntegrator cvode(10, rhs, io);
  cvode.reset(problem.t0, trajectory.node_states().col(0));
  double position_error = 0.0, attitude_error = 0.0;
  for (int k = 1; k < trajectory.num_nodes(); ++k) {
    ASSERT_EQ(cvode.advance_to(trajectory.node_time(k)), IntegratorStatus::kOk) << cvode.message();
    const Eigen::VectorXd X = cvode.state();
    const Eigen::VectorXd Xk = trajectory.node_states().col(k);
    using namespace state_index;
    for (int i : {kX, kY, kZ}) position_error = std::max(position_error, std::abs(X[i] - Xk[i]));
    for (int i : {kTheta, kPhi}) attitude_error = std::max(attitude_error, std::abs(X[i] - Xk[i]));
  }
  // Measured: 5.5e-6 m and 1.3e-8 rad with 25 nodes (4e-7 m with 41).
  EXPECT_LT(position_error, 5e-5);
  EXPECT_LT(attitude_error, 1e-6);

  // The interpolated jet is the derivative tower of one trajectory: velocity = d/dt position.
  for (double t : {0.3, 1.7, 2.9, 4.4}) {
    const double h = 1e-5;
    const FlatJet J = trajectory.jet(t);
    const Eigen::Vector3d dp =
        (trajectory.jet(t + h).col(0) - trajectory.jet(t - h).col(0)) / (2 * h);
    EXPECT_LT((dp - J.col(1)).cwiseAbs().maxCoeff(), 1e-5) << "t=" << t;
    const Eigen::Vector3d dv =
        (trajectory.jet(t + h).col(1) - trajectory.jet(t - h).col(1)) / (2 * h);
    EXPECT_LT((dv - J.col(2)).cwiseAbs().maxCoeff(), 1e-4) << "t=" << t;
  }
}

TEST(FullCollocationSolve, LiteralNodesCutObstaclesBetweenNodesAndRefinementRepairsIt) {
  // The baseline has the flat method's weakness too: constraints at 25 nodes only.
  PlanningProblem problem = testing::paper_simulation_1();
  problem.method = PlanningMethod::kFullCollocation;
  problem.verify.refine = false;
  problem.verify.on_violation = OnViolation::kWarn;
  const PlanResult literal = plan_full_collocation(problem);
  ASSERT_EQ(literal.status, PlanStatus::kUnverified) << literal.message;
  EXPECT_TRUE(literal.has_trajectory());
  EXPECT_NE(literal.message.find("UNVERIFIED"), std::string::npos);
  EXPECT_GT(literal.verification.worst.depth, 0.01);  // measured 0.032 m into block 1
  EXPECT_NE(literal.verification.worst.constraint.find("block 1"), std::string::npos);
  // It is found between the nodes, not at them (the NLP holds at the nodes to 1e-8).
  double nearest = 1e9;
  for (double t : literal.collocation_times) {
    nearest = std::min(nearest, std::abs(t - literal.verification.worst.time));
  }
  EXPECT_GT(nearest, 1e-3);

  problem.verify.on_violation = OnViolation::kFail;
  problem.verify.refine = false;
  const PlanResult failed = plan_full_collocation(problem);
  EXPECT_EQ(failed.status, PlanStatus::kVerificationFailed);
  EXPECT_FALSE(failed.has_trajectory());
}

TEST(FullCollocationSolve, PlanDispatchesOnTheMethod) {
  PlanningProblem problem = testing::paper_simulation_1();
  problem.method = PlanningMethod::kFullCollocation;
  problem.verify.refine = false;
  problem.verify.on_violation = OnViolation::kWarn;
  const PlanResult r = plan(problem);
  EXPECT_EQ(r.method, PlanningMethod::kFullCollocation);
  EXPECT_EQ(r.num_variables, 325);
  EXPECT_EQ(r.status, PlanStatus::kUnverified) << r.message;
  EXPECT_EQ(static_cast<int>(r.collocation_times.size()), 25);
  EXPECT_DOUBLE_EQ(r.horizon, 5.0);
  // an invalid problem comes back as such, with the reason
  problem.collocation.nodes = NodeDistribution::kUniform;
  const PlanResult invalid = plan(problem);
  EXPECT_EQ(invalid.status, PlanStatus::kInvalidProblem);
  EXPECT_NE(invalid.message.find("chebyshev_gauss_lobatto"), std::string::npos) << invalid.message;
}

// Full collocation runs in the planner's one driver: the flat-only options are refused in words
// (the message names the field), the others are honoured.
TEST(FullCollocationSolve, RefusesTheFlatMethodsOptionsNamingTheField) {
  PlanningProblem problem = testing::paper_simulation_1();
  problem.method = PlanningMethod::kFullCollocation;
  auto refused = [&problem](const PlannerOptions& options, const std::string& field) {
    const PlanResult r = plan(problem, options);
    EXPECT_EQ(r.status, PlanStatus::kInvalidProblem) << field;
    EXPECT_NE(r.message.find("PlannerOptions::" + field + ":"), std::string::npos) << r.message;
    EXPECT_EQ(r.solves, 0) << field;
  };
  PlannerOptions o;
  o.nlp.obstacle_form = ObstacleForm::kLevelSet;
  refused(o, "nlp");
  o = PlannerOptions();
  o.refinement_stride = 3;
  refused(o, "refinement_stride");
  o = PlannerOptions();
  o.obstacle_refinement_stride = 2;
  refused(o, "obstacle_refinement_stride");
  o = PlannerOptions();
  o.obstacle_refinement_window = 0.5;
  refused(o, "obstacle_refinement_window");
  o = PlannerOptions();
  o.initial_rows.push_back({0, 1.0});
  refused(o, "initial_rows");
}

// Screening drops node rows the guess never comes near and refinement adds back those the
// solution needs: the plan is verified, on fewer rows, at the same optimum.
TEST(FullCollocationSolve, ScreeningKeepsFewerRowsAndTheSameVerifiedOptimum) {
  PlanningProblem problem = testing::paper_simulation_1();
  problem.method = PlanningMethod::kFullCollocation;
  const PlanResult every = plan(problem, PlannerOptions::every_row());
  PlannerOptions screened;  // the library default: 1 m and lift screening
  const PlanResult fewer = plan(problem, screened);
  ASSERT_EQ(every.status, PlanStatus::kVerified) << every.message;
  ASSERT_EQ(fewer.status, PlanStatus::kVerified) << fewer.message;
  EXPECT_LT(fewer.num_constraints, every.num_constraints);
  EXPECT_EQ(fewer.num_variables, every.num_variables);
  EXPECT_NEAR(fewer.objective, every.objective, 1e-3 * every.objective);
  // the same route: every obstacle passed on the same side, within 0.2 m everywhere (measured
  // 0.089 m: refinement placed its rows between nodes elsewhere)
  for (const Superellipsoid& ob : problem.obstacles) {
    EXPECT_EQ(
        testing::winding_number(testing::sampler(fewer.trajectory),
                                testing::sampler(every.trajectory), 0.0, 5.0, ob.center.head<2>()),
        0)
        << ob.name;
  }
  double distance = 0.0;
  for (int k = 0; k <= 500; ++k) {
    const double t = 5.0 * k / 500;
    distance = std::max(distance,
                        (fewer.trajectory.jet(t).col(0) - every.trajectory.jet(t).col(0)).norm());
  }
  EXPECT_LT(distance, 0.2);
}

TEST(FullCollocationSolve, HonoursReportClearanceAndAPreviousPlan) {
  PlanningProblem problem = testing::paper_simulation_1();
  PlannerOptions o = PlannerOptions::every_row();
  const PlanResult flat = plan(problem, o);  // a flat plan to start from
  ASSERT_EQ(flat.status, PlanStatus::kVerified) << flat.message;
  problem.method = PlanningMethod::kFullCollocation;
  o.report_clearance = false;
  o.initial_trajectory = flat.trajectory.bspline();
  std::vector<std::string> log;
  o.log = [&log](const std::string& line) { log.push_back(line); };
  const PlanResult r = plan(problem, o);
  ASSERT_EQ(r.status, PlanStatus::kVerified) << r.message;
  EXPECT_FALSE(std::isfinite(r.verification.min_obstacle_clearance));  // not computed
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.front().rfind("previous plan solve 1:", 0), 0u) << log.front();
  // another local optimum of the same problem than the straight-line start's (measured 40.78
  // against 39.60: the flat plan's route)
  const PlanResult cold = plan(problem, PlannerOptions::every_row());
  ASSERT_EQ(cold.status, PlanStatus::kVerified) << cold.message;
  EXPECT_NEAR(r.objective, cold.objective, 0.05 * cold.objective);
  EXPECT_LE(r.objective, flat.objective);  // the richer space does at least as well from there
}

class VerifiedPlans : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    PlanningProblem problem = testing::paper_simulation_1();
    problem.method = PlanningMethod::kFullCollocation;
    full_ = new PlanResult(plan_full_collocation(problem));
    problem.method = PlanningMethod::kFlat;
    flat_ = new PlanResult(plan(problem));
    problem.spline = SplineSpec{12, 8, 7};  // a richer flat space (37 free variables)
    rich_ = new PlanResult(plan(problem));
  }
  static void TearDownTestSuite() {
    delete full_;
    delete flat_;
    delete rich_;
  }
  static PlanResult* full_;
  static PlanResult* flat_;
  static PlanResult* rich_;
};
PlanResult* VerifiedPlans::full_ = nullptr;
PlanResult* VerifiedPlans::flat_ = nullptr;
PlanResult* VerifiedPlans::rich_ = nullptr;

TEST_F(VerifiedPlans, BothMethodsVerifyOnTheSameGrid) {
  ASSERT_EQ(full_->status, PlanStatus::kVerified) << full_->message;
  ASSERT_EQ(flat_->status, PlanStatus::kVerified) << flat_->message;
  EXPECT_EQ(full_->method, PlanningMethod::kFullCollocation);
  EXPECT_EQ(full_->num_variables, 325);
  EXPECT_EQ(full_->verification.grid_points, flat_->verification.grid_points);
  EXPECT_TRUE(full_->verification.passed);
  EXPECT_LE(full_->verification.worst.violation, testing::paper_simulation_1().verify.tolerance);
  EXPECT_GT(full_->verification.min_obstacle_clearance, 0.0);
  ASSERT_TRUE(full_->has_trajectory());
  // Boundary conditions (12)-(13) hold exactly (fixed variables).
  const FlatJet start = full_->trajectory.jet(0.0), goal = full_->trajectory.jet(5.0);
  EXPECT_LT(start.col(0).norm() + start.col(1).norm(), 1e-12);
  EXPECT_LT((goal.col(0) - Eigen::Vector3d(5.0, 11.0, 0.0)).norm() + goal.col(1).norm(), 1e-12);
}

TEST_F(VerifiedPlans, SameHomotopyClassAsTheFlatPlan) {
  ASSERT_TRUE(full_->has_trajectory() && flat_->has_trajectory());
  for (const Superellipsoid& ob : testing::paper_obstacles()) {
    EXPECT_EQ(
        testing::winding_number(testing::sampler(full_->trajectory),
                                testing::sampler(flat_->trajectory), 0.0, 5.0, ob.center.head<2>()),
        0)
        << ob.name;
  }
  // Both fly at the paper's altitude z = 0, where the planar test is the right one.
  double z_max = 0.0, distance = 0.0;
  for (int i = 0; i <= 500; ++i) {
    const double t = 5.0 * i / 500;
    z_max = std::max({z_max, std::abs(full_->trajectory.jet(t)(2, 0)),
                      std::abs(flat_->trajectory.jet(t)(2, 0))});
    distance = std::max(distance,
                        (full_->trajectory.jet(t).col(0) - flat_->trajectory.jet(t).col(0)).norm());
  }
  EXPECT_LT(z_max, 1e-2);
  EXPECT_LT(distance, 0.2);  // measured 0.066 m: the same route
}

TEST_F(VerifiedPlans, CostIsComparableWithTheFlatPlans) {
  ASSERT_TRUE(full_->has_trajectory() && flat_->has_trajectory() && rich_->has_trajectory());
  ASSERT_EQ(rich_->status, PlanStatus::kVerified) << rich_->message;
  // One functional, one quadrature for every trajectory (comparison_helpers.hpp).
  const double j_full = testing::derivative_cost(testing::sampler(full_->trajectory), 0.0, 5.0);
  const double j_flat = testing::derivative_cost(testing::sampler(flat_->trajectory), 0.0, 5.0);
  const double j_rich = testing::derivative_cost(testing::sampler(rich_->trajectory), 0.0, 5.0);
  // The baseline's own objective (Clenshaw-Curtis on the nodes) is close to the exact integral.
  EXPECT_NEAR(full_->objective, j_full, 0.01 * j_full);
  // The flat planner's objective is the exact quadratic form.
  EXPECT_NEAR(flat_->objective, j_flat, 1e-6 * j_flat);
  // The paper's single degree-11 polynomial is a smaller space than the degree-24 node
  // interpolant: it costs more (measured +11 %), as issue 3 anticipates.
  EXPECT_LT(j_full, j_flat);
  EXPECT_LT((j_flat - j_full) / j_flat, 0.15);
  // Against a richer flat spline the baseline is within a few percent (measured 3.7 %).
  EXPECT_LT(std::abs(j_rich - j_full) / j_rich, 0.05);
}

// ---- Ipopt's derivative checker --------------------------------------------------------------

struct CheckerCase {
  std::string name;
  PlanningProblem problem;
};
void PrintTo(const CheckerCase& c, std::ostream* os) { *os << c.name; }

std::vector<CheckerCase> checker_cases() {
  std::vector<CheckerCase> out;
  PlanningProblem sim1 = testing::paper_simulation_1();
  // The paper's exponent-10 blocks reach 1e9 away from them, where Ipopt's forward differences
  // (step 1e-8) are rounding noise; their derivatives are checked near the obstacles by the
  // central-difference tests of test_full_collocation_nlp.cpp. Everything else is here.
  sim1.obstacles.clear();
  out.push_back({"paper_sim1_without_obstacles", sim1});
  PlanningProblem random = testing::paper_simulation_1();
  random.obstacles = {
      testing::make_obstacle("ellipsoid", {2.5, 5.0, 0.5}, {1.5, 2.0, 3.0}, {2, 2, 4}),
      testing::make_obstacle("rounded box", {3.5, 8.0, -0.5}, {1.0, 1.5, 2.0}, {2, 4, 2})};
  random.bounds.max_speed = 6.0;
  random.cost.derivative_order = 4;
  random.horizon.free = true;
  random.horizon.min = 2.0;
  random.horizon.max = 9.0;
  out.push_back({"snap_free_horizon_speed_obstacles", random});
  PlanningProblem min_time = testing::paper_simulation_2_min_time();
  min_time.obstacles.clear();
  out.push_back({"paper_sim2_min_time_without_obstacles", min_time});
  PlanningProblem min_effort = testing::paper_simulation_2_min_effort();
  min_effort.obstacles.clear();
  out.push_back({"paper_sim2_min_effort_without_obstacles", min_effort});
  return out;
}

class IpoptDerivativeChecker : public ::testing::TestWithParam<CheckerCase> {};

TEST_P(IpoptDerivativeChecker, ReportsNoErrors) {
  // 9 nodes: Ipopt's checker costs O(n^2 nnz) and takes over a minute at 25 nodes.
  const CheckerCase& c = GetParam();
  const std::vector<FullCollocationSite> sites =
      c.problem.obstacles.empty() ? std::vector<FullCollocationSite>{}
                                  : std::vector<FullCollocationSite>{{0, -1, 0.3}, {-1, 1, -0.6}};
  FullCollocationNlp nlp(c.problem, 9, sites);
  nlp::SolverOptions o = ipopt_options();
  o.derivative_test = true;
  o.max_iterations = 0;
  const nlp::SolveResult r = solve_with_ipopt(nlp, o);
  const std::string& report = r.derivative_test_report;
  ASSERT_NE(report.find("Starting derivative checker for second derivatives"), std::string::npos)
      << report;
  EXPECT_NE(report.find("No errors detected by derivative checker"), std::string::npos) << report;
  EXPECT_EQ(report.find("Derivative checker detected"), std::string::npos) << report;
}

INSTANTIATE_TEST_SUITE_P(Problems, IpoptDerivativeChecker, ::testing::ValuesIn(checker_cases()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace flatquad

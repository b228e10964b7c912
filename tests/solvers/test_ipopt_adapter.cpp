// The Ipopt adapter: Ipopt's own second-order derivative checker on the planning NLPs, a small
// problem with a known KKT point (x, multipliers), warm starts, and failures reported in words.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "disk_problem.hpp"
#include "flatquad/planning/flat/flat_planning_nlp.hpp"
#include "flatquad/planning/initial_guess.hpp"
#include "flatquad/solvers/ipopt_solver.hpp"
#include "flatquad/solvers/solve.hpp"
#include "paper_scenarios.hpp"
#include "planning_test_helpers.hpp"

namespace {

using namespace flatquad;
namespace fqt = flatquad::testing;

std::vector<double> cgl(int n) {
  const Eigen::VectorXd t = chebyshev_gauss_lobatto_points(n);
  return std::vector<double>(t.data(), t.data() + t.size());
}

std::unique_ptr<FlatPlanningNlp> build(const PlanningProblem& p, const FlatNlpOptions& o = {}) {
  auto nlp = std::make_unique<FlatPlanningNlp>(
      p, all_sites(constraint_families(p), cgl(p.collocation.points)), o);
  const auto alpha = fit_control_points(p, nlp->knots(), straight_line_path(p), p.horizon.duration);
  nlp->set_initial_point(nlp->pack(alpha, p.horizon.duration));
  return nlp;
}

struct CheckerVerdict {
  bool ran = false;        ///< the checker's banner is in the report
  bool no_errors = false;  ///< "No errors detected by derivative checker."
  int flagged = 0;         ///< lines starting with '*' (one per suspicious entry)
};

CheckerVerdict parse(const std::string& report) {
  CheckerVerdict v;
  v.ran = report.find("Starting derivative checker for second derivatives") != std::string::npos;
  v.no_errors = report.find("No errors detected by derivative checker.") != std::string::npos;
  std::istringstream in(report);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] == '*') ++v.flagged;
  }
  return v;
}

CheckerVerdict run_checker(nlp::Problem& problem) {
  nlp::SolverOptions o;
  o.derivative_test = true;
  o.max_iterations = 0;  // only the check at the starting point
  const nlp::SolveResult r = solve_with_ipopt(problem, o);
  return parse(r.derivative_test_report);
}

TEST(IpoptDerivativeTest, PaperProblemHasNoErrors) {
  // The default (logarithmic) obstacle form, with the boundary conditions eliminated or as rows.
  // (With the paper's level-set form, rows far from an obstacle reach 1e8, and the checker's
  // forward differences are then below one ulp of the value: Ipopt flags correct entries there.
  // That form is covered by the central-difference test in test_flat_nlp.cpp.)
  for (bool eliminate : {true, false}) {
    FlatNlpOptions o;
    o.eliminate_boundary_conditions = eliminate;
    auto nlp = build(fqt::paper_simulation_1(), o);
    const CheckerVerdict v = run_checker(*nlp);
    EXPECT_TRUE(v.ran);
    EXPECT_TRUE(v.no_errors) << "eliminate " << eliminate;
    EXPECT_EQ(v.flagged, 0) << "eliminate " << eliminate;
  }
}

TEST(IpoptDerivativeTest, RandomProblemsWithFreeHorizonAndEffortHaveNoErrors) {
  // (Ipopt 3.11's second-order checker evaluates the Jacobian once per constraint and variable,
  // so the problems are kept small: 5 collocation points, 4 effort quadrature points.)
  for (unsigned seed = 1; seed <= 2; ++seed) {
    PlanningProblem p = fqt::random_planning_problem(seed);
    p.collocation.points = 5;
    p.cost.effort_quadrature_points = 4;
    auto nlp = build(p);
    ASSERT_TRUE(nlp->free_horizon());
    const CheckerVerdict v = run_checker(*nlp);
    EXPECT_TRUE(v.ran) << seed;
    EXPECT_TRUE(v.no_errors) << seed;
    EXPECT_EQ(v.flagged, 0) << seed;
  }
}

// Delegates to another problem, with a Hessian that is 5 % off: the checker must notice, or the
// two tests above could not fail.
class WrongHessian final : public nlp::Problem {
 public:
  explicit WrongHessian(nlp::Problem& p) : p_(p) {}
  int num_variables() const override { return p_.num_variables(); }
  int num_constraints() const override { return p_.num_constraints(); }
  void bounds(double* a, double* b, double* c, double* d) const override { p_.bounds(a, b, c, d); }
  void initial_point(double* x) const override { p_.initial_point(x); }
  const nlp::Sparsity& jacobian_sparsity() const override { return p_.jacobian_sparsity(); }
  const nlp::Sparsity& hessian_sparsity() const override { return p_.hessian_sparsity(); }
  bool objective(const double* x, bool n, double* f) override { return p_.objective(x, n, f); }
  bool gradient(const double* x, bool n, double* g) override { return p_.gradient(x, n, g); }
  bool constraints(const double* x, bool n, double* g) override { return p_.constraints(x, n, g); }
  bool jacobian(const double* x, bool n, double* v) override { return p_.jacobian(x, n, v); }
  bool hessian(const double* x, bool n, double s, const double* l, double* v) override {
    if (!p_.hessian(x, n, s, l, v)) return false;
    for (int k = 0; k < p_.hessian_sparsity().nonzeros(); ++k) v[k] *= 1.05;
    return true;
  }

 private:
  nlp::Problem& p_;
};

TEST(IpoptDerivativeTest, DetectsAWrongHessian) {
  PlanningProblem p = fqt::random_planning_problem(2);
  p.collocation.points = 5;
  p.cost.effort_quadrature_points = 4;
  auto nlp = build(p);
  WrongHessian wrong(*nlp);
  const CheckerVerdict v = run_checker(wrong);
  EXPECT_TRUE(v.ran);
  EXPECT_FALSE(v.no_errors);
  EXPECT_GT(v.flagged, 0);
}

using Disk = fqt::DiskProblem;  // the optimum is (1, 2) / sqrt(5), multiplier sqrt(5) - 1

TEST(IpoptAdapter, RecoversTheKktPointOfASmallProblem) {
  Disk disk;
  const nlp::SolveResult r = solve(disk, nlp::SolverOptions{});
  ASSERT_EQ(r.status, nlp::SolveStatus::kSuccess) << r.message;
  EXPECT_EQ(r.solver, "ipopt");
  EXPECT_NEAR(r.x[0], 1.0 / std::sqrt(5.0), 1e-8);
  EXPECT_NEAR(r.x[1], 2.0 / std::sqrt(5.0), 1e-8);
  ASSERT_EQ(r.multipliers.size(), 1);
  EXPECT_NEAR(r.multipliers[0], std::sqrt(5.0) - 1.0, 1e-7);
  EXPECT_NEAR(r.objective, 6.0 - 2.0 * std::sqrt(5.0), 1e-7);
  EXPECT_LT(r.max_constraint_violation, 1e-8);
  EXPECT_GT(r.iterations, 0);
  EXPECT_NE(r.message.find("Solve_Succeeded"), std::string::npos) << r.message;

  // warm start from the solution with its multipliers: converges at once
  nlp::WarmStart w{r.x, r.multipliers, r.lower_bound_multipliers, r.upper_bound_multipliers};
  const nlp::SolveResult again = solve(disk, nlp::SolverOptions{}, &w);
  ASSERT_EQ(again.status, nlp::SolveStatus::kSuccess);
  EXPECT_LE(again.iterations, 3);
  EXPECT_NEAR(again.x[0], r.x[0], 1e-8);
}

TEST(IpoptAdapter, IterationLimitIsReportedInIpoptsWords) {
  auto nlp = build(fqt::paper_simulation_1());
  nlp::SolverOptions o;
  o.max_iterations = 2;
  const nlp::SolveResult r = solve(*nlp, o);
  EXPECT_EQ(r.status, nlp::SolveStatus::kMaxIterations);
  EXPECT_FALSE(nlp::succeeded(r.status));
  EXPECT_NE(r.message.find("Maximum_Iterations_Exceeded"), std::string::npos) << r.message;
  EXPECT_EQ(r.iterations, 2);
  EXPECT_EQ(r.x.size(), nlp->num_variables());  // the last iterate, for diagnosis
}

TEST(IpoptAdapter, ExceptionsInCallbacksAreCaughtAndReported) {
  Disk disk;
  disk.inject(fqt::Callback::kObjective, fqt::Fault::kThrowStd);
  const nlp::SolveResult r = solve(disk, nlp::SolverOptions{});
  EXPECT_FALSE(nlp::succeeded(r.status));
  EXPECT_NE(r.message.find("injected fault in the objective"), std::string::npos) << r.message;
}

TEST(IpoptAdapter, NonFiniteValuesFailTheSolve) {
  Disk disk;
  disk.inject(fqt::Callback::kObjective, fqt::Fault::kNaN);  // NaN, returned as valid
  const nlp::SolveResult r = solve(disk, nlp::SolverOptions{});
  EXPECT_FALSE(nlp::succeeded(r.status)) << r.message;
}

TEST(IpoptAdapter, WallClockLimitStopsTheSolve) {
  auto nlp = build(fqt::paper_simulation_1());
  nlp::SolverOptions o;
  o.max_seconds = 0.0;
  const nlp::SolveResult r = solve(*nlp, o);
  EXPECT_EQ(r.status, nlp::SolveStatus::kMaxTime) << r.message;
}

TEST(IpoptAdapter, OptionsReachIpoptAndRefusedOnesFailTheSolve) {
  Disk disk;
  nlp::SolverOptions o;
  o.ipopt_mu_oracle = "probing";
  const nlp::SolveResult ok = solve(disk, o);
  EXPECT_EQ(ok.status, nlp::SolveStatus::kSuccess) << ok.message;
  o.ipopt_mu_oracle = "mehrotra";  // not one of Ipopt's values
  const nlp::SolveResult bad = solve(disk, o);
  EXPECT_EQ(bad.status, nlp::SolveStatus::kInvalidProblem);
  EXPECT_NE(bad.message.find("mu_oracle = mehrotra"), std::string::npos) << bad.message;
  nlp::SolverOptions t;
  t.tolerance = -1.0;  // Ipopt's tol must be positive
  const nlp::SolveResult negative = solve(disk, t);
  EXPECT_EQ(negative.status, nlp::SolveStatus::kInvalidProblem);
  EXPECT_NE(negative.message.find("tol = "), std::string::npos) << negative.message;
}

TEST(Solve, UnknownBackendIsAnErrorWithTheExpectedNames) {
  Disk disk;
  nlp::SolverOptions o;
  o.name = "snopt";
  const nlp::SolveResult r = solve(disk, o);
  EXPECT_EQ(r.status, nlp::SolveStatus::kInvalidProblem);
  EXPECT_NE(r.message.find("'ipopt' or 'nlopt'"), std::string::npos) << r.message;
}

}  // namespace

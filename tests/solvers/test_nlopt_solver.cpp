// The NLopt backend (solvers/nlopt_solver.hpp) on problems with known optima, and its failure
// paths: iteration limit, infeasibility, callbacks that fail, return NaN or throw.
#include <array>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"

#include "classic_problems.hpp"
#include "flatquad/solvers/nlopt_solver.hpp"

namespace flatquad {
namespace {

using testing::FaultyProblem;
using testing::Hs071;
using testing::NloptTutorial;

nlp::SolverOptions nlopt_options(const std::string& algorithm, int max_evaluations = 500) {
  nlp::SolverOptions o;
  o.name = "nlopt";
  o.nlopt_algorithm = algorithm;
  o.tolerance = 1e-10;
  o.constraint_tolerance = 1e-8;
  o.max_iterations = max_evaluations;
  return o;
}

TEST(NloptSolver, SlsqpSolvesHs071) {
  Hs071 problem;
  const nlp::SolveResult r = solve_with_nlopt(problem, nlopt_options("slsqp"));
  ASSERT_TRUE(nlp::succeeded(r.status)) << r.message;
  EXPECT_EQ(r.solver, "nlopt:slsqp");
  EXPECT_NEAR(r.objective, Hs071::kOptimum, 1e-7 * Hs071::kOptimum);
  EXPECT_LT((r.x.head<4>() - Hs071::optimum()).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LE(r.max_constraint_violation, 1e-8);
  EXPECT_GT(r.iterations, 0);
  EXPECT_GE(r.seconds, 0.0);
  EXPECT_FALSE(r.message.empty());
}

TEST(NloptSolver, AugmentedLagrangianSolvesHs071) {
  Hs071 problem;
  const nlp::SolveResult r = solve_with_nlopt(problem, nlopt_options("auglag_lbfgs", 20000));
  ASSERT_TRUE(nlp::succeeded(r.status)) << r.message;
  EXPECT_NEAR(r.objective, Hs071::kOptimum, 1e-5 * Hs071::kOptimum);
  EXPECT_LE(r.max_constraint_violation, 1e-7);
}

TEST(NloptSolver, AugmentedLagrangianWithSlsqpSolvesHs071) {
  Hs071 problem;
  const nlp::SolveResult r = solve_with_nlopt(problem, nlopt_options("auglag_slsqp", 20000));
  ASSERT_TRUE(nlp::succeeded(r.status)) << r.message;
  EXPECT_NEAR(r.objective, Hs071::kOptimum, 1e-5 * Hs071::kOptimum);
}

TEST(NloptSolver, InequalityOnlyAlgorithmsSolveTheTutorialProblem) {
  for (const char* algorithm : {"mma", "ccsaq", "slsqp"}) {
    NloptTutorial problem;
    const nlp::SolveResult r = solve_with_nlopt(problem, nlopt_options(algorithm, 2000));
    ASSERT_TRUE(nlp::succeeded(r.status)) << algorithm << ": " << r.message;
    EXPECT_NEAR(r.objective, NloptTutorial::optimum_value(), 1e-6) << algorithm;
    EXPECT_NEAR(r.x[0], 1.0 / 3.0, 1e-5) << algorithm;
    EXPECT_NEAR(r.x[1], 8.0 / 27.0, 1e-5) << algorithm;
  }
}

TEST(NloptSolver, InequalityOnlyAlgorithmsRefuseEqualities) {
  for (const char* algorithm : {"mma", "ccsaq"}) {
    Hs071 problem;
    const nlp::SolveResult r = solve_with_nlopt(problem, nlopt_options(algorithm));
    EXPECT_EQ(r.status, nlp::SolveStatus::kInvalidProblem) << algorithm;
    EXPECT_NE(r.message.find("inequality constraints only"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("sum of squares"), std::string::npos) << r.message;
  }
}

TEST(NloptSolver, UnknownAlgorithmIsRefusedInWords) {
  Hs071 problem;
  const nlp::SolveResult r = solve_with_nlopt(problem, nlopt_options("newton"));
  EXPECT_EQ(r.status, nlp::SolveStatus::kInvalidProblem);
  EXPECT_NE(r.message.find("unknown NLopt algorithm 'newton'"), std::string::npos) << r.message;
}

TEST(NloptSolver, IterationLimitIsReported) {
  Hs071 problem;
  const nlp::SolveResult r = solve_with_nlopt(problem, nlopt_options("slsqp", 3));
  EXPECT_EQ(r.status, nlp::SolveStatus::kMaxIterations) << r.message;
  EXPECT_FALSE(nlp::succeeded(r.status));
  EXPECT_NE(r.message.find("NLOPT_MAXEVAL_REACHED"), std::string::npos) << r.message;
  EXPECT_LE(r.iterations, 3);
  EXPECT_EQ(r.x.size(), 4);  // the last iterate is returned
}

TEST(NloptSolver, InfeasibleProblemIsAFailure) {
  // x0 x1 x2 x3 <= 625 on the box [1, 5]^4, so a product >= 1000 cannot be met.
  for (const char* algorithm : {"slsqp", "auglag_lbfgs"}) {
    Hs071 problem(1000.0);
    const nlp::SolveResult r = solve_with_nlopt(problem, nlopt_options(algorithm, 3000));
    EXPECT_FALSE(nlp::succeeded(r.status)) << algorithm << ": " << r.message;
    EXPECT_GT(r.max_constraint_violation, 1.0) << algorithm;
    EXPECT_FALSE(r.message.empty());
    EXPECT_NE(std::string(nlp::to_string(r.status)), "success");
  }
}

TEST(NloptSolver, CallbackReturningFalseStopsWithEvaluationError) {
  Hs071 inner;
  FaultyProblem problem(inner, FaultyProblem::Fault::kReturnFalse, 10);
  const nlp::SolveResult r = solve_with_nlopt(problem, nlopt_options("slsqp"));
  EXPECT_EQ(r.status, nlp::SolveStatus::kEvaluationError) << r.message;
  EXPECT_NE(r.message.find("NLOPT_FORCED_STOP"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("could not be evaluated"), std::string::npos) << r.message;
}

TEST(NloptSolver, NonFiniteValuesStopWithEvaluationError) {
  Hs071 inner;
  FaultyProblem problem(inner, FaultyProblem::Fault::kNaN, 5);
  const nlp::SolveResult r = solve_with_nlopt(problem, nlopt_options("slsqp"));
  EXPECT_EQ(r.status, nlp::SolveStatus::kEvaluationError) << r.message;
}

TEST(NloptSolver, ExceptionsNeverCrossNlopt) {
  for (const char* algorithm : {"slsqp", "auglag_lbfgs"}) {
    Hs071 inner;
    FaultyProblem problem(inner, FaultyProblem::Fault::kThrow, 7);
    nlp::SolveResult r;
    EXPECT_NO_THROW(r = solve_with_nlopt(problem, nlopt_options(algorithm, 5000)));
    EXPECT_EQ(r.status, nlp::SolveStatus::kInternalError) << r.message;
    EXPECT_NE(r.message.find("injected fault"), std::string::npos) << r.message;
  }
}

TEST(NloptSolver, HonoursTheNewXContract) {
  for (const char* algorithm : {"slsqp", "auglag_lbfgs", "mma"}) {
    NloptTutorial inner_tutorial;
    Hs071 inner_hs;
    nlp::Problem& inner = std::string(algorithm) == "mma"
                              ? static_cast<nlp::Problem&>(inner_tutorial)
                              : static_cast<nlp::Problem&>(inner_hs);
    FaultyProblem problem(inner, FaultyProblem::Fault::kNone, 0);
    const nlp::SolveResult r = solve_with_nlopt(problem, nlopt_options(algorithm, 5000));
    EXPECT_TRUE(nlp::succeeded(r.status)) << algorithm << ": " << r.message;
    EXPECT_GT(problem.evaluations(), 0);
    EXPECT_EQ(problem.new_x_violations(), 0) << algorithm;
  }
}

TEST(NloptSolver, FixedVariablesAreEliminated) {
  // Fix x0 = 1 (its optimal value) by its bounds: the optimum must not move.
  class FixedFirst : public Hs071 {
   public:
    void bounds(double* xl, double* xu, double* gl, double* gu) const override {
      Hs071::bounds(xl, xu, gl, gu);
      xu[0] = 1.0;
    }
  } problem;
  const nlp::SolveResult r = solve_with_nlopt(problem, nlopt_options("slsqp"));
  ASSERT_TRUE(nlp::succeeded(r.status)) << r.message;
  EXPECT_EQ(r.x[0], 1.0);
  EXPECT_NEAR(r.objective, Hs071::kOptimum, 1e-7 * Hs071::kOptimum);
}

TEST(NloptSolver, WarmStartFromTheOptimumConvergesAtOnce) {
  Hs071 problem;
  const nlp::SolveResult cold = solve_with_nlopt(problem, nlopt_options("slsqp"));
  ASSERT_TRUE(nlp::succeeded(cold.status));
  nlp::WarmStart warm;
  warm.x = cold.x;
  const nlp::SolveResult hot = solve_with_nlopt(problem, nlopt_options("slsqp"), &warm);
  ASSERT_TRUE(nlp::succeeded(hot.status)) << hot.message;
  EXPECT_NEAR(hot.objective, cold.objective, 1e-9 * cold.objective);
  EXPECT_LT(hot.iterations, cold.iterations);

  warm.x = Eigen::VectorXd::Zero(3);
  const nlp::SolveResult bad = solve_with_nlopt(problem, nlopt_options("slsqp"), &warm);
  EXPECT_EQ(bad.status, nlp::SolveStatus::kInvalidProblem);
  EXPECT_NE(bad.message.find("expected x of size 4, got 3"), std::string::npos) << bad.message;
}

TEST(NloptSolver, BadlyScaledConstraintsGiveTheSameOptimum) {
  // HS71 with both constraints multiplied by 1e6 (gradients of 1e7, as an exponent-10 obstacle
  // level set has far away): the same optimum, with the constraint tolerance in the problem's
  // units (1e6 * 1e-8 here).
  constexpr double kFactor = 1e6;
  class Scaled : public Hs071 {
   public:
    void bounds(double* xl, double* xu, double* gl, double* gu) const override {
      Hs071::bounds(xl, xu, gl, gu);
      for (int i = 0; i < 2; ++i) gl[i] *= kFactor, gu[i] *= kFactor;
    }
    bool constraints(const double* x, bool n, double* g) override {
      Hs071::constraints(x, n, g);
      for (int i = 0; i < 2; ++i) g[i] *= kFactor;
      return true;
    }
    bool jacobian(const double* x, bool n, double* v) override {
      Hs071::jacobian(x, n, v);
      for (int k = 0; k < 8; ++k) v[k] *= kFactor;
      return true;
    }
  } problem;
  nlp::SolverOptions o = nlopt_options("slsqp");
  o.constraint_tolerance = 1e-8 * kFactor;
  const nlp::SolveResult r = solve_with_nlopt(problem, o);
  ASSERT_TRUE(nlp::succeeded(r.status)) << r.message;
  EXPECT_NEAR(r.objective, Hs071::kOptimum, 1e-6 * Hs071::kOptimum);
  EXPECT_LT((r.x.head<4>() - Hs071::optimum()).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(NloptSolver, CallbacksDoNotAllocate) {
  // The C++ allocation count at every evaluation. Between the first and the last evaluation inside
  // nlopt_optimize it must not change (NLopt itself allocates with malloc, not counted here).
  // After nlopt_optimize the adapter evaluates the objective and the constraints once more (for
  // the reported objective and max_violation(), which allocate); those two are excluded.
  class Recording : public Hs071 {
   public:
    std::array<long, 4096> marks{};
    std::size_t count = 0;
    void mark() {
      if (count < marks.size()) marks[count++] = testing::heap_allocations();
    }
    bool objective(const double* x, bool n, double* f) override {
      mark();
      return Hs071::objective(x, n, f);
    }
    bool gradient(const double* x, bool n, double* g) override {
      mark();
      return Hs071::gradient(x, n, g);
    }
    bool constraints(const double* x, bool n, double* g) override {
      mark();
      return Hs071::constraints(x, n, g);
    }
    bool jacobian(const double* x, bool n, double* v) override {
      mark();
      return Hs071::jacobian(x, n, v);
    }
  };
  for (const char* algorithm : {"slsqp", "auglag_lbfgs"}) {
    Recording problem;
    const nlp::SolveResult r = solve_with_nlopt(problem, nlopt_options(algorithm, 2000));
    ASSERT_TRUE(nlp::succeeded(r.status)) << r.message;
    ASSERT_GT(problem.count, 10u);
    ASSERT_LT(problem.count, problem.marks.size());
    const std::size_t first_inside = 0, last_inside = problem.count - 3;
    EXPECT_EQ(problem.marks[last_inside] - problem.marks[first_inside], 0) << algorithm;
    // and the check can see allocations: the evaluations after the solve come after some
    EXPECT_GT(problem.marks[problem.count - 1], problem.marks[last_inside]) << algorithm;
  }
}

}  // namespace
}  // namespace flatquad

// Solver failure paths through both backends (Ipopt and NLopt): every callback made to fail in
// every way (NaN or infinity returned as if valid, false returned, a std::exception or a non-
// standard exception thrown), from the first evaluation or after some progress. Nothing may
// escape the solvers' C frames, no fault may end as a success, and the status comes back in the
// solver's words. Also Ipopt's restoration failure, provoked with a gradient of the wrong sign.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "disk_problem.hpp"
#include "flatquad/solvers/solve.hpp"

namespace {

using namespace flatquad;

using flatquad::testing::Callback;
using flatquad::testing::Fault;
using flatquad::testing::name;

/// The disk-and-line problem with one fault: from call `from` on of `callback`, it fails by
/// `fault` (tests/support/disk_problem.hpp).
flatquad::testing::DiskProblem probe(Callback callback, Fault fault, int from) {
  flatquad::testing::DiskProblem p(true);
  p.inject(callback, fault, from);
  return p;
}

nlp::SolverOptions backend(const std::string& solver, const std::string& algorithm = "slsqp") {
  nlp::SolverOptions o;
  o.name = solver;
  o.nlopt_algorithm = algorithm;
  o.max_iterations = 3000;
  o.max_seconds = 10.0;
  return o;
}

const std::vector<nlp::SolverOptions>& backends() {
  static const std::vector<nlp::SolverOptions> all{backend("ipopt"), backend("nlopt", "slsqp"),
                                                   backend("nlopt", "auglag_lbfgs")};
  return all;
}

std::string label(const nlp::SolverOptions& o) {
  return o.name == "nlopt" ? "nlopt:" + o.nlopt_algorithm : o.name;
}

TEST(SolverFailures, TheProbeSolvesWhenNothingFails) {
  const double x0 = (std::sqrt(7.0) - 1.0) / 4.0;
  for (const auto& o : backends()) {
    SCOPED_TRACE(label(o));
    flatquad::testing::DiskProblem p = probe(Callback::kObjective, Fault::kNone, 1);
    const nlp::SolveResult r = solve(p, o);
    ASSERT_TRUE(nlp::succeeded(r.status)) << r.message;
    EXPECT_NEAR(r.x[0], x0, 1e-5);
    EXPECT_NEAR(r.x[1], x0 + 0.5, 1e-5);
  }
}

TEST(SolverFailures, EveryFaultInEveryCallbackIsAFailureInWordsAndNeverEscapes) {
  int triggered = 0, cases = 0;
  for (const auto& o : backends()) {
    for (const Callback c : {Callback::kObjective, Callback::kGradient, Callback::kConstraints,
                             Callback::kJacobian, Callback::kHessian}) {
      for (const Fault f : {Fault::kNaN, Fault::kInfinity, Fault::kReturnFalse, Fault::kThrowStd,
                            Fault::kThrowInt}) {
        for (const int from : {1, 4}) {
          SCOPED_TRACE(label(o) + ", " + name(c) + " fails by " + name(f) + " from call " +
                       std::to_string(from));
          ++cases;
          flatquad::testing::DiskProblem p = probe(c, f, from);
          nlp::SolveResult r;
          ASSERT_NO_THROW(r = solve(p, o));
          if (!p.fault_triggered()) continue;  // e.g. SLSQP never asks for the Hessian
          ++triggered;
          EXPECT_FALSE(nlp::succeeded(r.status))
              << nlp::to_string(r.status) << ": " << r.message << " x = " << r.x.transpose();
          EXPECT_FALSE(r.message.empty());
          const std::string words = o.name == "ipopt" ? "Ipopt: " : "NLOPT_";
          EXPECT_NE(r.message.find(words), std::string::npos) << r.message;
          EXPECT_EQ(r.x.size(), 2);  // the last iterate is returned for diagnosis
          if (f == Fault::kThrowStd) {
            EXPECT_NE(r.message.find("injected fault in the " + std::string(name(c))),
                      std::string::npos)
                << r.message;
          }
        }
      }
    }
  }
  // most combinations reach the fault (all but the Hessian for the quasi-Newton methods)
  EXPECT_GE(triggered, cases * 3 / 5) << triggered << " of " << cases;
}

/// A problem whose objective gradient has the wrong sign: from a nearly feasible start Ipopt's
/// line search finds no acceptable step and the feasibility restoration has nothing to restore.
class WrongGradient : public nlp::Problem {
 public:
  int num_variables() const override { return 2; }
  int num_constraints() const override { return 1; }
  void bounds(double* xl, double* xu, double* gl, double* gu) const override {
    xl[0] = xl[1] = -nlp::kInfinity;
    xu[0] = xu[1] = nlp::kInfinity;
    gl[0] = gu[0] = 2.0;
  }
  void initial_point(double* x) const override {
    x[0] = 1.0;
    x[1] = 1.0 + 1e-6;
  }
  const nlp::Sparsity& jacobian_sparsity() const override { return jacobian_; }
  const nlp::Sparsity& hessian_sparsity() const override { return hessian_; }
  bool objective(const double* x, bool, double* f) override {
    *f = (x[0] - 3) * (x[0] - 3) + (x[1] + 1) * (x[1] + 1);
    return true;
  }
  bool gradient(const double* x, bool, double* g) override {
    g[0] = -2 * (x[0] - 3);  // wrong sign
    g[1] = -2 * (x[1] + 1);
    return true;
  }
  bool constraints(const double* x, bool, double* g) override {
    g[0] = x[0] * x[0] + x[1] * x[1];
    return true;
  }
  bool jacobian(const double* x, bool, double* v) override {
    v[0] = 2 * x[0];
    v[1] = 2 * x[1];
    return true;
  }
  bool hessian(const double*, bool, double sigma, const double* lambda, double* v) override {
    v[0] = 2 * sigma + 2 * lambda[0];
    v[1] = 2 * sigma + 2 * lambda[0];
    return true;
  }

 private:
  nlp::Sparsity jacobian_{{0, 0}, {0, 1}};
  nlp::Sparsity hessian_{{0, 1}, {0, 1}};
};

TEST(SolverFailures, RestorationFailureIsReportedInIpoptsWords) {
  WrongGradient p;
  const nlp::SolveResult r = solve(p, backend("ipopt"));
  EXPECT_EQ(r.status, nlp::SolveStatus::kRestorationFailed) << r.message;
  EXPECT_NE(r.message.find("Restoration_Failed"), std::string::npos) << r.message;
  EXPECT_STREQ(nlp::to_string(r.status), "restoration failed");
  ASSERT_EQ(r.x.size(), 2);
  // the iterate returned is where it got stuck, still (nearly) on the constraint
  EXPECT_NEAR(r.x.squaredNorm(), 2.0, 1e-3);
}

}  // namespace

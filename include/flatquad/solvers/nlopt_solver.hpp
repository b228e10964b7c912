// solve_with_nlopt: the NLopt backend over the solver-neutral nlp::Problem (nlp/problem.hpp).
//
// The same problem description and the same exact first derivatives as the Ipopt adapter; NLopt's
// algorithms are quasi-Newton, so the exact Hessian is not used. The translation:
//
//   g_l <= g(x) <= g_u   g_l == g_u (equality)  ->  g(x) - g_l = 0            (one equality)
//                        g_u finite             ->  g(x) - g_u <= 0           (one inequality)
//                        g_l finite             ->  g_l - g(x) <= 0           (one inequality)
//                        infinite bounds are dropped
//   x_l <= x <= x_u      passed to NLopt as bounds (+-HUGE_VAL where infinite); variables with
//                        x_l == x_u are eliminated here, so NLopt sees only free variables
//
// Algorithms (options.nlopt_algorithm):
//   "slsqp"         NLOPT_LD_SLSQP, sequential quadratic programming with a dense BFGS
//                   Hessian (Kraft 1988): equalities and inequalities; the default.
//   "auglag_lbfgs"  NLOPT_AUGLAG (augmented Lagrangian, equalities and inequalities) with
//                   NLOPT_LD_LBFGS on the bound-constrained subproblems.
//   "auglag_slsqp"  NLOPT_AUGLAG with NLOPT_LD_SLSQP as subsidiary solver.
//   "mma", "ccsaq"  NLOPT_LD_MMA / NLOPT_LD_CCSAQ (Svanberg): inequalities only. A problem with
//                   equality constraints is refused (kInvalidProblem, message says why) rather
//                   than split into two opposite inequalities, which these methods handle badly.
//
// Stopping: ftol_rel = xtol_rel = options.tolerance, constraint tolerance
// options.constraint_tolerance on every constraint, maxeval = options.max_iterations (NLopt counts
// objective evaluations, not iterations: SLSQP uses about one or two per iteration, AUGLAG many
// more), maxtime = options.max_seconds. SolveResult::iterations is NLopt's evaluation count.
//
// Status (NLopt's own words in SolveResult::message):
//   SUCCESS, FTOL_REACHED, XTOL_REACHED, STOPVAL_REACHED -> kSuccess if the final point is
//       feasible to constraint_tolerance (checked here: NLopt does not report it), kAcceptable
//       within 100 x constraint_tolerance, else kLocallyInfeasible
//   ROUNDOFF_LIMITED   -> kAcceptable if feasible (NLopt: "the result is typically useful"),
//                         else kNumericalError
//   MAXEVAL_REACHED    -> kMaxIterations;  MAXTIME_REACHED -> kMaxTime
//   FAILURE            -> kLocallyInfeasible when the last point violates the constraints (SLSQP's
//                         "inequality constraints incompatible" and the like), else kNumericalError
//   INVALID_ARGS       -> kInvalidProblem; OUT_OF_MEMORY -> kInternalError
//   FORCED_STOP        -> why we stopped it: a callback returned false or produced a non-finite
//                         value -> kEvaluationError; a callback threw -> kInternalError
//
// Safety: NLopt is called through its C API only; every callback catches everything, records
// what happened and calls nlopt_force_stop, so no exception crosses NLopt's C frames. Callbacks do
// not allocate: the full-space x, constraint values and Jacobian values are preallocated, and the
// sparse Jacobian is scattered into NLopt's dense row-major gradient through precomputed indices.
//
// Needs the flatquad::nlopt target.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <nlopt.h>
#include <Eigen/Core>

#include "flatquad/nlp/problem.hpp"
#include "flatquad/solvers/detail/nlopt_bridge.hpp"

namespace flatquad {

/// A converged point whose constraint violation is within this factor of constraint_tolerance is
/// reported kAcceptable (NLopt checks its tolerances on its own, scaled terms).
inline constexpr double kNloptAcceptableViolationFactor = 100.0;

/// Solves `problem` with NLopt (see the file comment for algorithms, translation and status).
/// Never throws for solver or evaluation failures: they come back in the status and message.
/// A warm start supplies x only (NLopt has no multiplier warm start).
inline nlp::SolveResult solve_with_nlopt(nlp::Problem& problem, const nlp::SolverOptions& options,
                                         const nlp::WarmStart* warm_start = nullptr) {
  using Clock = std::chrono::steady_clock;
  const auto start_time = Clock::now();
  nlp::SolveResult result;
  result.solver = "nlopt:" + options.nlopt_algorithm;
  auto finish = [&](nlp::SolveStatus status, const std::string& message) {
    result.status = status;
    result.message = message;
    result.seconds = std::chrono::duration<double>(Clock::now() - start_time).count();
    return result;
  };

  const std::string& name = options.nlopt_algorithm;
  nlopt_algorithm algorithm = NLOPT_LD_SLSQP;
  nlopt_algorithm local_algorithm = NLOPT_LD_LBFGS;
  bool uses_local = false, allow_equalities = true;
  if (name == "slsqp") {
    algorithm = NLOPT_LD_SLSQP;
  } else if (name == "auglag_lbfgs") {
    algorithm = NLOPT_AUGLAG;
    local_algorithm = NLOPT_LD_LBFGS;
    uses_local = true;
  } else if (name == "auglag_slsqp") {
    algorithm = NLOPT_AUGLAG;
    local_algorithm = NLOPT_LD_SLSQP;
    uses_local = true;
  } else if (name == "mma") {
    algorithm = NLOPT_LD_MMA;
    allow_equalities = false;
  } else if (name == "ccsaq") {
    algorithm = NLOPT_LD_CCSAQ;
    allow_equalities = false;
  } else {
    return finish(nlp::SolveStatus::kInvalidProblem, "unknown NLopt algorithm '" + name +
                                                         "': expected " +
                                                         nlp::list_in_words(nlp::kNloptAlgorithms));
  }
  if (!(options.tolerance > 0.0) || !(options.constraint_tolerance > 0.0) ||
      options.max_iterations < 1 || !(options.max_seconds > 0.0)) {
    return finish(nlp::SolveStatus::kInvalidProblem,
                  "NLopt options: expected positive tolerance, constraint_tolerance, "
                  "max_iterations and max_seconds");
  }

  detail::NloptBridge bridge(problem);
  const std::string invalid = bridge.setup(allow_equalities);
  if (!invalid.empty()) return finish(nlp::SolveStatus::kInvalidProblem, invalid);

  Eigen::VectorXd x0(problem.num_variables());
  if (warm_start && warm_start->x.size() > 0) {
    if (warm_start->x.size() != problem.num_variables()) {
      return finish(nlp::SolveStatus::kInvalidProblem,
                    "warm start: expected x of size " + std::to_string(problem.num_variables()) +
                        ", got " + std::to_string(warm_start->x.size()));
    }
    x0 = warm_start->x;
  } else {
    problem.initial_point(x0.data());
  }
  if (!x0.allFinite()) {
    return finish(nlp::SolveStatus::kInvalidProblem, "the starting point is not finite");
  }

  const auto nf = static_cast<unsigned>(bridge.num_free());
  detail::NloptHandle handle(algorithm, nf);
  nlopt_opt opt = handle.get();
  if (!opt) return finish(nlp::SolveStatus::kInternalError, "nlopt_create failed");
  bridge.set_optimizer(opt);

  std::vector<double> lower, upper, x_free;
  bridge.free_bounds(lower, upper);
  bridge.to_free(x0, x_free);
  const std::vector<double> eq_tol(static_cast<std::size_t>(bridge.num_equalities()),
                                   options.constraint_tolerance);
  const std::vector<double> ineq_tol(static_cast<std::size_t>(bridge.num_inequalities()),
                                     options.constraint_tolerance);

  bool ok = nlopt_set_lower_bounds(opt, lower.data()) == NLOPT_SUCCESS &&
            nlopt_set_upper_bounds(opt, upper.data()) == NLOPT_SUCCESS &&
            nlopt_set_min_objective(opt, &detail::NloptBridge::objective_callback, &bridge) ==
                NLOPT_SUCCESS &&
            nlopt_set_ftol_rel(opt, options.tolerance) == NLOPT_SUCCESS &&
            nlopt_set_xtol_rel(opt, options.tolerance) == NLOPT_SUCCESS &&
            nlopt_set_maxeval(opt, options.max_iterations) == NLOPT_SUCCESS &&
            nlopt_set_maxtime(opt, options.max_seconds) == NLOPT_SUCCESS;
  if (ok && bridge.num_equalities() > 0) {
    ok = nlopt_add_equality_mconstraint(opt, static_cast<unsigned>(bridge.num_equalities()),
                                        &detail::NloptBridge::equality_callback, &bridge,
                                        eq_tol.data()) == NLOPT_SUCCESS;
  }
  if (ok && bridge.num_inequalities() > 0) {
    ok = nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(bridge.num_inequalities()),
                                          &detail::NloptBridge::inequality_callback, &bridge,
                                          ineq_tol.data()) == NLOPT_SUCCESS;
  }
  if (ok && uses_local) {
    detail::NloptHandle local(local_algorithm, nf);
    ok = local.get() && nlopt_set_ftol_rel(local.get(), options.tolerance) == NLOPT_SUCCESS &&
         nlopt_set_xtol_rel(local.get(), options.tolerance) == NLOPT_SUCCESS &&
         nlopt_set_local_optimizer(opt, local.get()) == NLOPT_SUCCESS;  // NLopt copies it
  }
  if (!ok) {
    const char* why = nlopt_get_errmsg(opt);
    return finish(nlp::SolveStatus::kInvalidProblem,
                  std::string("NLopt rejected the problem set-up") +
                      (why ? ": " + std::string(why) : std::string()));
  }

  double f_opt = HUGE_VAL;
  const nlopt_result code = nlopt_optimize(opt, x_free.data(), &f_opt);
  result.iterations = nlopt_get_numevals(opt);
  result.x = bridge.to_full(x_free.data());
  std::string words = detail::nlopt_result_words(code);
  if (const char* why = nlopt_get_errmsg(opt)) words += std::string(" (") + why + ")";

  // Objective and feasibility at the returned point, evaluated here (not trusted from NLopt), and
  // guarded like the callbacks: a problem that throws must not make this function throw.
  double f = f_opt;
  bool evaluated = false;
  result.max_constraint_violation = nlp::kInfinity;
  if (bridge.failure() == detail::NloptBridge::Failure::kNone) {
    try {
      evaluated = problem.objective(result.x.data(), true, &f) && std::isfinite(f);
      result.max_constraint_violation = nlp::max_violation(problem, result.x);
    } catch (...) {
      evaluated = false;
    }
  }
  result.objective = evaluated ? f : f_opt;
  const bool feasible = result.max_constraint_violation <= options.constraint_tolerance;
  const bool nearly_feasible = result.max_constraint_violation <=
                               kNloptAcceptableViolationFactor * options.constraint_tolerance;

  // A callback failure decides the status whatever NLopt made of the forced stop (AUGLAG reports
  // the stop of its subsidiary optimizer as a generic failure).
  if (bridge.failure() == detail::NloptBridge::Failure::kEvaluation) {
    return finish(nlp::SolveStatus::kEvaluationError, words + ": " + bridge.failure_message());
  }
  if (bridge.failure() == detail::NloptBridge::Failure::kException) {
    return finish(nlp::SolveStatus::kInternalError, words + ": " + bridge.failure_message());
  }

  switch (code) {
    case NLOPT_SUCCESS:
    case NLOPT_STOPVAL_REACHED:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED:
      if (feasible && evaluated) return finish(nlp::SolveStatus::kSuccess, words);
      if (nearly_feasible && evaluated) {
        return finish(nlp::SolveStatus::kAcceptable,
                      words + "; constraints met to " +
                          detail::format_number(result.max_constraint_violation) +
                          ", above constraint_tolerance " +
                          detail::format_number(options.constraint_tolerance));
      }
      return finish(nlp::SolveStatus::kLocallyInfeasible,
                    words + "; but the constraints are violated by " +
                        detail::format_number(result.max_constraint_violation));
    case NLOPT_ROUNDOFF_LIMITED:
      if (feasible && evaluated) {
        return finish(nlp::SolveStatus::kAcceptable, words + "; the final point is feasible");
      }
      return finish(nlp::SolveStatus::kNumericalError,
                    words + "; constraint violation " +
                        detail::format_number(result.max_constraint_violation));
    case NLOPT_MAXEVAL_REACHED:
      return finish(nlp::SolveStatus::kMaxIterations,
                    words + " after " + std::to_string(result.iterations) + " evaluations");
    case NLOPT_MAXTIME_REACHED:
      return finish(nlp::SolveStatus::kMaxTime, words);
    case NLOPT_FORCED_STOP:
      return finish(nlp::SolveStatus::kInternalError, words + ": stopped without a recorded cause");
    case NLOPT_FAILURE:
      if (!feasible) {
        return finish(nlp::SolveStatus::kLocallyInfeasible,
                      words + "; constraint violation " +
                          detail::format_number(result.max_constraint_violation));
      }
      return finish(nlp::SolveStatus::kNumericalError, words);
    case NLOPT_INVALID_ARGS:
      return finish(nlp::SolveStatus::kInvalidProblem, words);
    case NLOPT_OUT_OF_MEMORY:
      return finish(nlp::SolveStatus::kInternalError, words);
    default:
      return finish(nlp::SolveStatus::kInternalError, words);
  }
}

}  // namespace flatquad

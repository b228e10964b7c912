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

namespace flatquad {

namespace detail {

/// Everything the NLopt callbacks need, allocated once before nlopt_optimize.
class NloptBridge {
 public:
  enum class Failure { kNone, kEvaluation, kException };

  explicit NloptBridge(nlp::Problem& problem) : problem_(problem) {}

  /// Builds the translation. Returns an empty string on success, else why the problem is invalid.
  std::string setup(bool allow_equalities) {
    n_ = problem_.num_variables();
    m_ = problem_.num_constraints();
    if (n_ < 1) return "the problem has no variables";
    if (m_ < 0) return "negative number of constraints";
    x_lower_.resize(static_cast<std::size_t>(n_));
    x_upper_.resize(static_cast<std::size_t>(n_));
    g_lower_.resize(static_cast<std::size_t>(m_));
    g_upper_.resize(static_cast<std::size_t>(m_));
    problem_.bounds(x_lower_.data(), x_upper_.data(), g_lower_.data(), g_upper_.data());

    column_to_free_.assign(static_cast<std::size_t>(n_), -1);
    free_to_column_.clear();
    for (int j = 0; j < n_; ++j) {
      const double lo = x_lower_[static_cast<std::size_t>(j)];
      const double hi = x_upper_[static_cast<std::size_t>(j)];
      if (std::isnan(lo) || std::isnan(hi) || lo > hi) {
        return "variable " + problem_.variable_name(j) + " has inconsistent bounds [" +
               std::to_string(lo) + ", " + std::to_string(hi) + "]";
      }
      if (lo == hi) continue;  // fixed: eliminated
      column_to_free_[static_cast<std::size_t>(j)] = static_cast<int>(free_to_column_.size());
      free_to_column_.push_back(j);
    }
    if (free_to_column_.empty()) return "every variable is fixed by its bounds";

    equality_rows_.clear();
    inequality_rows_.clear();
    for (int i = 0; i < m_; ++i) {
      const double lo = g_lower_[static_cast<std::size_t>(i)];
      const double hi = g_upper_[static_cast<std::size_t>(i)];
      if (std::isnan(lo) || std::isnan(hi) || lo > hi) {
        return "constraint " + problem_.constraint_name(i) + " has inconsistent bounds [" +
               std::to_string(lo) + ", " + std::to_string(hi) + "]";
      }
      if (lo == hi) {
        if (!std::isfinite(lo))
          return "equality constraint " + problem_.constraint_name(i) +
                 " has an infinite right-hand side";
        equality_rows_.push_back({i, 1.0, lo});
        continue;
      }
      if (std::isfinite(hi)) inequality_rows_.push_back({i, 1.0, hi});
      if (std::isfinite(lo)) inequality_rows_.push_back({i, -1.0, lo});
    }
    if (!allow_equalities && !equality_rows_.empty()) {
      return "the algorithm handles inequality constraints only, and the problem has " +
             std::to_string(equality_rows_.size()) + " equality constraints (e.g. " +
             problem_.constraint_name(equality_rows_.front().constraint) +
             "); use slsqp or auglag_lbfgs";
    }

    // Scatter plans: Jacobian nonzero k -> positions in the dense row-major blocks.
    const nlp::Sparsity& J = problem_.jacobian_sparsity();
    std::vector<std::vector<int>> rows_as_equality(static_cast<std::size_t>(m_));
    std::vector<std::vector<int>> rows_as_inequality(static_cast<std::size_t>(m_));
    for (std::size_t r = 0; r < equality_rows_.size(); ++r) {
      rows_as_equality[static_cast<std::size_t>(equality_rows_[r].constraint)].push_back(
          static_cast<int>(r));
    }
    for (std::size_t r = 0; r < inequality_rows_.size(); ++r) {
      rows_as_inequality[static_cast<std::size_t>(inequality_rows_[r].constraint)].push_back(
          static_cast<int>(r));
    }
    const int nf = num_free();
    equality_scatter_.clear();
    inequality_scatter_.clear();
    for (int k = 0; k < J.nonzeros(); ++k) {
      const int row = J.rows[static_cast<std::size_t>(k)];
      const int col = J.cols[static_cast<std::size_t>(k)];
      if (row < 0 || row >= m_ || col < 0 || col >= n_) {
        return "Jacobian entry " + std::to_string(k) + " at (" + std::to_string(row) + ", " +
               std::to_string(col) + ") is outside the " + std::to_string(m_) + " x " +
               std::to_string(n_) + " matrix";
      }
      const int free_col = column_to_free_[static_cast<std::size_t>(col)];
      if (free_col < 0) continue;
      for (int r : rows_as_equality[static_cast<std::size_t>(row)]) {
        equality_scatter_.push_back({k, r * nf + free_col, 1.0});
      }
      for (int r : rows_as_inequality[static_cast<std::size_t>(row)]) {
        inequality_scatter_.push_back(
            {k, r * nf + free_col, inequality_rows_[static_cast<std::size_t>(r)].sign});
      }
    }

    x_full_.assign(static_cast<std::size_t>(n_), 0.0);
    for (int j = 0; j < n_; ++j) {
      if (column_to_free_[static_cast<std::size_t>(j)] < 0) {
        x_full_[static_cast<std::size_t>(j)] = x_lower_[static_cast<std::size_t>(j)];
      }
    }
    last_x_.assign(static_cast<std::size_t>(n_), 0.0);
    have_last_x_ = false;
    gradient_full_.assign(static_cast<std::size_t>(n_), 0.0);
    g_values_.assign(static_cast<std::size_t>(m_), 0.0);
    jacobian_values_.assign(static_cast<std::size_t>(J.nonzeros()), 0.0);
    return {};
  }

  int num_variables() const { return n_; }
  int num_free() const { return static_cast<int>(free_to_column_.size()); }
  int num_equalities() const { return static_cast<int>(equality_rows_.size()); }
  int num_inequalities() const { return static_cast<int>(inequality_rows_.size()); }

  /// Bounds of the free variables, +-HUGE_VAL where infinite.
  void free_bounds(std::vector<double>& lower, std::vector<double>& upper) const {
    lower.resize(free_to_column_.size());
    upper.resize(free_to_column_.size());
    for (std::size_t f = 0; f < free_to_column_.size(); ++f) {
      const auto j = static_cast<std::size_t>(free_to_column_[f]);
      lower[f] = std::isfinite(x_lower_[j]) ? x_lower_[j] : -HUGE_VAL;
      upper[f] = std::isfinite(x_upper_[j]) ? x_upper_[j] : HUGE_VAL;
    }
  }

  /// Full x -> free x, projected into the bounds (NLopt rejects a start outside them).
  void to_free(const Eigen::VectorXd& x, std::vector<double>& free) const {
    free.resize(free_to_column_.size());
    for (std::size_t f = 0; f < free_to_column_.size(); ++f) {
      const auto j = static_cast<std::size_t>(free_to_column_[f]);
      free[f] = std::min(std::max(x[static_cast<Eigen::Index>(j)], x_lower_[j]), x_upper_[j]);
    }
  }

  /// Free x -> full x (fixed variables at their bound).
  Eigen::VectorXd to_full(const double* free) const {
    Eigen::VectorXd x(n_);
    for (int j = 0; j < n_; ++j) x[j] = x_full_[static_cast<std::size_t>(j)];
    for (std::size_t f = 0; f < free_to_column_.size(); ++f) x[free_to_column_[f]] = free[f];
    return x;
  }

  void set_optimizer(nlopt_opt opt) { opt_ = opt; }
  Failure failure() const { return failure_; }
  const std::string& failure_message() const { return failure_message_; }

  // ---- C callbacks: catch everything, never allocate -----------------------------------------

  static double objective_callback(unsigned nf, const double* x, double* grad, void* data) {
    auto* self = static_cast<NloptBridge*>(data);
    try {
      return self->objective(nf, x, grad);
    } catch (const std::exception& e) {
      self->fail(Failure::kException, std::string("objective threw: ") + e.what());
    } catch (...) {
      self->fail(Failure::kException, "objective threw an unknown exception");
    }
    return HUGE_VAL;
  }

  static void equality_callback(unsigned m, double* result, unsigned nf, const double* x,
                                double* grad, void* data) {
    auto* self = static_cast<NloptBridge*>(data);
    try {
      self->constraint_block(self->equality_rows_, self->equality_scatter_, m, result, nf, x, grad,
                             "equality constraints");
      return;
    } catch (const std::exception& e) {
      self->fail(Failure::kException, std::string("constraints threw: ") + e.what());
    } catch (...) {
      self->fail(Failure::kException, "constraints threw an unknown exception");
    }
    std::fill(result, result + m, HUGE_VAL);
  }

  static void inequality_callback(unsigned m, double* result, unsigned nf, const double* x,
                                  double* grad, void* data) {
    auto* self = static_cast<NloptBridge*>(data);
    try {
      self->constraint_block(self->inequality_rows_, self->inequality_scatter_, m, result, nf, x,
                             grad, "inequality constraints");
      return;
    } catch (const std::exception& e) {
      self->fail(Failure::kException, std::string("constraints threw: ") + e.what());
    } catch (...) {
      self->fail(Failure::kException, "constraints threw an unknown exception");
    }
    std::fill(result, result + m, HUGE_VAL);
  }

 private:
  struct Row {
    int constraint;  // index into g
    double sign;     // +1: g - bound, -1: bound - g
    double bound;
  };
  struct Scatter {
    int nonzero;   // index into the Jacobian values
    int position;  // row * num_free + free column in NLopt's dense gradient
    double sign;
  };

  // Expands x into the full space; returns new_x for the Problem.
  bool load(const double* x) {
    for (std::size_t f = 0; f < free_to_column_.size(); ++f) {
      x_full_[static_cast<std::size_t>(free_to_column_[f])] = x[f];
    }
    const bool same = have_last_x_ && std::equal(x_full_.begin(), x_full_.end(), last_x_.begin());
    if (!same) {
      std::copy(x_full_.begin(), x_full_.end(), last_x_.begin());
      have_last_x_ = true;
    }
    return !same;
  }

  void fail(Failure kind, const std::string& message) {
    if (failure_ == Failure::kNone) {
      failure_ = kind;
      failure_message_ = message;
    }
    have_last_x_ = false;  // the Problem's cache may be half-updated
    if (opt_) nlopt_force_stop(opt_);
  }

  double objective(unsigned /*nf*/, const double* x, double* grad) {
    if (failure_ != Failure::kNone) return HUGE_VAL;
    const bool new_x = load(x);
    double f = 0.0;
    if (!problem_.objective(x_full_.data(), new_x, &f) || !std::isfinite(f)) {
      fail(Failure::kEvaluation, "the objective could not be evaluated (returned false or a " +
                                     std::string("non-finite value)"));
      return HUGE_VAL;
    }
    if (grad) {
      if (!problem_.gradient(x_full_.data(), false, gradient_full_.data())) {
        fail(Failure::kEvaluation, "the objective gradient could not be evaluated");
        return HUGE_VAL;
      }
      for (std::size_t k = 0; k < free_to_column_.size(); ++k) {
        const double value = gradient_full_[static_cast<std::size_t>(free_to_column_[k])];
        if (!std::isfinite(value)) {
          fail(Failure::kEvaluation, "the objective gradient is not finite in " +
                                         problem_.variable_name(free_to_column_[k]));
          return HUGE_VAL;
        }
        grad[k] = value;
      }
    }
    return f;
  }

  void constraint_block(const std::vector<Row>& rows, const std::vector<Scatter>& scatter,
                        unsigned m, double* result, unsigned nf, const double* x, double* grad,
                        const char* what) {
    if (failure_ != Failure::kNone) {
      std::fill(result, result + m, HUGE_VAL);
      return;
    }
    const bool new_x = load(x);
    if (!problem_.constraints(x_full_.data(), new_x, g_values_.data())) {
      fail(Failure::kEvaluation, std::string("the ") + what + " could not be evaluated");
      std::fill(result, result + m, HUGE_VAL);
      return;
    }
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const double g = g_values_[static_cast<std::size_t>(rows[r].constraint)];
      if (!std::isfinite(g)) {
        fail(Failure::kEvaluation,
             "constraint " + problem_.constraint_name(rows[r].constraint) + " is not finite");
        std::fill(result, result + m, HUGE_VAL);
        return;
      }
      result[r] = rows[r].sign * (g - rows[r].bound);
    }
    if (grad) {
      if (!problem_.jacobian(x_full_.data(), false, jacobian_values_.data())) {
        fail(Failure::kEvaluation,
             std::string("the Jacobian of the ") + what + " could not be evaluated");
        std::fill(result, result + m, HUGE_VAL);
        return;
      }
      std::fill(grad, grad + static_cast<std::size_t>(m) * nf, 0.0);
      for (const Scatter& s : scatter) {
        grad[s.position] += s.sign * jacobian_values_[static_cast<std::size_t>(s.nonzero)];
      }
      for (std::size_t k = 0; k < static_cast<std::size_t>(m) * nf; ++k) {
        if (!std::isfinite(grad[k])) {
          fail(Failure::kEvaluation, std::string("the Jacobian of the ") + what + " is not finite");
          std::fill(result, result + m, HUGE_VAL);
          return;
        }
      }
    }
  }

  nlp::Problem& problem_;
  nlopt_opt opt_ = nullptr;
  int n_ = 0, m_ = 0;
  std::vector<double> x_lower_, x_upper_, g_lower_, g_upper_;
  std::vector<int> column_to_free_, free_to_column_;
  std::vector<Row> equality_rows_, inequality_rows_;
  std::vector<Scatter> equality_scatter_, inequality_scatter_;
  std::vector<double> x_full_, last_x_, gradient_full_, g_values_, jacobian_values_;
  bool have_last_x_ = false;
  Failure failure_ = Failure::kNone;
  std::string failure_message_;
};

/// Owns an nlopt_opt.
class NloptHandle {
 public:
  NloptHandle(nlopt_algorithm algorithm, unsigned n) : opt_(nlopt_create(algorithm, n)) {}
  NloptHandle(const NloptHandle&) = delete;
  NloptHandle& operator=(const NloptHandle&) = delete;
  ~NloptHandle() {
    if (opt_) nlopt_destroy(opt_);
  }
  nlopt_opt get() const { return opt_; }

 private:
  nlopt_opt opt_;
};

inline std::string format_number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", v);
  return buffer;
}

inline std::string nlopt_result_words(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS:
      return "NLOPT_SUCCESS: generic success";
    case NLOPT_STOPVAL_REACHED:
      return "NLOPT_STOPVAL_REACHED: objective reached stopval";
    case NLOPT_FTOL_REACHED:
      return "NLOPT_FTOL_REACHED: objective change below ftol";
    case NLOPT_XTOL_REACHED:
      return "NLOPT_XTOL_REACHED: step below xtol";
    case NLOPT_MAXEVAL_REACHED:
      return "NLOPT_MAXEVAL_REACHED: evaluation limit reached";
    case NLOPT_MAXTIME_REACHED:
      return "NLOPT_MAXTIME_REACHED: time limit reached";
    case NLOPT_FAILURE:
      return "NLOPT_FAILURE: generic failure";
    case NLOPT_INVALID_ARGS:
      return "NLOPT_INVALID_ARGS: invalid arguments";
    case NLOPT_OUT_OF_MEMORY:
      return "NLOPT_OUT_OF_MEMORY: out of memory";
    case NLOPT_ROUNDOFF_LIMITED:
      return "NLOPT_ROUNDOFF_LIMITED: roundoff errors limited progress";
    case NLOPT_FORCED_STOP:
      return "NLOPT_FORCED_STOP: stopped by the caller";
    default:
      return "NLopt result " + std::to_string(static_cast<int>(r));
  }
}

}  // namespace detail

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
    return finish(nlp::SolveStatus::kInvalidProblem,
                  "unknown NLopt algorithm '" + name +
                      "': expected slsqp, auglag_lbfgs, auglag_slsqp, mma or ccsaq");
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

// solve_with_ipopt(): a thin Ipopt::TNLP adapter over nlp::Problem (link flatquad::ipopt).
//
// Ipopt appears in no other flatquad header. The adapter passes C-style indices, the fixed
// sparsity patterns, new_x and the lower-triangle Hessian through unchanged, catches every
// exception inside each callback (Ipopt is called from C++ but its frames must never see ours)
// and returns false instead, copies x, lambda, z_L, z_U in finalize_solution, and maps Ipopt's
// return status to nlp::SolveStatus with Ipopt's own words in SolveResult::message.
//
// Options set (docs/planner.md, "Ipopt options"):
//   tol, constr_viol_tol, max_iter            from SolverOptions
//   max_cpu_time                              SolverOptions::max_seconds (wall clock is also
//                                             enforced through intermediate_callback)
//   print_level (0 = silent), sb = yes        no banner, no console journal unless print_level > 0
//   mu_strategy, mu_oracle                    SolverOptions::ipopt_mu_strategy / _mu_oracle
//   linear_solver                             SolverOptions::ipopt_linear_solver: "auto" resolves
//                                             to "dense" (solvers/detail/ipopt_dense_kkt.hpp,
//                                             installed in Ipopt's MA27 slot) for small KKT
//                                             systems, else "mumps"
//   hessian_approximation = exact             the problem's exact Hessian
//   jac_c_constant / jac_d_constant           from
//   Problem::equality/inequality_constraints_are_linear warm_start_init_point = yes,
//   warm_start_{bound_push, bound_frac, slack_bound_push,
//     slack_bound_frac, mult_bound_push} = 1e-9, mu_init = 1e-6      when multipliers are given
//   derivative_test = second-order            when SolverOptions::derivative_test; its output is
//                                             captured into SolveResult::derivative_test_report
// No options file is read (an ipopt.opt in the working directory is ignored). Solves with MUMPS
// are serialized process-wide (see detail::mumps_mutex()); solves with the dense KKT solver and
// all other work run in parallel. Benchmarks may
// define FLATQUAD_IPOPT_EXTRA_OPTIONS(options_list) before including this header to set more
// Ipopt options (it runs after the ones above).
#pragma once

#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <exception>
#include <mutex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
// Ipopt's headers are not -Wextra clean; keep their warnings out of our builds.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#pragma GCC diagnostic pop

#include "flatquad/nlp/problem.hpp"
#include "flatquad/solvers/detail/ipopt_dense_kkt.hpp"

namespace flatquad {

namespace detail {

struct IpoptStatusWords {
  nlp::SolveStatus status;
  const char* name;
  const char* words;
};

inline IpoptStatusWords ipopt_status_words(Ipopt::ApplicationReturnStatus s) {
  using S = nlp::SolveStatus;
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return {S::kSuccess, "Solve_Succeeded", "Optimal Solution Found."};
    case Ipopt::Solved_To_Acceptable_Level:
      return {S::kAcceptable, "Solved_To_Acceptable_Level", "Solved To Acceptable Level."};
    case Ipopt::Infeasible_Problem_Detected:
      return {S::kLocallyInfeasible, "Infeasible_Problem_Detected",
              "Converged to a point of local infeasibility. Problem may be infeasible."};
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return {S::kNumericalError, "Search_Direction_Becomes_Too_Small",
              "Search Direction is becoming Too Small."};
    case Ipopt::Diverging_Iterates:
      return {S::kNumericalError, "Diverging_Iterates",
              "Iterates diverging; problem might be unbounded."};
    case Ipopt::User_Requested_Stop:
      return {S::kInternalError, "User_Requested_Stop",
              "Stopping optimization at current point as requested by user."};
    case Ipopt::Feasible_Point_Found:
      return {S::kInternalError, "Feasible_Point_Found",
              "Feasible point for square problem found."};
    case Ipopt::Maximum_Iterations_Exceeded:
      return {S::kMaxIterations, "Maximum_Iterations_Exceeded",
              "Maximum Number of Iterations Exceeded."};
    case Ipopt::Restoration_Failed:
      return {S::kRestorationFailed, "Restoration_Failed", "Restoration Phase Failed."};
    case Ipopt::Error_In_Step_Computation:
      return {S::kNumericalError, "Error_In_Step_Computation",
              "Error in step computation (regularization becomes too large?)!"};
    case Ipopt::Maximum_CpuTime_Exceeded:
      return {S::kMaxTime, "Maximum_CpuTime_Exceeded", "Maximum CPU time exceeded."};
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return {S::kNumericalError, "Not_Enough_Degrees_Of_Freedom",
              "Problem has too few degrees of freedom."};
    case Ipopt::Invalid_Problem_Definition:
      return {S::kInvalidProblem, "Invalid_Problem_Definition",
              "Problem has inconsistent variable bounds or constraint sides."};
    case Ipopt::Invalid_Option:
      return {S::kInvalidProblem, "Invalid_Option", "Invalid option encountered."};
    case Ipopt::Invalid_Number_Detected:
      return {S::kEvaluationError, "Invalid_Number_Detected",
              "Invalid number in NLP function or derivative detected."};
    case Ipopt::Unrecoverable_Exception:
      return {S::kInternalError, "Unrecoverable_Exception",
              "Some uncaught Ipopt exception encountered."};
    case Ipopt::NonIpopt_Exception_Thrown:
      return {S::kInternalError, "NonIpopt_Exception_Thrown", "Unknown Exception caught in Ipopt."};
    case Ipopt::Insufficient_Memory:
      return {S::kInternalError, "Insufficient_Memory", "Not enough memory."};
    case Ipopt::Internal_Error:
      return {S::kInternalError, "Internal_Error",
              "INTERNAL ERROR: Unknown SolverReturn value - Notify IPOPT Authors."};
  }
  return {S::kInternalError, "unknown", "unknown Ipopt return status"};
}

/// Collects everything Ipopt prints at or below its level into a string.
class StringJournal : public Ipopt::Journal {
 public:
  StringJournal(const std::string& name, Ipopt::EJournalLevel level)
      : Ipopt::Journal(name, level) {}
  std::string text;

 protected:
  void PrintImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* str) override {
    text += str;
  }
  void PrintfImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* pformat,
                  va_list ap) override {
    char buffer[1024];
    va_list copy;
    va_copy(copy, ap);
    const int len = std::vsnprintf(buffer, sizeof buffer, pformat, copy);
    va_end(copy);
    if (len < 0) return;
    if (static_cast<std::size_t>(len) < sizeof buffer) {
      text += buffer;
    } else {
      std::string big(static_cast<std::size_t>(len) + 1, '\0');
      std::vsnprintf(big.data(), big.size(), pformat, ap);
      big.resize(static_cast<std::size_t>(len));
      text += big;
    }
  }
  void FlushBufferImpl() override {}
};

/// MUMPS (the linear solver Debian's Ipopt ships) keeps Fortran module state: two
/// factorizations at once in one process abort it ("PB allocation in DMUMPS_LOAD_INIT", then
/// exit). Ipopt solves with MUMPS therefore take this lock, from before the application exists
/// to after it is destroyed.
inline std::mutex& mumps_mutex() {
  static std::mutex m;
  return m;
}

class IpoptAdapter : public Ipopt::TNLP {
 public:
  using Index = Ipopt::Index;
  using Number = Ipopt::Number;

  IpoptAdapter(nlp::Problem& problem, const nlp::WarmStart* warm, double max_seconds,
               nlp::SolveResult& result)
      : problem_(problem),
        warm_(warm),
        max_seconds_(max_seconds),
        result_(result),
        start_(std::chrono::steady_clock::now()) {}

  bool time_limit_hit() const { return time_limit_hit_; }
  bool evaluation_failed() const { return evaluation_failed_; }
  const std::string& exception_message() const { return exception_message_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    return guard([&] {
      n = problem_.num_variables();
      m = problem_.num_constraints();
      nnz_jac_g = problem_.jacobian_sparsity().nonzeros();
      nnz_h_lag = problem_.hessian_sparsity().nonzeros();
      index_style = C_STYLE;
      return true;
    });
  }

  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    return guard([&] {
      problem_.bounds(x_l, x_u, g_l, g_u);
      return true;
    });
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index m, bool init_lambda, Number* lambda) override {
    return guard([&] {
      if (init_x) {
        if (warm_ && warm_->x.size() == n) {
          for (Index j = 0; j < n; ++j) x[j] = warm_->x[j];
        } else {
          problem_.initial_point(x);
        }
      }
      if (init_z) {
        const bool have = warm_ && warm_->lower_bound_multipliers.size() == n &&
                          warm_->upper_bound_multipliers.size() == n;
        for (Index j = 0; j < n; ++j) {
          z_L[j] = have ? warm_->lower_bound_multipliers[j] : 0.0;
          z_U[j] = have ? warm_->upper_bound_multipliers[j] : 0.0;
        }
      }
      if (init_lambda) {
        const bool have = warm_ && warm_->constraint_multipliers.size() == m;
        for (Index i = 0; i < m; ++i) lambda[i] = have ? warm_->constraint_multipliers[i] : 0.0;
      }
      return true;
    });
  }

  bool eval_f(Index, const Number* x, bool new_x, Number& obj_value) override {
    return evaluation([&] {
      return problem_.objective(x, new_x, &obj_value) && finite("objective", &obj_value, 1);
    });
  }
  bool eval_grad_f(Index n, const Number* x, bool new_x, Number* grad_f) override {
    return evaluation(
        [&] { return problem_.gradient(x, new_x, grad_f) && finite("gradient", grad_f, n); });
  }
  bool eval_g(Index, const Number* x, bool new_x, Index m, Number* g) override {
    return evaluation(
        [&] { return problem_.constraints(x, new_x, g) && finite("constraints", g, m); });
  }
  bool eval_jac_g(Index, const Number* x, bool new_x, Index, Index nele_jac, Index* iRow,
                  Index* jCol, Number* values) override {
    return evaluation([&] {
      if (values == nullptr) {
        const nlp::Sparsity& s = problem_.jacobian_sparsity();
        for (Index k = 0; k < nele_jac; ++k) {
          iRow[k] = s.rows[static_cast<std::size_t>(k)];
          jCol[k] = s.cols[static_cast<std::size_t>(k)];
        }
        return true;
      }
      return problem_.jacobian(x, new_x, values) && finite("Jacobian", values, nele_jac);
    });
  }
  bool eval_h(Index, const Number* x, bool new_x, Number obj_factor, Index, const Number* lambda,
              bool, Index nele_hess, Index* iRow, Index* jCol, Number* values) override {
    return evaluation([&] {
      if (values == nullptr) {
        const nlp::Sparsity& s = problem_.hessian_sparsity();
        for (Index k = 0; k < nele_hess; ++k) {
          iRow[k] = s.rows[static_cast<std::size_t>(k)];
          jCol[k] = s.cols[static_cast<std::size_t>(k)];
        }
        return true;
      }
      return problem_.hessian(x, new_x, obj_factor, lambda, values) &&
             finite("Hessian", values, nele_hess);
    });
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda,
                         Number obj_value, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    try {
      result_.x = Eigen::Map<const Eigen::VectorXd>(x, n);
      result_.lower_bound_multipliers = Eigen::Map<const Eigen::VectorXd>(z_L, n);
      result_.upper_bound_multipliers = Eigen::Map<const Eigen::VectorXd>(z_U, n);
      result_.multipliers = lambda ? Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(lambda, m))
                                   : Eigen::VectorXd::Zero(m);
      result_.objective = obj_value;
      finalized_ = true;
    } catch (...) {
      finalized_ = false;
    }
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number,
                             Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    last_iteration_ = iter;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (elapsed > max_seconds_) {
      time_limit_hit_ = true;
      return false;
    }
    return true;
  }

  bool finalized() const { return finalized_; }
  int last_iteration() const { return last_iteration_; }

 private:
  /// A non-finite value handed to Ipopt 3.11 goes on to MUMPS, which crashes on a non-finite
  /// matrix (SEGV in dmumps_mtransw_ during the least-squares multipliers): such a value is an
  /// evaluation failure, reported with the callback's name and the entry. O(size) per call.
  bool finite(const char* what, const Number* v, Index size) {
    for (Index k = 0; k < size; ++k) {
      if (!std::isfinite(v[k])) {
        if (exception_message_.empty()) {
          exception_message_ =
              std::string("non-finite value in the ") + what + " (entry " + std::to_string(k) + ")";
        }
        return false;
      }
    }
    return true;
  }

  template <class F>
  bool guard(F&& f) {
    try {
      return f();
    } catch (const std::exception& e) {
      exception_message_ = e.what();
    } catch (...) {
      exception_message_ = "unknown exception";
    }
    return false;
  }
  template <class F>
  bool evaluation(F&& f) {
    const bool ok = guard(std::forward<F>(f));
    if (!ok) evaluation_failed_ = true;
    return ok;
  }

  nlp::Problem& problem_;
  const nlp::WarmStart* warm_;
  double max_seconds_;
  nlp::SolveResult& result_;
  std::chrono::steady_clock::time_point start_;
  bool time_limit_hit_ = false;
  bool evaluation_failed_ = false;
  bool finalized_ = false;
  int last_iteration_ = 0;
  std::string exception_message_;
};

}  // namespace detail

namespace detail {

/// Upper bound on the order of the dense part S of the KKT matrix that the dense solver
/// factors (solvers/detail/ipopt_dense_kkt.hpp): free variables plus equality rows (every
/// inequality row is eliminated with its slack).
inline int dense_kkt_order(const nlp::Problem& problem) {
  const int n = problem.num_variables(), m = problem.num_constraints();
  std::vector<double> xl(static_cast<std::size_t>(n)), xu(static_cast<std::size_t>(n));
  std::vector<double> gl(static_cast<std::size_t>(m)), gu(static_cast<std::size_t>(m));
  problem.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  int order = 0;
  for (int j = 0; j < n; ++j)
    order += xl[static_cast<std::size_t>(j)] == xu[static_cast<std::size_t>(j)] ? 0 : 1;
  for (int i = 0; i < m; ++i)
    order += gl[static_cast<std::size_t>(i)] == gu[static_cast<std::size_t>(i)] ? 1 : 0;
  return order;
}

/// The linear solver to use: SolverOptions::ipopt_linear_solver, with "auto" resolved to
/// "dense" when dense_kkt_order() is at most kAutoDenseKktOrder and to "mumps" above.
inline std::string ipopt_linear_solver_for(const nlp::Problem& problem,
                                           const nlp::SolverOptions& options) {
  if (options.ipopt_linear_solver != "auto") return options.ipopt_linear_solver;
  return kDenseKktAvailable && dense_kkt_order(problem) <= kAutoDenseKktOrder ? "dense" : "mumps";
}

}  // namespace detail

/// Solves `problem` with Ipopt. Never throws for solver failures: the status says what happened
/// and `message` gives Ipopt's words. x is the final iterate (check status before using it).
inline nlp::SolveResult solve_with_ipopt(nlp::Problem& problem, const nlp::SolverOptions& options,
                                         const nlp::WarmStart* warm = nullptr) {
  nlp::SolveResult result;
  result.solver = "ipopt";
  // Taken before the clock starts: waiting for another thread's solve counts neither towards
  // max_seconds nor towards result.seconds. Released after `app` (declared below) is destroyed.
  std::unique_lock<std::mutex> mumps_lock(detail::mumps_mutex(), std::defer_lock);
  std::string linear_solver = "mumps";
  try {
    linear_solver = detail::ipopt_linear_solver_for(problem, options);
  } catch (...) {  // (only bad_alloc can get here; MUMPS then, which needs no dense block)
  }
  result.linear_solver = linear_solver;
  if (linear_solver == "mumps") mumps_lock.lock();
  const auto start = std::chrono::steady_clock::now();
  try {
    const int n = problem.num_variables(), m = problem.num_constraints();
    if (warm && warm->x.size() != n) {
      result.status = nlp::SolveStatus::kInvalidProblem;
      result.message = "warm start: expected x of size " + std::to_string(n) + ", got " +
                       std::to_string(warm->x.size());
      return result;
    }
    const bool multipliers = warm && warm->constraint_multipliers.size() == m &&
                             warm->lower_bound_multipliers.size() == n &&
                             warm->upper_bound_multipliers.size() == n;

    Ipopt::SmartPtr<Ipopt::IpoptApplication> app =
        new Ipopt::IpoptApplication(options.print_level > 0, false);
    Ipopt::SmartPtr<Ipopt::OptionsList> o = app->Options();
    // Ipopt checks each value against its registered options and refuses bad ones without
    // failing Initialize(): the first refusal fails the solve, in words.
    std::string refused;
    const auto note = [&refused](bool accepted, const char* key, const std::string& value) {
      if (!accepted && refused.empty()) refused = std::string(key) + " = " + value;
    };
    const auto set_string = [&](const char* key, const std::string& value) {
      note(o->SetStringValue(key, value), key, value);
    };
    const auto set_number = [&](const char* key, double value) {
      note(o->SetNumericValue(key, value), key, std::to_string(value));
    };
    const auto set_integer = [&](const char* key, int value) {
      note(o->SetIntegerValue(key, value), key, std::to_string(value));
    };
    set_number("tol", options.tolerance);
    set_number("constr_viol_tol", options.constraint_tolerance);
    set_integer("max_iter", options.max_iterations);
    if (options.max_seconds > 0.0) set_number("max_cpu_time", options.max_seconds);  // (0: the
    // wall-clock check in intermediate_callback stops at once; Ipopt refuses 0)
    set_integer("print_level", options.print_level > 0 ? options.print_level : 0);
    set_string("sb", "yes");
    set_string("mu_strategy", options.ipopt_mu_strategy);
    set_string("mu_oracle", options.ipopt_mu_oracle);
    if (linear_solver == "dense") {
      const int order = detail::dense_kkt_order(problem);
      if (order > kMaxDenseKktOrder) {
        result.status = nlp::SolveStatus::kInvalidProblem;
        result.message = "Ipopt: linear solver \"dense\": " + std::to_string(order) +
                         " free variables and equality rows, more than the dense solver's limit"
                         " of " +
                         std::to_string(kMaxDenseKktOrder) + " (use \"mumps\" or \"auto\")";
        return result;
      }
      if (!install_dense_kkt_solver()) {
        result.status = nlp::SolveStatus::kInvalidProblem;
        result.message =
            "Ipopt: linear solver \"dense\" is not available with this Ipopt (no "
            "linear-solver loader, HSLLoader.h); use \"mumps\" or \"auto\"";
        return result;
      }
      set_string("linear_solver", "ma27");  // the slot the dense solver occupies
      set_string("linear_system_scaling", "none");
      set_number("ma27_la_init_factor", 1.0);  // exactly what the analysis asks for
      set_number("ma27_liw_init_factor", 1.0);
    } else {
      set_string("linear_solver", linear_solver);
    }
    set_string("hessian_approximation", "exact");
    set_string("jac_c_constant", problem.equality_constraints_are_linear() ? "yes" : "no");
    set_string("jac_d_constant", problem.inequality_constraints_are_linear() ? "yes" : "no");
    if (multipliers) {
      set_string("warm_start_init_point", "yes");
      set_number("warm_start_bound_push", 1e-9);
      set_number("warm_start_bound_frac", 1e-9);
      set_number("warm_start_slack_bound_push", 1e-9);
      set_number("warm_start_slack_bound_frac", 1e-9);
      set_number("warm_start_mult_bound_push", 1e-9);
      set_number("mu_init", 1e-6);
    }
#ifdef FLATQUAD_IPOPT_EXTRA_OPTIONS
    FLATQUAD_IPOPT_EXTRA_OPTIONS(o);  // benchmarks and experiments: more Ipopt options
#endif
    Ipopt::SmartPtr<detail::StringJournal> journal;
    if (options.derivative_test) {
      o->SetStringValue("derivative_test", "second-order");
      journal = new detail::StringJournal("flatquad-derivative-test", Ipopt::J_WARNING);
      app->Jnlst()->AddJournal(Ipopt::GetRawPtr(journal));
    }
    if (!refused.empty()) {
      result.status = nlp::SolveStatus::kInvalidProblem;
      result.message = "Ipopt: option refused: " + refused;
      return result;
    }
    std::istringstream no_options_file;
    Ipopt::ApplicationReturnStatus status = app->Initialize(no_options_file);
    if (status != Ipopt::Solve_Succeeded) {
      result.status = nlp::SolveStatus::kInvalidProblem;
      result.message = "Ipopt: initialization failed (invalid option?)";
      return result;
    }
    detail::IpoptAdapter* adapter =
        new detail::IpoptAdapter(problem, warm, options.max_seconds, result);
    Ipopt::SmartPtr<Ipopt::TNLP> tnlp = adapter;
    status = app->OptimizeTNLP(tnlp);

    const detail::IpoptStatusWords words = detail::ipopt_status_words(status);
    result.status = words.status;
    result.message = std::string("Ipopt: ") + words.name + " (" + words.words + ")";
    if (status == Ipopt::User_Requested_Stop && adapter->time_limit_hit()) {
      result.status = nlp::SolveStatus::kMaxTime;
      result.message += "; wall-clock limit of " + std::to_string(options.max_seconds) + " s";
    }
    if (!adapter->exception_message().empty() && !nlp::succeeded(result.status)) {
      result.message += "; a callback failed: " + adapter->exception_message();
    }
    if (Ipopt::IsValid(app->Statistics())) {
      result.iterations = app->Statistics()->IterationCount();
    } else {
      result.iterations = adapter->last_iteration();
    }
    if (!adapter->finalized() || result.x.size() != n) {
      // Ipopt gave up before finalize_solution (e.g. evaluation failure at the start).
      result.x.resize(n);
      if (warm) {
        result.x = warm->x;
      } else {
        problem.initial_point(result.x.data());
      }
      if (nlp::succeeded(result.status)) result.status = nlp::SolveStatus::kInternalError;
    }
    try {  // evaluations must not throw; if one does, keep Ipopt's status and words
      result.max_constraint_violation = nlp::max_violation(problem, result.x);
    } catch (...) {
      result.max_constraint_violation = nlp::kInfinity;
    }
    if (Ipopt::IsValid(journal)) result.derivative_test_report = journal->text;
  } catch (const std::exception& e) {
    result.status = nlp::SolveStatus::kInternalError;
    result.message = std::string("Ipopt adapter: ") + e.what();
  } catch (...) {
    result.status = nlp::SolveStatus::kInternalError;
    result.message = "Ipopt adapter: unknown exception";
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace flatquad

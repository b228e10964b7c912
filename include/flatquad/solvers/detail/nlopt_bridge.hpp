// The C-side of the NLopt backend (solvers/nlopt_solver.hpp): NloptBridge holds everything the
// NLopt callbacks need, allocated once before nlopt_optimize (the full-space x, constraint values
// and Jacobian values, the scatter indices of the sparse Jacobian into NLopt's dense row-major
// gradient), and its callbacks catch everything, record it and call nlopt_force_stop, so no
// exception crosses NLopt's C frames. NloptHandle owns an nlopt_opt; nlopt_result_words() names
// NLopt's results.
#pragma once

#include <algorithm>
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

}  // namespace flatquad

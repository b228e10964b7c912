// EvaluationCache: which point x an NLP's cached intermediate results belong to, and which of
// them are computed there (values, then derivatives of first or second order).
//
// Solvers call objective, gradient, constraints, Jacobian and Hessian at the same x one after
// another and say so with new_x == false (nlp::Problem). The cache trusts new_x == false only when
// x equals the cached point bit for bit, so a cache filled at another point is never served.
// Nothing allocates after construction.
#pragma once

#include <limits>
#include <vector>

namespace flatquad::nlp {

class EvaluationCache {
 public:
  explicit EvaluationCache(int num_variables = 0)
      : x_(static_cast<std::size_t>(num_variables), std::numeric_limits<double>::quiet_NaN()) {}

  /// Makes x the cached point: when it is not (new_x, or another point), every stage becomes
  /// stale. Returns true when the cache already held x.
  bool at(const double* x, bool new_x) {
    bool same = valid_ && !new_x;
    for (std::size_t j = 0; j < x_.size() && same; ++j) same = x_[j] == x[j];
    if (same) return true;
    for (std::size_t j = 0; j < x_.size(); ++j) x_[j] = x[j];
    valid_ = true;
    values_done_ = false;
    derivative_order_ = 0;
    return false;
  }

  /// Runs `compute` (returns false when the point cannot be evaluated) once per point; returns
  /// its result.
  template <class Compute>
  bool values(Compute&& compute) {
    if (!values_done_) {
      values_ok_ = compute();
      values_done_ = true;
    }
    return values_ok_;
  }

  /// Runs `compute(order)` unless derivatives of at least `order` (1 gradients, 2 Hessians too)
  /// are cached at this point; returns the result of the last computation.
  template <class Compute>
  bool derivatives(int order, Compute&& compute) {
    if (derivative_order_ < order) {
      derivatives_ok_ = compute(order);
      derivative_order_ = order;
    }
    return derivatives_ok_;
  }

 private:
  std::vector<double> x_;
  bool valid_ = false;
  bool values_done_ = false, values_ok_ = false;
  int derivative_order_ = 0;
  bool derivatives_ok_ = false;
};

}  // namespace flatquad::nlp

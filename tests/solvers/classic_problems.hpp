// Small nonlinear programs with known optima, as nlp::Problem, for testing solver adapters, and a
// decorator that injects failures.
#pragma once

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "flatquad/nlp/problem.hpp"

namespace flatquad::testing {

/// Hock-Schittkowski problem 71 (Hock & Schittkowski 1981; the Ipopt tutorial problem):
///   min x0 x3 (x0 + x1 + x2) + x2
///   s.t. x0 x1 x2 x3 >= 25,  x0^2 + x1^2 + x2^2 + x3^2 = 40,  1 <= x <= 5,  x(0) = (1, 5, 5, 1).
/// Optimum f* = 17.0140173 at x* = (1, 4.7429994, 3.8211503, 1.3794082).
class Hs071 : public nlp::Problem {
 public:
  static constexpr double kOptimum = 17.014017289134703;
  static Eigen::Vector4d optimum() { return {1.0, 4.742999643, 3.821149978, 1.379408293}; }

  /// product_lower: the right-hand side of the product constraint (25 in HS71; > 625 makes the
  /// problem infeasible within the box).
  explicit Hs071(double product_lower = 25.0) : product_lower_(product_lower) {
    jacobian_.rows = {0, 0, 0, 0, 1, 1, 1, 1};
    jacobian_.cols = {0, 1, 2, 3, 0, 1, 2, 3};
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j <= i; ++j) {
        hessian_.rows.push_back(i);
        hessian_.cols.push_back(j);
      }
    }
  }

  int num_variables() const override { return 4; }
  int num_constraints() const override { return 2; }
  void bounds(double* xl, double* xu, double* gl, double* gu) const override {
    for (int j = 0; j < 4; ++j) {
      xl[j] = 1.0;
      xu[j] = 5.0;
    }
    gl[0] = product_lower_;
    gu[0] = nlp::kInfinity;
    gl[1] = gu[1] = 40.0;
  }
  void initial_point(double* x) const override {
    x[0] = 1.0;
    x[1] = 5.0;
    x[2] = 5.0;
    x[3] = 1.0;
  }
  const nlp::Sparsity& jacobian_sparsity() const override { return jacobian_; }
  const nlp::Sparsity& hessian_sparsity() const override { return hessian_; }

  bool objective(const double* x, bool, double* f) override {
    *f = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
    return true;
  }
  bool gradient(const double* x, bool, double* g) override {
    g[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
    g[1] = x[0] * x[3];
    g[2] = x[0] * x[3] + 1.0;
    g[3] = x[0] * (x[0] + x[1] + x[2]);
    return true;
  }
  bool constraints(const double* x, bool, double* g) override {
    g[0] = x[0] * x[1] * x[2] * x[3];
    g[1] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
    return true;
  }
  bool jacobian(const double* x, bool, double* v) override {
    v[0] = x[1] * x[2] * x[3];
    v[1] = x[0] * x[2] * x[3];
    v[2] = x[0] * x[1] * x[3];
    v[3] = x[0] * x[1] * x[2];
    for (int j = 0; j < 4; ++j) v[4 + j] = 2.0 * x[j];
    return true;
  }
  bool hessian(const double* x, bool, double s, const double* l, double* v) override {
    // lower triangle, row-major: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2) (3,0) (3,1) (3,2) (3,3)
    v[0] = s * 2.0 * x[3] + l[1] * 2.0;
    v[1] = s * x[3] + l[0] * x[2] * x[3];
    v[2] = l[1] * 2.0;
    v[3] = s * x[3] + l[0] * x[1] * x[3];
    v[4] = l[0] * x[0] * x[3];
    v[5] = l[1] * 2.0;
    v[6] = s * (2.0 * x[0] + x[1] + x[2]) + l[0] * x[1] * x[2];
    v[7] = s * x[0] + l[0] * x[0] * x[2];
    v[8] = s * x[0] + l[0] * x[0] * x[1];
    v[9] = l[1] * 2.0;
    return true;
  }
  std::string constraint_name(int i) const override {
    return i == 0 ? "product x0 x1 x2 x3 >= " + std::to_string(product_lower_)
                  : "sum of squares = 40";
  }

 private:
  double product_lower_;
  nlp::Sparsity jacobian_, hessian_;
};

/// NLopt's tutorial problem, inequality constraints only:
///   min sqrt(x1)  s.t.  (a_i x0 + b_i)^3 - x1 <= 0,  (a, b) = (2, 0), (-1, 1);  x1 >= 0.
/// Optimum x* = (1/3, 8/27), f* = sqrt(8/27).
class NloptTutorial : public nlp::Problem {
 public:
  static double optimum_value() { return std::sqrt(8.0 / 27.0); }

  NloptTutorial() {
    jacobian_.rows = {0, 0, 1, 1};
    jacobian_.cols = {0, 1, 0, 1};
    hessian_.rows = {0, 1};
    hessian_.cols = {0, 1};
  }
  int num_variables() const override { return 2; }
  int num_constraints() const override { return 2; }
  void bounds(double* xl, double* xu, double* gl, double* gu) const override {
    xl[0] = -nlp::kInfinity;
    xu[0] = nlp::kInfinity;
    xl[1] = 1e-6;  // keeps sqrt differentiable
    xu[1] = nlp::kInfinity;
    gl[0] = gl[1] = -nlp::kInfinity;
    gu[0] = gu[1] = 0.0;
  }
  void initial_point(double* x) const override {
    x[0] = 1.234;
    x[1] = 5.678;
  }
  const nlp::Sparsity& jacobian_sparsity() const override { return jacobian_; }
  const nlp::Sparsity& hessian_sparsity() const override { return hessian_; }
  bool objective(const double* x, bool, double* f) override {
    *f = std::sqrt(x[1]);
    return true;
  }
  bool gradient(const double* x, bool, double* g) override {
    g[0] = 0.0;
    g[1] = 0.5 / std::sqrt(x[1]);
    return true;
  }
  bool constraints(const double* x, bool, double* g) override {
    for (int i = 0; i < 2; ++i) g[i] = std::pow(a_[i] * x[0] + b_[i], 3) - x[1];
    return true;
  }
  bool jacobian(const double* x, bool, double* v) override {
    for (int i = 0; i < 2; ++i) {
      v[2 * i] = 3.0 * a_[i] * std::pow(a_[i] * x[0] + b_[i], 2);
      v[2 * i + 1] = -1.0;
    }
    return true;
  }
  bool hessian(const double* x, bool, double s, const double* l, double* v) override {
    v[0] = 0.0;
    for (int i = 0; i < 2; ++i) v[0] += l[i] * 6.0 * a_[i] * a_[i] * (a_[i] * x[0] + b_[i]);
    v[1] = s * (-0.25) * std::pow(x[1], -1.5);
    return true;
  }

 private:
  double a_[2] = {2.0, -1.0};
  double b_[2] = {0.0, 1.0};
  nlp::Sparsity jacobian_, hessian_;
};

/// Forwards to another problem and injects a failure from evaluation number `fail_after` on
/// (counting every call): return false, return NaN, or throw. Also checks the new_x contract.
class FaultyProblem : public nlp::Problem {
 public:
  enum class Fault { kNone, kReturnFalse, kNaN, kThrow };

  FaultyProblem(nlp::Problem& inner, Fault fault, int fail_after)
      : inner_(inner), fault_(fault), fail_after_(fail_after) {
    last_x_.assign(static_cast<std::size_t>(inner.num_variables()), 0.0);
  }

  int evaluations() const { return calls_; }
  /// Calls with new_x == false whose x differed from the previous call's x.
  int new_x_violations() const { return new_x_violations_; }

  int num_variables() const override { return inner_.num_variables(); }
  int num_constraints() const override { return inner_.num_constraints(); }
  void bounds(double* a, double* b, double* c, double* d) const override {
    inner_.bounds(a, b, c, d);
  }
  void initial_point(double* x) const override { inner_.initial_point(x); }
  const nlp::Sparsity& jacobian_sparsity() const override { return inner_.jacobian_sparsity(); }
  const nlp::Sparsity& hessian_sparsity() const override { return inner_.hessian_sparsity(); }

  bool objective(const double* x, bool new_x, double* f) override {
    if (!enter(x, new_x)) return false;
    const bool ok = inner_.objective(x, new_x, f);
    if (poison()) *f = std::numeric_limits<double>::quiet_NaN();
    return ok;
  }
  bool gradient(const double* x, bool new_x, double* g) override {
    if (!enter(x, new_x)) return false;
    const bool ok = inner_.gradient(x, new_x, g);
    if (poison()) g[0] = std::numeric_limits<double>::quiet_NaN();
    return ok;
  }
  bool constraints(const double* x, bool new_x, double* g) override {
    if (!enter(x, new_x)) return false;
    const bool ok = inner_.constraints(x, new_x, g);
    if (poison() && num_constraints() > 0) g[0] = std::numeric_limits<double>::quiet_NaN();
    return ok;
  }
  bool jacobian(const double* x, bool new_x, double* v) override {
    if (!enter(x, new_x)) return false;
    return inner_.jacobian(x, new_x, v);
  }
  bool hessian(const double* x, bool new_x, double s, const double* l, double* v) override {
    if (!enter(x, new_x)) return false;
    return inner_.hessian(x, new_x, s, l, v);
  }

 private:
  bool failing() const { return fault_ != Fault::kNone && calls_ > fail_after_; }
  bool poison() const { return failing() && fault_ == Fault::kNaN; }
  bool enter(const double* x, bool new_x) {
    ++calls_;
    const auto n = last_x_.size();
    if (!new_x) {
      if (!have_x_) ++new_x_violations_;
      for (std::size_t j = 0; j < n; ++j) {
        if (x[j] != last_x_[j]) {
          ++new_x_violations_;
          break;
        }
      }
    }
    for (std::size_t j = 0; j < n; ++j) last_x_[j] = x[j];
    have_x_ = true;
    if (failing() && fault_ == Fault::kThrow) throw std::runtime_error("injected fault");
    return !(failing() && fault_ == Fault::kReturnFalse);
  }

  nlp::Problem& inner_;
  Fault fault_;
  int fail_after_;
  int calls_ = 0;
  int new_x_violations_ = 0;
  bool have_x_ = false;
  std::vector<double> last_x_;
};

}  // namespace flatquad::testing

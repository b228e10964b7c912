// A two-variable NLP with a known KKT point, for the solver adapters' tests, with faults that
// can be injected into any callback.
//
//   minimize (x0 - 1)^2 + (x1 - 2)^2  s.t.  x0^2 + x1^2 <= 1            (DiskProblem())
//     optimum (1, 2) / sqrt(5), multiplier sqrt(5) - 1 (KKT: 2 (x - c) + 2 lambda x = 0)
//   ... and x1 - x0 = 0.5                                                (DiskProblem(true))
//     optimum on the circle and the line: x0 = (sqrt(7) - 1) / 4, x1 = x0 + 0.5
#pragma once

#include <limits>
#include <stdexcept>
#include <string>

#include "flatquad/nlp/problem.hpp"

namespace flatquad::testing {

enum class Callback { kObjective, kGradient, kConstraints, kJacobian, kHessian };
enum class Fault { kNone, kNaN, kInfinity, kReturnFalse, kThrowStd, kThrowInt };

inline const char* name(Callback c) {
  switch (c) {
    case Callback::kObjective:
      return "objective";
    case Callback::kGradient:
      return "gradient";
    case Callback::kConstraints:
      return "constraints";
    case Callback::kJacobian:
      return "jacobian";
    case Callback::kHessian:
      return "hessian";
  }
  return "?";
}

inline const char* name(Fault f) {
  switch (f) {
    case Fault::kNone:
      return "none";
    case Fault::kNaN:
      return "NaN";
    case Fault::kInfinity:
      return "inf";
    case Fault::kReturnFalse:
      return "false";
    case Fault::kThrowStd:
      return "std::exception";
    case Fault::kThrowInt:
      return "int";
  }
  return "?";
}

class DiskProblem final : public nlp::Problem {
 public:
  explicit DiskProblem(bool with_line = false) : line_(with_line) {
    if (line_) {
      jacobian_ = {{0, 0, 1, 1}, {0, 1, 0, 1}};
    } else {
      jacobian_ = {{0, 0}, {0, 1}};
    }
  }

  /// From call `from` of `callback` on (counting that callback's calls only), it fails by
  /// `fault`: a NaN or infinity returned as valid, false returned, or an exception thrown
  /// (std::runtime_error "injected fault in the <callback>", or an int).
  void inject(Callback callback, Fault fault, int from = 1) {
    callback_ = callback, fault_ = fault, from_ = from;
  }
  bool fault_triggered() const { return triggered_; }

  int num_variables() const override { return 2; }
  int num_constraints() const override { return line_ ? 2 : 1; }
  void bounds(double* xl, double* xu, double* gl, double* gu) const override {
    xl[0] = xl[1] = -10.0;
    xu[0] = xu[1] = 10.0;
    gl[0] = -nlp::kInfinity;
    gu[0] = 1.0;
    if (line_) gl[1] = gu[1] = 0.5;
  }
  void initial_point(double* x) const override { x[0] = x[1] = line_ ? 0.1 : 0.0; }
  const nlp::Sparsity& jacobian_sparsity() const override { return jacobian_; }
  const nlp::Sparsity& hessian_sparsity() const override { return hessian_; }

  bool objective(const double* x, bool, double* f) override {
    *f = (x[0] - 1) * (x[0] - 1) + (x[1] - 2) * (x[1] - 2);
    return outcome(Callback::kObjective, f, 1);
  }
  bool gradient(const double* x, bool, double* g) override {
    g[0] = 2 * (x[0] - 1);
    g[1] = 2 * (x[1] - 2);
    return outcome(Callback::kGradient, g, 2);
  }
  bool constraints(const double* x, bool, double* g) override {
    g[0] = x[0] * x[0] + x[1] * x[1];
    if (line_) g[1] = x[1] - x[0];
    return outcome(Callback::kConstraints, g, num_constraints());
  }
  bool jacobian(const double* x, bool, double* v) override {
    v[0] = 2 * x[0];
    v[1] = 2 * x[1];
    if (line_) v[2] = -1.0, v[3] = 1.0;
    return outcome(Callback::kJacobian, v, jacobian_.nonzeros());
  }
  bool hessian(const double*, bool, double sigma, const double* lambda, double* v) override {
    v[0] = 2 * sigma + 2 * lambda[0];
    v[1] = 2 * sigma + 2 * lambda[0];
    return outcome(Callback::kHessian, v, 2);
  }

 private:
  bool outcome(Callback c, double* values, int size) {
    if (c != callback_ || fault_ == Fault::kNone || ++calls_ < from_) return true;
    triggered_ = true;
    switch (fault_) {
      case Fault::kNaN:
        values[size - 1] = std::numeric_limits<double>::quiet_NaN();
        return true;
      case Fault::kInfinity:
        values[0] = std::numeric_limits<double>::infinity();
        return true;
      case Fault::kReturnFalse:
        return false;
      case Fault::kThrowStd:
        throw std::runtime_error("injected fault in the " + std::string(name(c)));
      case Fault::kThrowInt:
        throw 42;
      case Fault::kNone:
        break;
    }
    return true;
  }

  bool line_;
  Callback callback_ = Callback::kObjective;
  Fault fault_ = Fault::kNone;
  int from_ = 1;
  int calls_ = 0;
  bool triggered_ = false;
  nlp::Sparsity jacobian_;
  nlp::Sparsity hessian_{{0, 1}, {0, 1}};
};

}  // namespace flatquad::testing

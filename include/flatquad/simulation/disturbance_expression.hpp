// External disturbances d(t) of the uncertain plant (paper eqs. (63)-(67), (119)-(120)) written
// as muParser expressions of time, e.g. "cos(2*t)+1" or "0.01*(10+5*sin(2*pi*t))".
//
// Variables: t [s]; constants: pi, e (and muParser's _pi, _e). Every muParser built-in function
// (sin, cos, tan, exp, log, sqrt, abs, sign, min, max, ...) is available. An unknown variable or a
// syntax error gives an Error naming the expression and what is wrong. d_x, d_y, d_z are forces
// [N]; d_theta, d_phi enter (66)-(67) like the torque inputs scaled by l/I (ERRATA item 25).
//
// Needs the flatquad::muparser target. Each object owns its parsers; copies re-parse, so copies
// can be evaluated from different threads. Evaluation is not noexcept-safe for concurrent use of
// one object.
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#pragma once

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <utility>

#include <muParser.h>

#include "flatquad/core/error.hpp"
#include "flatquad/model/quadrotor_model.hpp"

namespace flatquad {

/// One scalar expression f(t).
class DisturbanceExpression {
 public:
  /// Parses `expression`; `name` (e.g. "disturbances.x") is used in error messages. Throws Error
  /// on a syntax error, an unknown variable, or an empty expression.
  explicit DisturbanceExpression(std::string expression, std::string name = "disturbance")
      : expression_(std::move(expression)), name_(std::move(name)) {
    parse();
  }
  DisturbanceExpression(const DisturbanceExpression& other)
      : expression_(other.expression_), name_(other.name_) {
    parse();
  }
  DisturbanceExpression& operator=(const DisturbanceExpression& other) {
    if (this != &other) {
      expression_ = other.expression_;
      name_ = other.name_;
      parse();
    }
    return *this;
  }

  const std::string& expression() const { return expression_; }
  const std::string& name() const { return name_; }

  /// f(t). Throws Error if muParser fails at evaluation time (it does not for a parsed
  /// expression of the allowed variables).
  double operator()(double t) const {
    *time_ = t;
    try {
      return parser_->Eval();
    } catch (const mu::Parser::exception_type& e) {
      throw Error(name_ + ": cannot evaluate \"" + expression_ + "\" at t = " + std::to_string(t) +
                  ": " + e.GetMsg());
    }
  }

 private:
  void parse() {
    const bool blank = expression_.find_first_not_of(" \t\r\n") == std::string::npos;
    require(!blank,
            name_ + ": expected an expression of t (e.g. \"cos(2*t)+1\"), got an empty one: \"" +
                expression_ + "\"");
    parser_ = std::make_unique<mu::Parser>();
    time_ = std::make_unique<double>(0.0);
    try {
      parser_->DefineVar("t", time_.get());
      parser_->DefineConst("pi", 3.14159265358979323846);
      parser_->DefineConst("e", 2.71828182845904523536);
      parser_->SetExpr(expression_);
      // Compiles the expression: syntax errors and unknown names surface here.
      (void)parser_->Eval();
      for (const auto& used : parser_->GetUsedVar()) {
        require(used.first == "t", name_ + ": unknown variable \"" + used.first + "\" in \"" +
                                       expression_ + "\" (only t, pi and e are defined)");
      }
    } catch (const mu::Parser::exception_type& e) {
      std::string what = e.GetMsg();
      if (e.GetCode() == mu::ecUNASSIGNABLE_TOKEN) {
        what =
            "unknown variable or function \"" + e.GetToken() + "\" (only t, pi and e are defined)";
      }
      throw Error(name_ + ": invalid expression \"" + expression_ + "\": " + what);
    }
  }

  std::string expression_;
  std::string name_;
  std::unique_ptr<double> time_;  // muParser keeps a pointer to the variable: keep it stable
  std::unique_ptr<mu::Parser> parser_;
};

/// The five disturbances (d_x, d_y, d_z, d_theta, d_phi)(t) of (63)-(67), usable as
/// PlantOptions::disturbance.
class DisturbanceFunction {
 public:
  /// Expressions in the order x, y, z, theta, phi; "0" for none. Throws Error naming the axis.
  explicit DisturbanceFunction(const std::array<std::string, 5>& expressions)
      : axes_{DisturbanceExpression(expressions[0], "disturbances.x"),
              DisturbanceExpression(expressions[1], "disturbances.y"),
              DisturbanceExpression(expressions[2], "disturbances.z"),
              DisturbanceExpression(expressions[3], "disturbances.theta"),
              DisturbanceExpression(expressions[4], "disturbances.phi")} {}

  Disturbance operator()(double t) const {
    Disturbance d;
    for (int i = 0; i < 5; ++i) d[i] = axes_[static_cast<std::size_t>(i)](t);
    return d;
  }

  const DisturbanceExpression& axis(int i) const { return axes_[static_cast<std::size_t>(i)]; }

 private:
  std::array<DisturbanceExpression, 5> axes_;
};

}  // namespace flatquad

// External disturbances d(t) of the uncertain plant (paper eqs. (63)-(67), (119)-(120)) written
// as muParser expressions of time, e.g. "cos(2*t)+1" or "0.01*(10+5*sin(2*pi*t))".
//
// Variables: t [s]; constants: pi, e (and muParser's _pi, _e), and optionally named constants of
// the caller's (ExpressionConstants: a Monte Carlo campaign's random parameters, e.g. A, w, p in
// "A*cos(w*t + p)"). Every muParser built-in function (sin, cos, tan, exp, log, sqrt, abs, sign,
// min, max, ...) is available. An unknown variable or a syntax error gives an Error naming the
// expression and what is wrong. d_x, d_y, d_z are forces
// [N]; d_theta, d_phi enter (66)-(67) like the torque inputs scaled by l/I (ERRATA item 25).
//
// Needs the flatquad::muparser target. Each object owns its parsers; copies re-parse, so copies
// can be evaluated from different threads. Evaluation is not noexcept-safe for concurrent use of
// one object.
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#pragma once

#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <muParser.h>

#include "flatquad/core/error.hpp"
#include "flatquad/model/quadrotor_model.hpp"

namespace flatquad {

/// A named constant an expression may use besides t, pi and e.
struct ExpressionConstant {
  std::string name;
  double value = 0.0;
};
using ExpressionConstants = std::vector<ExpressionConstant>;

/// Why `name` cannot name an ExpressionConstant, or "" when it can: it must be a muParser name
/// (a letter or '_', then letters, digits, '_') and must not shadow t, pi, e or a muParser
/// built-in (its functions sin, cos, ..., and its constants _pi, _e).
inline std::string constant_name_problem(const std::string& name) {
  if (name.empty()) return "expected a name, got an empty one";
  const auto letter = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
  };
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  if (!letter(name[0])) {
    return "expected a name that starts with a letter or '_', got \"" + name + "\"";
  }
  for (const char c : name) {
    if (!letter(c) && !digit(c)) {
      return "expected a name of letters, digits and '_', got \"" + name + "\"";
    }
  }
  if (name == "t" || name == "pi" || name == "e") {
    return "\"" + name + "\" shadows the expressions' own " +
           (name == "t" ? std::string("variable t (time)") : "constant " + name);
  }
  // muParser's own names, read once from a parser (true: a function, false: a constant).
  static const std::map<std::string, bool> builtins = [] {
    const mu::Parser p;
    std::map<std::string, bool> names;
    for (const auto& f : p.GetFunDef()) names.emplace(f.first, true);
    for (const auto& c : p.GetConst()) names.emplace(c.first, false);
    return names;
  }();
  const auto it = builtins.find(name);
  if (it == builtins.end()) return "";
  return "\"" + name + "\" shadows muParser's built-in " +
         (it->second ? "function " + name + "()" : "constant " + name);
}

/// One scalar expression f(t).
class DisturbanceExpression {
 public:
  /// Parses `expression`; `name` (e.g. "disturbances.x") is used in error messages. Throws Error
  /// on a syntax error, an unknown variable, or an empty expression.
  explicit DisturbanceExpression(std::string expression, std::string name = "disturbance")
      : expression_(std::move(expression)), name_(std::move(name)) {
    parse();
  }
  /// The same with named constants the expression may use (names checked by
  /// constant_name_problem(); a bad or repeated name throws Error).
  DisturbanceExpression(std::string expression, std::string name, ExpressionConstants constants)
      : expression_(std::move(expression)),
        name_(std::move(name)),
        constants_(std::move(constants)) {
    parse();
  }
  DisturbanceExpression(const DisturbanceExpression& other)
      : expression_(other.expression_), name_(other.name_), constants_(other.constants_) {
    parse();
  }
  DisturbanceExpression& operator=(const DisturbanceExpression& other) {
    if (this != &other) {
      expression_ = other.expression_;
      name_ = other.name_;
      constants_ = other.constants_;
      parse();
    }
    return *this;
  }

  const std::string& expression() const { return expression_; }
  const std::string& name() const { return name_; }
  const ExpressionConstants& constants() const { return constants_; }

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
    for (std::size_t i = 0; i < constants_.size(); ++i) {
      const std::string& c = constants_[i].name;
      const std::string problem = constant_name_problem(c);
      require(problem.empty(), name_ + ": constant name: " + problem);
      for (std::size_t j = 0; j < i; ++j) {
        require(constants_[j].name != c, name_ + ": constant \"" + c + "\" defined twice");
      }
      require(std::isfinite(constants_[i].value), name_ + ": constant \"" + c +
                                                      "\" must be finite, got " +
                                                      std::to_string(constants_[i].value));
    }
    // "t, pi and e", or "t, pi, e and A, w" with constants.
    std::string defined = "t, pi and e";
    if (!constants_.empty()) {
      defined = "t, pi, e and ";
      for (std::size_t i = 0; i < constants_.size(); ++i) {
        if (i > 0) defined += i + 1 == constants_.size() ? " and " : ", ";
        defined += constants_[i].name;
      }
    }
    parser_ = std::make_unique<mu::Parser>();
    time_ = std::make_unique<double>(0.0);
    try {
      parser_->DefineVar("t", time_.get());
      parser_->DefineConst("pi", 3.14159265358979323846);
      parser_->DefineConst("e", 2.71828182845904523536);
      for (const auto& c : constants_) parser_->DefineConst(c.name, c.value);
      parser_->SetExpr(expression_);
      // Compiles the expression: syntax errors and unknown names surface here.
      (void)parser_->Eval();
      for (const auto& used : parser_->GetUsedVar()) {
        require(used.first == "t", name_ + ": unknown variable \"" + used.first + "\" in \"" +
                                       expression_ + "\" (only " + defined + " are defined)");
      }
    } catch (const mu::Parser::exception_type& e) {
      std::string what = e.GetMsg();
      if (e.GetCode() == mu::ecUNASSIGNABLE_TOKEN) {
        what = "unknown variable or function \"" + e.GetToken() + "\" (only " + defined +
               " are defined)";
      }
      throw Error(name_ + ": invalid expression \"" + expression_ + "\": " + what);
    }
  }

  std::string expression_;
  std::string name_;
  ExpressionConstants constants_;
  std::unique_ptr<double> time_;  // muParser keeps a pointer to the variable: keep it stable
  std::unique_ptr<mu::Parser> parser_;
};

/// The five disturbances (d_x, d_y, d_z, d_theta, d_phi)(t) of (63)-(67), usable as
/// PlantOptions::disturbance.
class DisturbanceFunction {
 public:
  /// Expressions in the order x, y, z, theta, phi; "0" for none; `constants` are defined in all
  /// five. Throws Error naming the axis.
  explicit DisturbanceFunction(const std::array<std::string, 5>& expressions,
                               const ExpressionConstants& constants = {})
      : axes_{DisturbanceExpression(expressions[0], "disturbances.x", constants),
              DisturbanceExpression(expressions[1], "disturbances.y", constants),
              DisturbanceExpression(expressions[2], "disturbances.z", constants),
              DisturbanceExpression(expressions[3], "disturbances.theta", constants),
              DisturbanceExpression(expressions[4], "disturbances.phi", constants)} {}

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

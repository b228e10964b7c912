// Disturbance expressions (muParser): values against closed forms, clear errors for bad input,
// independent copies, and use as the plant's disturbance function.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "flatquad/simulation/disturbance_expression.hpp"
#include "flatquad/simulation/plant_options.hpp"

namespace {

using namespace flatquad;
const double kPi = 3.14159265358979323846;

TEST(DisturbanceExpression, PaperExpressionsEvaluateToTheirClosedForms) {
  const DisturbanceExpression sim1("cos(2*t)+1");
  const DisturbanceExpression wind("0.01*(10+5*sin(2*pi*t))");
  const DisturbanceExpression misc("max(0, t - 1)^2 + abs(-3) + exp(-t) * e");
  for (double t : {0.0, 0.1, 0.25, 1.0, 2.5, 4.99}) {
    EXPECT_NEAR(sim1(t), std::cos(2 * t) + 1, 1e-15);
    EXPECT_NEAR(wind(t), 0.01 * (10 + 5 * std::sin(2 * kPi * t)), 1e-15);
    EXPECT_NEAR(misc(t), std::pow(std::max(0.0, t - 1), 2) + 3 + std::exp(-t) * std::exp(1.0),
                1e-13);
  }
  const DisturbanceExpression constant("0");
  EXPECT_EQ(constant(3.0), 0.0);
}

void expect_error(const std::string& expression, const std::string& must_contain) {
  try {
    DisturbanceExpression bad(expression, "disturbances.z");
    FAIL() << "expected Error for '" << expression << "'";
  } catch (const Error& e) {
    const std::string what = e.what();
    ::testing::Test::RecordProperty("message: " + expression, what);
    EXPECT_NE(what.find("disturbances.z"), std::string::npos) << what;
    if (!expression.empty()) {
      EXPECT_NE(what.find(expression), std::string::npos) << what;
    }
    EXPECT_NE(what.find(must_contain), std::string::npos) << what;
  }
}

TEST(DisturbanceExpression, InvalidExpressionsGiveClearErrors) {
  expect_error("cos(2*x)+1", "\"x\"");  // unknown variable, named
  expect_error("cos(2*t", "");          // syntax: missing parenthesis
  expect_error("2*t +* 3", "");         // syntax
  expect_error("foo(t)", "foo");        // unknown function
  expect_error("", "empty");
  expect_error("   ", "empty");
  expect_error("t t", "");
}

TEST(DisturbanceExpression, CopiesAreIndependentAndFiveAxesFormAPlantDisturbance) {
  DisturbanceExpression a("t*t");
  DisturbanceExpression b = a;  // re-parsed: its own variable
  EXPECT_EQ(a(3.0), 9.0);
  EXPECT_EQ(b(2.0), 4.0);
  EXPECT_EQ(a(3.0), 9.0);
  b = DisturbanceExpression("2*t");
  EXPECT_EQ(b(2.0), 4.0);

  const DisturbanceFunction d(
      {"cos(2*t)+1", "cos(2*t)+1", "cos(2*t)+1", "0", "0.1*(10+5*sin(2*pi*t))"});
  PlantOptions plant;
  plant.disturbance = d;  // usable as PlantOptions::disturbance
  const Disturbance v = plant.disturbance(0.3);
  EXPECT_NEAR(v[0], std::cos(0.6) + 1, 1e-15);
  EXPECT_NEAR(v[2], std::cos(0.6) + 1, 1e-15);
  EXPECT_EQ(v[3], 0.0);
  EXPECT_NEAR(v[4], 0.1 * (10 + 5 * std::sin(2 * kPi * 0.3)), 1e-15);
  try {
    DisturbanceFunction bad({"0", "0", "0", "sin(q)", "0"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("disturbances.theta"), std::string::npos) << e.what();
  }
}

TEST(DisturbanceExpression, NamedConstantsEvaluateAsTheirValues) {
  const ExpressionConstants c{{"A", 1.25}, {"w", 2.5}, {"phase_0", -0.3}};
  const DisturbanceExpression d("A*cos(w*t + phase_0) + A", "disturbances.x", c);
  for (double t : {0.0, 0.4, 1.7, 4.9}) {
    EXPECT_NEAR(d(t), 1.25 * std::cos(2.5 * t - 0.3) + 1.25, 1e-14);
  }
  const DisturbanceExpression copy = d;  // copies keep the constants
  EXPECT_EQ(copy(1.7), d(1.7));
  EXPECT_EQ(copy.constants().size(), 3u);
  const DisturbanceFunction f({"A", "w*t", "0", "0", "phase_0"}, c);
  EXPECT_EQ(f(2.0)[0], 1.25);
  EXPECT_EQ(f(2.0)[1], 5.0);
  EXPECT_EQ(f(2.0)[4], -0.3);
  // An unknown name lists the constants among what is defined.
  try {
    DisturbanceExpression bad("A*B", "disturbances.y", c);
    FAIL();
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("\"B\""), std::string::npos) << what;
    EXPECT_NE(what.find("t, pi, e and A, w and phase_0"), std::string::npos) << what;
  }
}

TEST(DisturbanceExpression, ConstantNamesMustNotShadowTimeConstantsOrBuiltins) {
  for (const char* name : {"t", "pi", "e", "sin", "exp", "max", "_pi", "_e"}) {
    EXPECT_NE(constant_name_problem(name), "") << name;
    EXPECT_NE(constant_name_problem(name).find("shadows"), std::string::npos) << name;
    EXPECT_THROW(DisturbanceExpression("t", "disturbances.x", {{name, 1.0}}), Error) << name;
  }
  for (const char* name : {"", "1a", "a-b", "a b", "\xc3\xa9"}) {
    EXPECT_NE(constant_name_problem(name), "") << name;
  }
  for (const char* name : {"A", "w", "phi0", "_x", "tt", "pie", "sine"}) {
    EXPECT_EQ(constant_name_problem(name), "") << name;
  }
  EXPECT_THROW(DisturbanceExpression("A", "d", {{"A", 1.0}, {"A", 2.0}}), Error);  // twice
  EXPECT_THROW(DisturbanceExpression("A", "d", {{"A", std::nan("")}}), Error);     // not finite
}

}  // namespace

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

}  // namespace

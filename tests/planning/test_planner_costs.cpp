// The three costs against independent references: minimum jerk and minimum snap in the convex
// case against their analytic optima, minimum time against physical bounds and the vehicle
// limits on a dense sampling, minimum effort against an independent integral and a doubled
// quadrature.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "flatquad/flatness/flatness_map.hpp"
#include "flatquad/planning/planner.hpp"
#include "paper_scenarios.hpp"

namespace {

using namespace flatquad;
namespace fqt = flatquad::testing;

// One-axis motion x0 -> x0 + delta over T, no obstacles, no box.
PlanningProblem one_axis_problem(double delta, double T, const SplineSpec& spline) {
  PlanningProblem p;
  p.name = "one-axis";
  p.horizon.duration = T;
  p.spline = spline;
  p.collocation.points = 9;
  p.start.position = {1.0, 2.0, 3.0};
  p.goal.position = {1.0 + delta, 2.0, 3.0};
  p.solver.tolerance = 1e-10;
  return p;
}

double max_deviation(const FlatTrajectory& traj, const PlanningProblem& p,
                     double (*profile)(double)) {
  const double delta = p.goal.position[0] - p.start.position[0];
  double worst = 0.0;
  for (int k = 0; k <= 400; ++k) {
    const double s = k / 400.0;
    const Eigen::Vector3d q = traj.jet<0>(p.t0 + s * p.horizon.duration).col(0);
    const Eigen::Vector3d expected = p.start.position + Eigen::Vector3d(delta * profile(s), 0, 0);
    worst = std::max(worst, (q - expected).cwiseAbs().maxCoeff());
  }
  return worst;
}

double quintic(double s) { return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s); }
double septic(double s) {
  const double s4 = s * s * s * s;
  return s4 * (35.0 - 84.0 * s + 70.0 * s * s - 20.0 * s * s * s);
}

TEST(ConvexCase, MinimumJerkAlongOneAxisIsTheQuintic) {
  // x(t) = x0 + delta (10 s^3 - 15 s^4 + 6 s^5) minimizes the jerk integral with x, x', x''
  // fixed at both ends. Its jerk at the ends is 60 delta / T^3, and the exact boundary
  // conditions (B4) tie x''' to the pitch rate (x''' = g theta' at rest): the quintic is the
  // optimum when the boundary states carry that pitch rate. (At theta' = 0 the jerk must vanish
  // at the ends and the optimum is no longer a polynomial of degree 5.)
  const double delta = 4.0, T = 3.0, g = 9.81;
  for (const SplineSpec& spline :
       {SplineSpec{1, 8, 7}, SplineSpec{1, 12, 11}, SplineSpec{3, 8, 6}}) {
    PlanningProblem p = one_axis_problem(delta, T, spline);
    p.cost = CostSpec{CostKind::kMinDerivative, 3, {4, 1, 1}, 24};
    p.start.pitch_rate = p.goal.pitch_rate = 60.0 * delta / (g * T * T * T);
    const PlanResult r = plan(p);
    ASSERT_EQ(r.status, PlanStatus::kVerified) << r.message;
    EXPECT_LT(max_deviation(r.trajectory.bspline(), p, quintic), 1e-8 * delta) << spline.intervals;
    EXPECT_NEAR(r.objective, 720.0 * delta * delta / std::pow(T, 5), 1e-8 * r.objective);
  }
}

TEST(ConvexCase, MinimumSnapRestToRestIsTheSeptic) {
  // At rest at both ends (x, x', x'', x''' = 0 there, i.e. level and not rotating) the minimum
  // snap motion is delta (35 s^4 - 84 s^5 + 70 s^6 - 20 s^7) (Euler-Lagrange: x^(8) = 0).
  const double delta = -2.5, T = 4.0;
  for (const SplineSpec& spline :
       {SplineSpec{1, 8, 7}, SplineSpec{1, 12, 11}, SplineSpec{2, 9, 8}}) {
    PlanningProblem p = one_axis_problem(delta, T, spline);
    p.cost = CostSpec{CostKind::kMinDerivative, 4, {4, 1, 1}, 24};
    const PlanResult r = plan(p);
    ASSERT_EQ(r.status, PlanStatus::kVerified) << r.message;
    EXPECT_LT(max_deviation(r.trajectory.bspline(), p, septic), 1e-8 * std::abs(delta));
    // int_0^1 (p'''')^2 ds by a 2000-point Simpson rule of the closed form p''''
    double integral = 0.0;
    for (int k = 0; k <= 2000; ++k) {
      const double s = k / 2000.0;
      const double d4 = 840.0 - 10080.0 * s + 25200.0 * s * s - 16800.0 * s * s * s;
      integral += ((k == 0 || k == 2000) ? 1.0 : (k % 2 ? 4.0 : 2.0)) * d4 * d4;
    }
    integral /= 3.0 * 2000.0;
    EXPECT_NEAR(r.objective, integral * delta * delta / std::pow(T, 7), 1e-7 * r.objective);
  }
}

TEST(MinimumTime, SolvesAndRespectsTheVehicleLimitsEverywhere) {
  const PlanningProblem p = fqt::paper_simulation_2_min_time();
  const PlanResult r = plan(p);
  ASSERT_EQ(r.status, PlanStatus::kVerified) << r.message;
  EXPECT_DOUBLE_EQ(r.objective, r.horizon);
  // A lower bound independent of the planner: with |u1| <= 10 N the horizontal acceleration is
  // at most sqrt((u1/M)^2 - g^2); covering the 12.08 m from rest to rest takes at least
  // 2 sqrt(d / a).
  const double a = std::sqrt(std::pow(10.0 / p.vehicle.mass, 2) - std::pow(p.vehicle.gravity, 2));
  const double d = (p.goal.position - p.start.position).norm();
  EXPECT_GT(r.horizon, 2.0 * std::sqrt(d / a));
  EXPECT_LT(r.horizon, 5.0);  // faster than Simulation 1's fixed 5 s
  // the limits on 5000 samples, through the exact flatness map
  const FlatnessMap map(p.vehicle);
  for (int k = 0; k <= 5000; ++k) {
    const double t = r.trajectory.bspline().t0() + r.trajectory.bspline().duration() * k / 5000.0;
    const FlatStateInput s = map(r.trajectory.bspline().jet<4>(t));
    ASSERT_EQ(s.status, FlatnessStatus::kOk);
    EXPECT_LE(s.input[0], 10.0 + 1e-4) << t;
    EXPECT_LE(std::abs(s.input[1]), 0.1 + 1e-5) << t;
    EXPECT_LE(std::abs(s.input[2]), 0.1 + 1e-5) << t;
    EXPECT_LE(std::abs(s.state[state_index::kThetaDot]), 3.0 + 1e-4) << t;
    EXPECT_LE(std::abs(s.state[state_index::kPhiDot]), 3.0 + 1e-4) << t;
  }
  const FlatStateInput end = map(r.trajectory.bspline().jet<4>(r.trajectory.bspline().tf()));
  EXPECT_LT((end.state.head<6>() - (State() << 5, 0, 11, 0, 0, 0, 0, 0, 0, 0).finished().head<6>())
                .cwiseAbs()
                .maxCoeff(),
            1e-8);
}

TEST(MinimumEffort, SolvesAndIsTheIntegralOfTheExactInputs) {
  PlanningProblem p = fqt::paper_simulation_2_min_effort();
  const PlanResult r = plan(p);
  ASSERT_EQ(r.status, PlanStatus::kVerified) << r.message;
  // (118) by a 20000-point Simpson rule of the inputs from the exact flatness map
  const FlatnessMap map(p.vehicle);
  const int M = 20000;
  double integral = 0.0;
  for (int k = 0; k <= M; ++k) {
    const double t = r.trajectory.bspline().t0() + r.trajectory.bspline().duration() * k / M;
    const Input u = map(r.trajectory.bspline().jet<4>(t)).input;
    const double L = 4.0 * u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    integral += ((k == 0 || k == M) ? 1.0 : (k % 2 ? 4.0 : 2.0)) * L;
  }
  integral *= r.trajectory.bspline().duration() / (3.0 * M);
  EXPECT_NEAR(r.objective, integral, 1e-8 * integral);

  // Doubling the Gauss-Legendre points per knot interval does not move the optimum. (Same rows
  // in both NLPs: every constraint at the 25 nodes, no screening, no refinement; refinement
  // would add rows where each solution happens to violate the grid.)
  p.verify.refine = false;
  p.verify.on_violation = OnViolation::kWarn;
  PlannerOptions rows;
  rows.obstacle_screening_distance = kUnbounded;
  rows.screen_lift = false;
  const PlanResult coarse = plan(p, rows);
  p.cost.effort_quadrature_points *= 2;
  const PlanResult fine = plan(p, rows);
  ASSERT_EQ(coarse.solve.status, nlp::SolveStatus::kSuccess) << coarse.message;
  ASSERT_EQ(fine.solve.status, nlp::SolveStatus::kSuccess) << fine.message;
  EXPECT_NEAR(fine.objective, coarse.objective, 1e-6 * coarse.objective);
  double worst = 0.0;
  for (int k = 0; k <= 500; ++k) {
    const double t = 5.0 * k / 500.0;
    worst = std::max(
        worst,
        (fine.trajectory.bspline().jet<0>(t) - coarse.trajectory.bspline().jet<0>(t)).norm());
  }
  EXPECT_LT(worst, 1e-6);
}

}  // namespace

// Structure and exact derivatives of the full-state collocation NLP
// (planning/full_collocation_nlp.hpp) against finite differences and independent evaluations.
#include <cmath>
#include <limits>
#include <ostream>
#include <random>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"

#include "derivative_check.hpp"
#include "flatquad/model/quadrotor_model.hpp"
#include "flatquad/planning/full_collocation/full_collocation_nlp.hpp"
#include "paper_scenarios.hpp"

namespace flatquad {
namespace {

// A point near the straight-line guess, perturbed so that no term is at a special value.
Eigen::VectorXd perturbed_start(const FullCollocationNlp& nlp, unsigned seed, double scale = 0.05) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd x = nlp.start_point();
  for (int j = 0; j < x.size(); ++j) x[j] += scale * u(rng) * (1.0 + std::abs(x[j]));
  if (nlp.free_horizon()) x[nlp.horizon_variable()] = 4.3;
  return x;
}

Eigen::VectorXd random_multipliers(int m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd l(m);
  for (int i = 0; i < m; ++i) l[i] = u(rng);
  return l;
}

struct Case {
  std::string name;
  PlanningProblem problem;
  int nodes;
  std::vector<FullCollocationSite> sites = {};
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

// Obstacles whose level sets stay O(1..1e3) over the box, so finite differences are accurate
// everywhere (the paper's exponent-10 blocks reach 1e9 far away, where FD is rounding noise).
PlanningProblem well_scaled_problem() {
  PlanningProblem p = testing::paper_simulation_1();
  p.obstacles = {
      testing::make_obstacle("ellipsoid", {2.5, 5.0, 0.5}, {1.5, 2.0, 3.0}, {2, 2, 4}),
      testing::make_obstacle("rounded box", {3.5, 8.0, -0.5}, {1.0, 1.5, 2.0}, {2, 4, 2})};
  p.bounds.max_speed = 6.0;
  return p;
}

std::vector<Case> derivative_cases() {
  std::vector<Case> cases;
  PlanningProblem jerk = testing::paper_simulation_1();
  cases.push_back({"min_jerk_paper_sim1_25", jerk, 25});
  cases.push_back({"min_jerk_9", jerk, 9});
  PlanningProblem accel = jerk;
  accel.cost.derivative_order = 2;
  cases.push_back({"min_accel_9", accel, 9});
  PlanningProblem snap = jerk;
  snap.cost.derivative_order = 4;
  snap.bounds.max_speed = 4.0;
  cases.push_back({"min_snap_speed_9", snap, 9});
  PlanningProblem snap_free = snap;
  snap_free.horizon.free = true;
  snap_free.horizon.min = 1.0;
  snap_free.horizon.max = 10.0;
  cases.push_back({"min_snap_free_horizon_9", snap_free, 9});
  cases.push_back({"min_time_9", testing::paper_simulation_2_min_time(), 9});
  cases.push_back({"min_effort_9", testing::paper_simulation_2_min_effort(), 9});
  PlanningProblem effort_free = testing::paper_simulation_2_min_effort();
  effort_free.horizon.free = true;
  effort_free.horizon.min = 2.0;
  effort_free.horizon.max = 8.0;
  cases.push_back({"min_effort_free_horizon_9", effort_free, 9});
  PlanningProblem distance = jerk;
  distance.safety_margin = SafetyMargin{0.2, SafetyMarginKind::kDistance};
  cases.push_back({"distance_margin_9", distance, 9});
  PlanningProblem scaled = well_scaled_problem();
  const double node_tau = chebyshev_gauss_lobatto_points(9)[3];
  std::vector<FullCollocationSite> sites = {{0, -1, -0.37}, {1, -1, 0.21}, {1, -1, node_tau},
                                            {-1, 0, 0.5},   {-1, 1, -0.8}, {-1, 2, 0.05}};
  cases.push_back({"sites_well_scaled_9", scaled, 9, sites});
  PlanningProblem scaled_free = scaled;
  scaled_free.cost.derivative_order = 4;
  scaled_free.horizon.free = true;
  scaled_free.horizon.min = 2.0;
  scaled_free.horizon.max = 9.0;
  cases.push_back({"sites_snap_free_horizon_9", scaled_free, 9, sites});
  PlanningProblem paper_sites = jerk;
  cases.push_back({"sites_paper_obstacles_9", paper_sites, 9, {{0, -1, 0.1}, {3, -1, -0.4}}});
  return cases;
}

class FullCollocationDerivatives : public ::testing::TestWithParam<Case> {};

TEST_P(FullCollocationDerivatives, MatchFiniteDifferences) {
  const Case& c = GetParam();
  FullCollocationNlp nlp(c.problem, c.nodes, c.sites);
  for (unsigned seed : {1u, 2u}) {
    const Eigen::VectorXd x = perturbed_start(nlp, seed);
    const Eigen::VectorXd lambda = random_multipliers(nlp.num_constraints(), 10 + seed);
    const testing::DerivativeErrors e = testing::check_derivatives(nlp, x, 0.7, lambda);
    EXPECT_LT(e.gradient, 1e-6) << c.name;
    EXPECT_LT(e.jacobian, 1e-6) << c.name << ": " << e.worst_jacobian;
    EXPECT_LT(e.hessian, 1e-5) << c.name << ": " << e.worst_hessian;
    EXPECT_LT(e.jacobian_outside_pattern, 1e-7) << c.name;
    EXPECT_LT(e.hessian_outside_pattern, 1e-5) << c.name;
  }
}

INSTANTIATE_TEST_SUITE_P(Costs, FullCollocationDerivatives, ::testing::ValuesIn(derivative_cases()),
                         [](const auto& info) { return info.param.name; });

TEST(FullCollocationNlp, EvaluationsDoNotAllocate) {
  for (const Case& c : derivative_cases()) {
    FullCollocationNlp nlp(c.problem, c.nodes, c.sites);
    const Eigen::VectorXd x = perturbed_start(nlp, 3);
    const Eigen::VectorXd lambda = random_multipliers(nlp.num_constraints(), 4);
    Eigen::VectorXd g(nlp.num_constraints()), grad(nlp.num_variables());
    Eigen::VectorXd jv(nlp.jacobian_sparsity().nonzeros()), hv(nlp.hessian_sparsity().nonzeros());
    double f = 0.0;
    const long before = testing::heap_allocations();
    for (bool new_x : {true, false}) {
      ASSERT_TRUE(nlp.objective(x.data(), new_x, &f));
      ASSERT_TRUE(nlp.gradient(x.data(), false, grad.data()));
      ASSERT_TRUE(nlp.constraints(x.data(), false, g.data()));
      ASSERT_TRUE(nlp.jacobian(x.data(), false, jv.data()));
      ASSERT_TRUE(nlp.hessian(x.data(), false, 0.5, lambda.data(), hv.data()));
    }
    EXPECT_EQ(testing::heap_allocations() - before, 0) << c.name;
  }
  // and the counter works
  const long before = testing::heap_allocations();
  auto* probe = new std::vector<double>(3);
  delete probe;
  EXPECT_GT(testing::heap_allocations(), before);
}

TEST(FullCollocationNlp, PaperSizes) {
  // Paper Sec. 7.1: (10 + 3) * 25 = 325 variables.
  const FullCollocationNlp nlp(testing::paper_simulation_1());
  EXPECT_EQ(nlp.num_variables(), 325);
  EXPECT_EQ(nlp.num_defect_rows(), 250);
  EXPECT_EQ(nlp.num_lift_rows(), 25);
  EXPECT_EQ(nlp.num_obstacle_rows(), 6 * 23);
  EXPECT_EQ(nlp.num_constraints(), 250 + 25 + 138);
  // Minimum time adds the horizon.
  const FullCollocationNlp min_time(testing::paper_simulation_2_min_time());
  EXPECT_EQ(min_time.num_variables(), 326);
}

TEST(FullCollocationNlp, SparsityIsLowerTriangleWithoutDuplicates) {
  for (const Case& c : derivative_cases()) {
    const FullCollocationNlp nlp(c.problem, c.nodes, c.sites);
    const nlp::Sparsity& h = nlp.hessian_sparsity();
    std::set<std::pair<int, int>> seen;
    for (int k = 0; k < h.nonzeros(); ++k) {
      EXPECT_GE(h.rows[k], h.cols[k]) << c.name;
      EXPECT_TRUE(seen.insert({h.rows[k], h.cols[k]}).second) << c.name;
    }
    const nlp::Sparsity& j = nlp.jacobian_sparsity();
    std::set<std::pair<int, int>> seen_j;
    for (int k = 0; k < j.nonzeros(); ++k) {
      EXPECT_TRUE(j.rows[k] >= 0 && j.rows[k] < nlp.num_constraints());
      EXPECT_TRUE(j.cols[k] >= 0 && j.cols[k] < nlp.num_variables());
      EXPECT_TRUE(seen_j.insert({j.rows[k], j.cols[k]}).second) << c.name;
    }
  }
}

TEST(FullCollocationNlp, DefectsVanishOnAnExactPolynomialTrajectory) {
  // Independent reference: node states and inputs from the exact flatness map of a polynomial
  // flat output of degree 7 (< n). Positions, velocities and attitudes are then polynomials or
  // smooth functions, and the model (7)-(11) holds exactly at every node; the defects reduce to the
  // spectral differentiation error, which is zero for the polynomial components (x, y, z, x', y',
  // z' are polynomials of degree <= 7 < n) and spectrally small for the attitude ones.
  PlanningProblem p = testing::paper_simulation_1();
  p.obstacles.clear();
  p.bounds = BoundsSpec{};
  const double T = 5.0;
  // Degree-7 polynomial with the paper's boundary positions is not needed: the end states are
  // fixed variables, so set them from the polynomial.
  auto poly = [](int axis, int k, double t) {
    const double c[3][8] = {{0.1, 0.4, 0.3, -0.2, 0.05, 0.01, -0.003, 0.0002},
                            {-0.2, 0.1, 0.2, 0.1, -0.04, 0.004, 0.0005, -0.00007},
                            {0.3, -0.1, 0.1, -0.05, 0.02, -0.003, 0.0002, 0.00001}};
    double s = 0.0;
    for (int i = k; i < 8; ++i) {
      double f = 1.0;
      for (int m = 0; m < k; ++m) f *= (i - m);
      s += c[axis][i] * f * std::pow(t, i - k);
    }
    return s;
  };
  auto jet = [&](double t) {
    FlatJet J;
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k <= 4; ++k) J(a, k) = poly(a, k, t);
    }
    return J;
  };
  const FlatnessMap map(p.vehicle);
  auto set_end = [&](BoundaryState& b, double t) {
    const FlatStateInput si = map(jet(t));
    using namespace state_index;
    b.position = Eigen::Vector3d(si.state[kX], si.state[kY], si.state[kZ]);
    b.velocity = Eigen::Vector3d(si.state[kVx], si.state[kVy], si.state[kVz]);
    b.pitch = si.state[kTheta];
    b.pitch_rate = si.state[kThetaDot];
    b.roll = si.state[kPhi];
    b.roll_rate = si.state[kPhiDot];
  };
  set_end(p.start, 0.0);
  set_end(p.goal, T);
  for (int n : {15, 25, 40}) {
    FullCollocationNlp nlp(p, n);
    const Eigen::VectorXd x = nlp.point_from_jet(jet, T);
    Eigen::VectorXd g(nlp.num_constraints());
    ASSERT_TRUE(nlp.constraints(x.data(), true, g.data()));
    double worst_translational = 0.0, worst_rotational = 0.0;
    for (int k = 0; k < n; ++k) {
      for (int i = 0; i < 6; ++i)
        worst_translational = std::max(worst_translational, std::abs(g[10 * k + i]));
      for (int i = 6; i < 10; ++i)
        worst_rotational = std::max(worst_rotational, std::abs(g[10 * k + i]));
    }
    EXPECT_LT(worst_translational, 1e-10) << "n=" << n;
    // Attitudes are not polynomials: the error decays spectrally with n.
    EXPECT_LT(worst_rotational, n >= 25 ? 1e-6 : 1e-3) << "n=" << n;
    // The model itself: the node accelerations of (7)-(9) equal the polynomial's.
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d a = nlp.node_acceleration(x.data(), k);
      const double t = nlp.node_time(k, T);
      for (int axis = 0; axis < 3; ++axis) EXPECT_NEAR(a[axis], poly(axis, 2, t), 1e-10);
    }
  }
}

TEST(FullCollocationNlp, JerkCostOfAPolynomialIsItsIntegral) {
  // For a polynomial flat output of degree d, the accelerations at the nodes are those of a
  // polynomial of degree d - 2, so D a is the exact jerk and Clenshaw-Curtis integrates jerk^2
  // (degree 2 (d - 3)) exactly when 2 (d - 3) < n. Reference: the analytic integral.
  PlanningProblem p = testing::paper_simulation_1();
  p.obstacles.clear();
  p.bounds = BoundsSpec{};
  const double T = 5.0;
  // x(t) = t^5 / 50, y = z = 0 (z'' = 0, so the accelerations are (t^3 / 2.5, 0, 0))
  auto jet = [](double t) {
    FlatJet J = FlatJet::Zero();
    J(0, 0) = std::pow(t, 5) / 50.0;
    J(0, 1) = std::pow(t, 4) / 10.0;
    J(0, 2) = std::pow(t, 3) * 0.4;
    J(0, 3) = 1.2 * t * t;
    J(0, 4) = 2.4 * t;
    return J;
  };
  const FlatnessMap map(p.vehicle);
  using namespace state_index;
  const FlatStateInput end = map(jet(T));
  p.goal.position = Eigen::Vector3d(end.state[kX], 0.0, 0.0);
  p.goal.velocity = Eigen::Vector3d(end.state[kVx], 0.0, 0.0);
  p.goal.pitch = end.state[kTheta];
  p.goal.pitch_rate = end.state[kThetaDot];
  FullCollocationNlp nlp(p, 9);
  const Eigen::VectorXd x = nlp.point_from_jet(jet, T);
  double f = 0.0;
  ASSERT_TRUE(nlp.objective(x.data(), true, &f));
  const double exact = 1.44 * std::pow(T, 5) / 5.0;  // integral of (1.2 t^2)^2
  EXPECT_NEAR(f, exact, 1e-9 * exact);
}

TEST(FullCollocationNlp, RejectsProblemsItCannotPose) {
  PlanningProblem p = testing::paper_simulation_1();
  p.collocation.nodes = NodeDistribution::kUniform;
  EXPECT_THROW(FullCollocationNlp{p}, Error);
  p = testing::paper_simulation_1();
  p.cost.kind = CostKind::kMinTime;  // fixed horizon
  EXPECT_THROW(FullCollocationNlp{p}, Error);
  p = testing::paper_simulation_1();
  p.goal.position = Eigen::Vector3d(2.0, 7.0, 0.0);  // inside block 1 at z = 0? (z-term 1: no)
  p.goal.position = Eigen::Vector3d(2.0, 7.0, 5.0);  // the block's centre
  EXPECT_THROW(FullCollocationNlp{p}, Error);
  p = testing::paper_simulation_1();
  EXPECT_THROW(FullCollocationNlp(p, 3), Error);
  try {
    FullCollocationNlp too_many(p, 100000);
    ADD_FAILURE() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("between 5 and 400"), std::string::npos) << e.what();
  }
  p.vehicle.mass = -1.0;
  EXPECT_THROW(FullCollocationNlp{p}, Error);
}

TEST(FullCollocationNlp, EvaluationsFailCleanlyOnNonFiniteInput) {
  FullCollocationNlp nlp(testing::paper_simulation_1(), 9);
  Eigen::VectorXd x = nlp.start_point();
  x[20] = std::numeric_limits<double>::quiet_NaN();
  double f = 0.0;
  Eigen::VectorXd g(nlp.num_constraints()), grad(nlp.num_variables());
  Eigen::VectorXd jv(nlp.jacobian_sparsity().nonzeros()), hv(nlp.hessian_sparsity().nonzeros());
  Eigen::VectorXd lambda = Eigen::VectorXd::Ones(nlp.num_constraints());
  EXPECT_FALSE(nlp.objective(x.data(), true, &f));
  EXPECT_FALSE(nlp.gradient(x.data(), true, grad.data()));
  EXPECT_FALSE(nlp.constraints(x.data(), true, g.data()));
  EXPECT_FALSE(nlp.jacobian(x.data(), true, jv.data()));
  EXPECT_FALSE(nlp.hessian(x.data(), true, 1.0, lambda.data(), hv.data()));
}

TEST(FullCollocationNlp, StraightLineGuessMeetsTheBoundaryConditionsAndBounds) {
  FullCollocationNlp nlp(testing::paper_simulation_1());
  const Eigen::VectorXd& x = nlp.start_point();
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  Eigen::VectorXd xl(n), xu(n), gl(m), gu(m);
  nlp.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  for (int j = 0; j < n; ++j) {
    EXPECT_GE(x[j], xl[j]) << nlp.variable_name(j);
    EXPECT_LE(x[j], xu[j]) << nlp.variable_name(j);
  }
  EXPECT_EQ(x[FullCollocationNlp::state_variable(24, state_index::kX)], 5.0);
  EXPECT_EQ(x[FullCollocationNlp::state_variable(24, state_index::kY)], 11.0);
  // The guess is a flat trajectory: positions and velocities are polynomials of degree 7 < n, so
  // their defects vanish; attitudes (atan2 of accelerations) are not, so theirs are the spectral
  // truncation error, small but not zero.
  Eigen::VectorXd g(m);
  ASSERT_TRUE(nlp.constraints(x.data(), true, g.data()));
  double translational = 0.0, rotational = 0.0;
  for (int k = 0; k < nlp.num_nodes(); ++k) {
    for (int i = 0; i < 6; ++i) translational = std::max(translational, std::abs(g[10 * k + i]));
    for (int i = 6; i < 10; ++i) rotational = std::max(rotational, std::abs(g[10 * k + i]));
  }
  EXPECT_LT(translational, 1e-10);
  EXPECT_LT(rotational, 1e-3);
}

}  // namespace
}  // namespace flatquad

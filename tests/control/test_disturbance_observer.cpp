// The extended-state observer (extended_state_observer.hpp, disturbance_observer.hpp) against
// independent computations: the estimation error of the continuous observer against the analytic
// solution exp((A - L C) t) e(0) (Eigen's matrix exponential) and its characteristic polynomial
// against the designed poles (eigenvalues); the sampled observer's error propagation, measured
// column by column from the implementation, against exp(p_i T); the start-up observer's poles;
// the five channels' known inputs against the model (63)-(67); option checks.
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include "flatquad/control/disturbance_observer.hpp"
#include "flatquad/control/extended_state_observer.hpp"
#include "flatquad/model/quadrotor_model.hpp"

namespace {

using namespace flatquad;
using Complex = std::complex<double>;

ObserverChannelOptions bandwidth(int order, double w) {
  ObserverChannelOptions o;
  o.order = order;
  o.bandwidth = w;
  return o;
}

ObserverChannelOptions poles(std::vector<Complex> p) {
  ObserverChannelOptions o;
  o.order = static_cast<int>(p.size()) - 1;
  o.poles_given = true;
  for (std::size_t k = 0; k < p.size(); ++k) o.poles[k] = p[k];
  return o;
}

/// The designs the tests run over: every order, repeated and distinct, real and complex poles.
std::vector<ObserverChannelOptions> designs() {
  return {bandwidth(1, 20.0),
          bandwidth(2, 30.0),
          bandwidth(3, 15.0),
          poles({{-8.0, 0.0}, {-12.0, 0.0}}),
          poles({{-10.0, 6.0}, {-10.0, -6.0}, {-25.0, 0.0}}),
          poles({{-6.0, 3.0}, {-6.0, -3.0}, {-9.0, 4.0}, {-9.0, -4.0}})};
}

/// A - L C of the chain y' = b + w, w^(m) = 0 with output y, built from the gains alone.
Eigen::MatrixXd error_matrix(const ExtendedStateObserver& o) {
  const int n = o.dimension();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) M(i, i + 1) = 1.0;
  for (int i = 0; i < n; ++i) M(i, 0) -= o.gains()[i];
  return M;
}

std::vector<Complex> sorted(std::vector<Complex> v) {
  std::sort(v.begin(), v.end(), [](Complex a, Complex b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return v;
}

void expect_same_roots(std::vector<Complex> a, std::vector<Complex> b, double tol) {
  ASSERT_EQ(a.size(), b.size());
  a = sorted(a);
  b = sorted(b);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_NEAR(std::abs(a[k] - b[k]), 0.0, tol * (1.0 + std::abs(b[k]))) << a[k] << " vs " << b[k];
  }
}

std::vector<Complex> designed(const ExtendedStateObserver& o) {
  std::vector<Complex> p;
  for (int k = 0; k < o.dimension(); ++k) p.push_back(o.poles()[static_cast<std::size_t>(k)]);
  return p;
}

TEST(ExtendedStateObserver, CharacteristicPolynomialHasTheDesignedPoles) {
  for (const auto& d : designs()) {
    const ExtendedStateObserver o(d);
    const Eigen::MatrixXd M = error_matrix(o);
    Eigen::EigenSolver<Eigen::MatrixXd> es(M);
    std::vector<Complex> eig(es.eigenvalues().data(), es.eigenvalues().data() + M.rows());
    // repeated poles come out of an eigen-solver to about eps^(1/multiplicity) ...
    expect_same_roots(eig, designed(o), d.poles_given ? 1e-9 : 3e-3);
    // ... so also det(sI - M) = prod (s - p_i) at points around the poles, to rounding
    const int n = o.dimension();
    for (const Complex s : {Complex(0.0, 0.0), Complex(-7.0, 2.0), Complex(3.0, -11.0)}) {
      const Eigen::MatrixXcd sI = s * Eigen::MatrixXcd::Identity(n, n) - M.cast<Complex>();
      Complex product = 1.0;
      for (const Complex p : designed(o)) product *= s - p;
      EXPECT_NEAR(std::abs(sI.determinant() - product), 0.0, 1e-9 * std::abs(product));
    }
  }
}

TEST(ExtendedStateObserver, EstimationErrorFollowsTheAnalyticLinearSolution) {
  // True system: y' = b(t) + w(t), w a polynomial of degree m - 1 (the observer's model holds
  // exactly); integrate truth and observer together (RK4, small steps) from an initial error and
  // compare e(t) = z(t) - zhat(t) with exp((A - L C) t) e(0).
  for (const auto& d : designs()) {
    const ExtendedStateObserver o(d);
    const int n = o.dimension(), m = o.order();
    // w(t) = c_0 + c_1 t + ... (degree m - 1), b(t) = sin(3 t)
    const std::array<double, 3> c{0.7, -0.4, 0.15};
    auto w_derivative = [&](double t, int k) {  // k-th derivative of w at t
      double s = 0.0;
      for (int j = k; j < m; ++j) {
        double f = c[static_cast<std::size_t>(j)];
        for (int i = 0; i < k; ++i) f *= (j - i);
        s += f * std::pow(t, j - k);
      }
      return s;
    };
    // state: [y, zhat (4)]
    Eigen::Matrix<double, 5, 1> x;
    x << 0.3, 0.0, 0.0, 0.0, 0.0;  // zhat(0) = 0: initial error (0.3, w(0), w'(0), ...)
    auto rhs = [&](double t, const Eigen::Matrix<double, 5, 1>& s) {
      Eigen::Matrix<double, 5, 1> ds;
      const double b = std::sin(3.0 * t);
      ds[0] = b + w_derivative(t, 0);
      ds.tail<4>() = o.rate(s.tail<4>(), s[0], b);
      return ds;
    };
    Eigen::VectorXd e0(n);
    e0[0] = x[0] - x[1];
    for (int k = 1; k < n; ++k) e0[k] = w_derivative(0.0, k - 1) - x[1 + k];
    const Eigen::MatrixXd M = error_matrix(o);
    const double h = 1e-4;
    double t = 0.0, worst = 0.0;
    for (int step = 1; step <= 8000; ++step) {
      const auto k1 = rhs(t, x), k2 = rhs(t + h / 2, x + h / 2 * k1);
      const auto k3 = rhs(t + h / 2, x + h / 2 * k2), k4 = rhs(t + h, x + h * k3);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      t += h;
      if (step % 400 != 0) continue;
      const Eigen::VectorXd analytic = (M * t).exp() * e0;
      Eigen::VectorXd e(n);
      e[0] = x[0] - x[1];
      for (int k = 1; k < n; ++k) e[k] = w_derivative(t, k - 1) - x[1 + k];
      worst = std::max(worst, (e - analytic).cwiseAbs().maxCoeff() / (1.0 + e0.norm()));
    }
    EXPECT_LT(worst, 1e-8) << "order " << m;
  }
}

/// The sampled observer's one-period error map, measured from the implementation: the true chain
/// propagated exactly (the test's own matrix exponential of the augmented system), the observer by
/// correct() then predict(); column j = the predicted error after one period from unit error j.
Eigen::MatrixXd measured_error_map(const ExtendedStateObserver& o,
                                   const ObserverChannelDiscretization& d, double T, bool full) {
  const int n = full ? o.dimension() : 2;
  // augmented continuous system [z; b]: z' = A z + e_0 b, b' = 0
  Eigen::MatrixXd Aug = Eigen::MatrixXd::Zero(n + 1, n + 1);
  for (int i = 0; i + 1 < n; ++i) Aug(i, i + 1) = 1.0;
  Aug(0, n) = 1.0;
  const Eigen::MatrixXd E = (Aug * T).exp();
  Eigen::MatrixXd map(n, n);
  const double b = 0.8;
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd truth = Eigen::VectorXd::Zero(n + 1);
    truth.head(n) << Eigen::VectorXd::LinSpaced(n, 0.4, -0.3);
    truth[n] = b;
    ExtendedStateObserver::Vector zhat = ExtendedStateObserver::Vector::Zero();
    for (int k = 0; k < n; ++k) zhat[k] = truth[k];
    zhat[j] -= 1.0;  // error e_j
    const auto corrected = ExtendedStateObserver::correct(zhat, truth[0], d);
    const auto predicted = o.predict(corrected, b, d);
    const Eigen::VectorXd next = E * truth;
    for (int k = 0; k < n; ++k) map(k, j) = next[k] - predicted[k];
  }
  return map;
}

TEST(ExtendedStateObserver, SampledErrorDynamicsHaveThePolesMappedByExp) {
  for (const auto& d : designs()) {
    const ExtendedStateObserver o(d);
    for (double T : {1e-3, 2e-3, 1e-2}) {
      const auto disc = o.discretize(T);
      ASSERT_EQ(disc.period, T);
      const Eigen::MatrixXd map = measured_error_map(o, disc, T, true);
      Eigen::EigenSolver<Eigen::MatrixXd> es(map);
      std::vector<Complex> eig(es.eigenvalues().data(), es.eigenvalues().data() + map.rows());
      std::vector<Complex> expected;
      for (const Complex p : designed(o)) expected.push_back(std::exp(p * T));
      // eigenvalues near 1 of a repeated root: eps^(1/multiplicity) again
      expect_same_roots(eig, expected, d.poles_given ? 1e-8 : 5e-4);
    }
  }
}

TEST(ExtendedStateObserver, StartupObserverIsTheFirstTwoStatesWithTheFirstTwoGains) {
  for (const auto& d : designs()) {
    const ExtendedStateObserver o(d);
    // continuous: the roots of s^2 + L0 s + L1
    const double L0 = o.gains()[0], L1 = o.gains()[1];
    for (const Complex p : o.startup_poles())
      EXPECT_NEAR(std::abs(p * p + L0 * p + L1), 0.0, 1e-9 * L1);
    // derivative states frozen at zero in the rate
    ExtendedStateObserver::Vector z;
    z << 0.1, 0.2, 0.0, 0.0;
    const auto dz = o.rate(z, 0.5, 1.0, false);
    EXPECT_DOUBLE_EQ(dz[0], 1.0 + 0.2 + L0 * 0.4);
    EXPECT_DOUBLE_EQ(dz[1], L1 * 0.4);
    EXPECT_EQ(dz[2], 0.0);
    EXPECT_EQ(dz[3], 0.0);
    // sampled: the start-up map has the start-up poles mapped by exp
    const double T = 2e-3;
    const auto disc = o.discretize_startup(T);
    const Eigen::MatrixXd map = measured_error_map(o, disc, T, false);
    Eigen::EigenSolver<Eigen::MatrixXd> es(map);
    std::vector<Complex> eig(es.eigenvalues().data(), es.eigenvalues().data() + 2);
    std::vector<Complex> expected{std::exp(o.startup_poles()[0] * T),
                                  std::exp(o.startup_poles()[1] * T)};
    expect_same_roots(eig, expected, 1e-6);
  }
}

TEST(ExtendedStateObserver, RejectsInvalidDesignsNamingTheKey) {
  auto message = [](const ObserverChannelOptions& o) {
    try {
      ExtendedStateObserver(o, "observer.translational");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(bandwidth(0, 10.0)).find("observer.translational.order"), std::string::npos);
  EXPECT_NE(message(bandwidth(4, 10.0)).find("in [1, 3]"), std::string::npos);
  EXPECT_NE(message(bandwidth(2, 0.0)).find("bandwidth"), std::string::npos);
  EXPECT_NE(message(bandwidth(2, -1.0)).find("bandwidth"), std::string::npos);
  EXPECT_NE(message(bandwidth(2, std::nan(""))).find("bandwidth"), std::string::npos);
  EXPECT_NE(message(poles({{-1.0, 0.0}, {2.0, 0.0}})).find("negative real part"),
            std::string::npos);
  EXPECT_NE(message(poles({{-1.0, 1.0}, {-1.0, 0.5}})).find("conjugate pairs"), std::string::npos);
  EXPECT_EQ(message(bandwidth(3, 10.0)), "");
}

TEST(DisturbanceObserver, KnownInputsAreTheModelsWithoutDisturbance) {
  // b of each channel equals the nominal model's rate (63)-(67) with d = 0 and no arm error.
  const VehicleParameters v;
  const DisturbanceObserver obs(v, ObserverOptions{});
  State X;
  X << 1.0, 0.2, -2.0, 0.1, 3.0, -0.3, 0.25, 0.4, -0.15, -0.2;
  const Input u(6.1, 0.03, -0.02);
  const auto b = obs.known_inputs(X, u);
  const State Xdot = quadrotor_dynamics(X, u, v);
  using namespace state_index;
  EXPECT_NEAR(b[0], Xdot[kVx], 1e-14);
  EXPECT_NEAR(b[1], Xdot[kVy], 1e-14);
  EXPECT_NEAR(b[2], Xdot[kVz], 1e-14);
  EXPECT_NEAR(b[3], Xdot[kThetaDot], 1e-12);
  EXPECT_NEAR(b[4], Xdot[kPhiDot], 1e-12);
}

TEST(DisturbanceObserver, ConsistentStateHasNoInnovationAndKeepsAWarmEstimate) {
  const DisturbanceObserver obs(VehicleParameters{}, ObserverOptions{});
  State X;
  X << 1.0, 0.2, -2.0, 0.1, 3.0, -0.3, 0.25, 0.4, -0.15, -0.2;
  DisturbanceEstimate warm;
  warm.translational << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  warm.rotational << -1, -2;
  const ObserverState z = obs.consistent_state(X, warm);
  const DisturbanceEstimate e = obs.estimate(z);
  EXPECT_EQ(e.translational, warm.translational);  // order 3: w, w', w'' all kept
  EXPECT_EQ(e.rotational, warm.rotational);
  // the rate estimates equal the measurement: a zero innovation in every channel
  const Input u(4.9, 0.0, 0.0);
  const ObserverState dz = obs.rate(z, X, u);
  const auto b = obs.known_inputs(X, u);
  for (int c = 0; c < 3; ++c) {
    EXPECT_DOUBLE_EQ(dz[4 * c], b[c] + warm.translational(c, 0));
    EXPECT_DOUBLE_EQ(dz[4 * c + 1], warm.translational(c, 1));
  }
  // in disturbance units: M w [N], (I/l) w [N at the arm]
  const VehicleParameters v;
  const auto d = e.in_disturbance_units(v);
  EXPECT_DOUBLE_EQ(d[0], v.mass * 1.0);
  EXPECT_DOUBLE_EQ(d[3], v.inertia_y / v.arm_length * -1.0);
}

TEST(DisturbanceObserver, AutomaticStartupIsThreeTimeConstantsOfTheSlowerStartupObserver) {
  ObserverOptions o;
  o.translational = bandwidth(3, 30.0);  // L0 = 120
  o.rotational = bandwidth(2, 60.0);     // L0 = 180
  EXPECT_NEAR(DisturbanceObserver(VehicleParameters{}, o).startup(), 6.0 / 120.0, 1e-15);
  o.startup = 0.2;
  EXPECT_EQ(DisturbanceObserver(VehicleParameters{}, o).startup(), 0.2);
  o.startup = std::nan("");
  EXPECT_THROW(DisturbanceObserver(VehicleParameters{}, o), Error);
}

}  // namespace

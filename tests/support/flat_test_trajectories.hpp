// Smooth analytic flat-output trajectories with exact derivatives, shared by the tests.
#pragma once

#include <array>
#include <cmath>
#include <random>

#include "flatquad/flatness/flat_jet.hpp"

namespace flatquad::testing {

/// F_a(t) = sum_i c[a][i] t^i, a polynomial per axis, with exact derivatives of any order.
struct PolynomialTrajectory {
  static constexpr int kDegree = 7;
  std::array<std::array<double, kDegree + 1>, 3> c{};

  double derivative(int axis, int k, double t) const {
    double s = 0.0;
    for (int i = k; i <= kDegree; ++i) {
      double f = 1.0;
      for (int m = 0; m < k; ++m) f *= (i - m);
      s += c[static_cast<std::size_t>(axis)][static_cast<std::size_t>(i)] * f * std::pow(t, i - k);
    }
    return s;
  }

  template <int K = 4>
  FlatJetN<K> jet(double t) const {
    FlatJetN<K> J;
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k <= K; ++k) J(a, k) = derivative(a, k, t);
    }
    return J;
  }

  /// A random trajectory over [0, duration] with moderate accelerations (|a| of a few m/s^2)
  /// so that g + z'' stays well positive and the attitude stays within about +-40 deg.
  static PolynomialTrajectory random(unsigned seed, double duration = 5.0, double scale = 1.0) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    PolynomialTrajectory p;
    for (int a = 0; a < 3; ++a) {
      for (int i = 0; i <= kDegree; ++i) {
        // coefficients scaled so the i-th term contributes O(scale) over the duration
        p.c[static_cast<std::size_t>(a)][static_cast<std::size_t>(i)] =
            scale * u(rng) / std::pow(duration, i) * (i >= 2 ? 4.0 : 1.0);
      }
    }
    return p;
  }
};

}  // namespace flatquad::testing

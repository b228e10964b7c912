// Feedback gains of the linear error dynamics (paper eqs. (49)-(54), ERRATA items 9, 13):
// polynomial coefficients <-> closed-loop poles, the companion (error) matrices, and the Hurwitz
// check that rejects gains whose error dynamics are not asymptotically stable.
//
// For an axis with gains (K_1, ..., K_n) the error obeys
//   e^(n) + K_n e^(n-1) + ... + K_2 e' + K_1 e = 0,                                  (K1)
// i.e. e_vec' = H e_vec with the companion matrix
//   H = [0 1 0 ...; ...; 0 ... 0 1; -K_1 -K_2 ... -K_n]                            (K2)
// (the paper's (54) prints +K in the last row, ERRATA item 13). n = 4 for x, y and n = 2 for z.
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <string>

#include <Eigen/Core>

#include "flatquad/control/controller_options.hpp"
#include "flatquad/core/error.hpp"

namespace flatquad {

/// Companion matrix (K2) of gains (K_1, ..., K_N), lowest order first.
template <std::size_t N>
Eigen::Matrix<double, int(N), int(N)> companion_matrix(const std::array<double, N>& gains) {
  constexpr int n = int(N);
  Eigen::Matrix<double, n, n> H = Eigen::Matrix<double, n, n>::Zero();
  for (int i = 0; i + 1 < n; ++i) H(i, i + 1) = 1.0;
  for (int j = 0; j < n; ++j) H(n - 1, j) = -gains[static_cast<std::size_t>(j)];
  return H;
}

/// Roots of s^N + K_N s^(N-1) + ... + K_1 (the closed-loop poles of (K1)), sorted by real part
/// then imaginary part. Aberth-Ehrlich iteration on the polynomial itself (cubically convergent
/// for simple roots, linearly for multiple ones: a root of multiplicity m comes out to about
/// eps^(1/m) relative, as from any eigenvalue solver). Used for messages and checks, not in
/// control steps; non-finite gains give non-finite poles.
template <std::size_t N>
std::array<std::complex<double>, N> gains_to_poles(const std::array<double, N>& gains) {
  using C = std::complex<double>;
  constexpr int n = int(N);
  // p(s) = sum_k c[k] s^k with c[N] = 1, c[k] = K_(k+1).
  const auto eval = [&gains](C s, C& dp) {
    C p = 1.0;
    dp = 0.0;
    for (int k = n - 1; k >= 0; --k) {
      dp = dp * s + p;
      p = p * s + gains[static_cast<std::size_t>(k)];
    }
    return p;
  };
  std::array<C, N> z{};
  for (double k : gains) {
    if (!std::isfinite(k)) {
      z.fill(C(std::numeric_limits<double>::quiet_NaN(), 0.0));
      return z;
    }
  }
  // Cauchy's bound: every root lies in |s| <= 1 + max |K_k|.
  double radius = 0.0;
  for (double k : gains) radius = std::max(radius, std::abs(k));
  radius = std::min(1.0 + radius, 1e300);
  for (int i = 0; i < n; ++i) {  // off the real axis and not symmetric, so no start is stuck
    const double angle = 2.0 * 3.14159265358979323846 * (i + 0.25) / n + 0.4;
    z[static_cast<std::size_t>(i)] = std::polar(0.5 * radius, angle);
  }
  for (int iteration = 0; iteration < 500; ++iteration) {
    double largest_step = 0.0, largest_root = 0.0;
    for (int i = 0; i < n; ++i) {
      C& zi = z[static_cast<std::size_t>(i)];
      C dp;
      const C p = eval(zi, dp);
      if (p == 0.0) continue;
      const C ratio = p / dp;  // Newton step
      C sum = 0.0;
      for (int j = 0; j < n; ++j) {
        if (j != i) sum += 1.0 / (zi - z[static_cast<std::size_t>(j)]);
      }
      const C step = ratio / (1.0 - ratio * sum);
      if (!std::isfinite(step.real()) || !std::isfinite(step.imag())) continue;
      zi -= step;
      largest_step = std::max(largest_step, std::abs(step));
      largest_root = std::max(largest_root, std::abs(zi));
    }
    if (largest_step <= 1e-15 * (1.0 + largest_root)) break;
  }
  // Real coefficients: roots with a negligible imaginary part are real.
  for (auto& r : z) {
    if (std::abs(r.imag()) <= 1e-12 * (1.0 + std::abs(r))) r = C(r.real(), 0.0);
  }
  std::sort(z.begin(), z.end(), [](const C& a, const C& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return z;
}

/// Routh-Hurwitz test of s^N + K_N s^(N-1) + ... + K_1: true when every root has a negative real
/// part. Uses the Routh array; a zero or sign change in its first column means "not Hurwitz".
template <std::size_t N>
bool is_hurwitz(const std::array<double, N>& gains) {
  constexpr int n = int(N);
  // Coefficients a_0 s^n + a_1 s^(n-1) + ... + a_n with a_0 = 1, a_k = K_{n+1-k}.
  std::array<double, N + 1> a{};
  a[0] = 1.0;
  for (int k = 1; k <= n; ++k)
    a[static_cast<std::size_t>(k)] = gains[static_cast<std::size_t>(n - k)];
  for (double c : a) {
    if (!std::isfinite(c) || !(c > 0.0)) return false;  // necessary condition
  }
  constexpr int cols = n / 2 + 1;
  std::array<std::array<double, cols + 1>, N + 1> routh{};
  for (int k = 0; k <= n; ++k) {
    routh[static_cast<std::size_t>(k % 2)][static_cast<std::size_t>(k / 2)] =
        a[static_cast<std::size_t>(k)];
  }
  for (int row = 2; row <= n; ++row) {
    const auto& r1 = routh[static_cast<std::size_t>(row - 2)];
    const auto& r2 = routh[static_cast<std::size_t>(row - 1)];
    if (!(r2[0] > 0.0)) return false;
    for (int c = 0; c < cols; ++c) {
      routh[static_cast<std::size_t>(row)][static_cast<std::size_t>(c)] =
          (r2[0] * r1[static_cast<std::size_t>(c + 1)] -
           r1[0] * r2[static_cast<std::size_t>(c + 1)]) /
          r2[0];
    }
  }
  return routh[static_cast<std::size_t>(n)][0] > 0.0;
}

/// Gains (K_1, ..., K_N) whose characteristic polynomial has the given roots. Complex poles must
/// come in conjugate pairs (to 1e-9 relative) so the coefficients are real. Throws Error
/// otherwise, or when a pole is not in the open left half plane.
template <std::size_t N>
std::array<double, N> poles_to_gains(const std::array<std::complex<double>, N>& poles,
                                     const std::string& name = "poles") {
  std::array<std::complex<double>, N + 1> c{};  // c[k] multiplies s^k
  c[0] = 1.0;
  for (std::size_t i = 0; i < N; ++i) {
    const std::complex<double> p = poles[i];
    require(std::isfinite(p.real()) && std::isfinite(p.imag()),
            name + ": expected finite poles, got a non-finite one");
    require(p.real() < 0.0, name + ": expected poles with negative real part, got " +
                                std::to_string(p.real()) + (p.imag() >= 0 ? "+" : "") +
                                std::to_string(p.imag()) + "i");
    // multiply by (s - p)
    for (std::size_t k = i + 1; k > 0; --k) c[k] = c[k - 1] - p * c[k];
    c[0] = -p * c[0];
  }
  // Now c[k] multiplies s^k and c[N] = 1, so K_(k+1) = c[k].
  std::array<double, N> gains{};
  double scale = 1.0;
  for (const auto& p : poles) scale = std::max(scale, std::abs(p));
  for (std::size_t k = 0; k < N; ++k) {
    require(std::abs(c[k].imag()) <= 1e-9 * std::pow(scale, double(N - k)),
            name + ": complex poles must come in conjugate pairs");
    gains[k] = c[k].real();
  }
  return gains;
}

/// Throws Error unless every axis's gains are finite and Hurwitz; the message names the axis and
/// gives the offending poles.
inline void validate_gains(const FeedbackGains& gains) {
  auto check = [](const auto& k, const char* axis) {
    if (is_hurwitz(k)) return;
    std::ostringstream os;
    os << "gains." << axis << ": expected Hurwitz gains (all closed-loop poles in the open left "
       << "half plane), got (";
    for (std::size_t i = 0; i < k.size(); ++i) os << (i ? ", " : "") << k[i];
    os << ") with poles";
    bool finite = true;
    for (double g : k) finite = finite && std::isfinite(g);
    if (finite) {
      for (const auto& p : gains_to_poles(k))
        os << " " << p.real() << (p.imag() >= 0 ? "+" : "") << p.imag() << "i";
    } else {
      os << " undefined (non-finite gain)";
    }
    throw Error(os.str());
  };
  check(gains.x, "x");
  check(gains.y, "y");
  check(gains.z, "z");
}

/// Closed-loop error matrix H of (54) (corrected, ERRATA item 13) for
/// e = (e1, e1', e1'', e1''', e2, e2', e2'', e2''', e3, e3'): block diagonal of the companions.
inline Eigen::Matrix<double, 10, 10> error_matrix(const FeedbackGains& gains) {
  Eigen::Matrix<double, 10, 10> H = Eigen::Matrix<double, 10, 10>::Zero();
  H.block<4, 4>(0, 0) = companion_matrix(gains.x);
  H.block<4, 4>(4, 4) = companion_matrix(gains.y);
  H.block<2, 2>(8, 8) = companion_matrix(gains.z);
  return H;
}

/// Input matrix J of (70) (ERRATA item 15: 10 x 3, columns e4, e8, e10).
inline Eigen::Matrix<double, 10, 3> robust_input_matrix() {
  Eigen::Matrix<double, 10, 3> J = Eigen::Matrix<double, 10, 3>::Zero();
  J(3, 0) = 1.0;
  J(7, 1) = 1.0;
  J(9, 2) = 1.0;
  return J;
}

}  // namespace flatquad

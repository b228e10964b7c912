// Feedback gains of the linear error dynamics (paper eqs. (49)-(54), ERRATA items 9, 13):
// polynomial coefficients <-> closed-loop poles, the companion (error) matrices, and the Hurwitz
// check that rejects gains whose error dynamics are not asymptotically stable.
//
// For an axis with gains (K_1, ..., K_n) the error obeys
//   e^(n) + K_n e^(n-1) + ... + K_2 e' + K_1 e = 0,                                  (K1)
// i.e. e_vec' = H e_vec with the companion matrix
//   H = [0 1 0 ...; ...; 0 ... 0 1; -K_1 -K_2 ... -K_n]                            (K2)
// (the paper's (54) prints +K in the last row, ERRATA item 13). n = 4 for x, y and n = 2 for z.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <sstream>
#include <string>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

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

/// Roots of s^N + K_N s^(N-1) + ... + K_1 (the closed-loop poles of (K1)).
template <std::size_t N>
std::array<std::complex<double>, N> gains_to_poles(const std::array<double, N>& gains) {
  const auto H = companion_matrix(gains);
  Eigen::EigenSolver<Eigen::Matrix<double, int(N), int(N)>> solver(H, false);
  std::array<std::complex<double>, N> poles{};
  for (int i = 0; i < int(N); ++i) poles[static_cast<std::size_t>(i)] = solver.eigenvalues()[i];
  std::sort(poles.begin(), poles.end(), [](const auto& a, const auto& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return poles;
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

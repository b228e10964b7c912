// Continuous Lyapunov equation H^T P + P H + Q = 0 (paper eq. (75)) for the small fixed-size
// blocks of the robust term (N = 2 and 4), solved once when a controller is built.
//
// P is symmetric, so its N(N+1)/2 entries P_kl (k <= l) are the unknowns. With A = H^T the
// equation's entry (i, j), i <= j, reads
//   sum_k A_ik P_kj + sum_k P_ik A_jk = -Q_ij,                                        (L1)
// a square linear system in those unknowns, solved by Gaussian elimination with partial
// pivoting. It is singular exactly when two eigenvalues of H sum to zero. Lyapunov's theorem
// then decides: with Q symmetric positive definite, the solution P is positive definite if and
// only if H is Hurwitz, so a Cholesky factorization of P is the Hurwitz check (no eigenvalue
// solver, which would cost every translation unit that includes the controllers).
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#pragma once

#include <array>
#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "flatquad/core/error.hpp"

namespace flatquad {

namespace detail {

/// Index of the unknown P_kl (k <= l) of a symmetric N x N matrix, row by row.
constexpr int symmetric_index(int k, int l, int n) {
  return k <= l ? k * n - k * (k - 1) / 2 + (l - k) : symmetric_index(l, k, n);
}

}  // namespace detail

/// Solves H^T P + P H + Q = 0 for P. Throws Error when H is not Hurwitz (the equation then has
/// no positive-definite solution, ERRATA item 13), when Q is not symmetric positive definite,
/// or when H or Q is not finite.
template <int N>
Eigen::Matrix<double, N, N> solve_lyapunov(const Eigen::Matrix<double, N, N>& H,
                                           const Eigen::Matrix<double, N, N>& Q) {
  using Real = Eigen::Matrix<double, N, N>;
  constexpr int M = N * (N + 1) / 2;
  require(H.allFinite() && Q.allFinite(), "solve_lyapunov: expected finite H and Q");
  require((Q - Q.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * (1.0 + Q.cwiseAbs().maxCoeff()),
          "solve_lyapunov: expected a symmetric Q");
  require(Eigen::LLT<Real>(Q).info() == Eigen::Success,
          "solve_lyapunov: expected a positive definite Q");
  const Real A = H.transpose();
  const std::string not_hurwitz =
      "solve_lyapunov: expected a Hurwitz matrix (all eigenvalues with negative real part)";

  // (L1): row r = (i, j), i <= j.
  std::array<std::array<double, M + 1>, M> L{};  // augmented [matrix | right-hand side]
  for (int i = 0; i < N; ++i) {
    for (int j = i; j < N; ++j) {
      auto& row = L[static_cast<std::size_t>(detail::symmetric_index(i, j, N))];
      for (int k = 0; k < N; ++k) {
        row[static_cast<std::size_t>(detail::symmetric_index(k, j, N))] += A(i, k);
        row[static_cast<std::size_t>(detail::symmetric_index(i, k, N))] += A(j, k);
      }
      row[M] = -Q(i, j);
    }
  }
  const double scale = 1.0 + A.cwiseAbs().maxCoeff();
  for (int c = 0; c < M; ++c) {  // elimination with partial pivoting
    int pivot = c;
    for (int r = c + 1; r < M; ++r) {
      if (std::abs(L[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)]) >
          std::abs(L[static_cast<std::size_t>(pivot)][static_cast<std::size_t>(c)]))
        pivot = r;
    }
    std::swap(L[static_cast<std::size_t>(c)], L[static_cast<std::size_t>(pivot)]);
    const auto& top = L[static_cast<std::size_t>(c)];
    if (!(std::abs(top[static_cast<std::size_t>(c)]) > 1e-13 * scale)) {
      throw Error(not_hurwitz + ", got a singular equation (two eigenvalues summing to zero)");
    }
    for (int r = c + 1; r < M; ++r) {
      auto& row = L[static_cast<std::size_t>(r)];
      const double f = row[static_cast<std::size_t>(c)] / top[static_cast<std::size_t>(c)];
      if (f == 0.0) continue;
      for (int k = c; k <= M; ++k)
        row[static_cast<std::size_t>(k)] -= f * top[static_cast<std::size_t>(k)];
    }
  }
  std::array<double, M> p{};
  for (int r = M - 1; r >= 0; --r) {
    const auto& row = L[static_cast<std::size_t>(r)];
    double v = row[M];
    for (int k = r + 1; k < M; ++k)
      v -= row[static_cast<std::size_t>(k)] * p[static_cast<std::size_t>(k)];
    p[static_cast<std::size_t>(r)] = v / row[static_cast<std::size_t>(r)];
  }
  Real P;
  for (int k = 0; k < N; ++k) {
    for (int l = 0; l < N; ++l)
      P(k, l) = p[static_cast<std::size_t>(detail::symmetric_index(k, l, N))];
  }
  require(P.allFinite(), not_hurwitz + ", got a non-finite solution");
  require(Eigen::LLT<Real>(P).info() == Eigen::Success,
          not_hurwitz + ", got a solution P that is not positive definite");
  return P;
}

/// max |H^T P + P H + Q| (entrywise), for checks.
template <int N>
double lyapunov_residual(const Eigen::Matrix<double, N, N>& H, const Eigen::Matrix<double, N, N>& P,
                         const Eigen::Matrix<double, N, N>& Q) {
  return (H.transpose() * P + P * H + Q).cwiseAbs().maxCoeff();
}

}  // namespace flatquad

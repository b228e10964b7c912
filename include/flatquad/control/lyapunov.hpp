// Continuous Lyapunov equation H^T P + P H + Q = 0 (paper eq. (75)) by the Bartels-Stewart
// method on a complex Schur form, for the small fixed-size blocks of the robust term.
//
// With A = H^T = U T U^* (T upper triangular, U unitary), the equation A P + P A^T = -Q becomes
//   T Y + Y T^* = C,   Y = U^* P U,   C = -U^* Q U,                                   (L1)
// which is solved entry by entry, rows and columns from the last to the first:
//   (T_ii + conj(T_jj)) Y_ij = C_ij - sum_{k>i} T_ik Y_kj - sum_{k>j} Y_ik conj(T_jk).   (L2)
// T_ii + conj(T_jj) != 0 whenever H is Hurwitz, and then P = U Y U^* is the unique solution;
// it is symmetric positive definite when Q is (Lyapunov's theorem).
#pragma once

#include <cmath>
#include <complex>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "flatquad/core/error.hpp"

namespace flatquad {

/// Solves H^T P + P H + Q = 0 for P. Throws Error when H is not Hurwitz (the equation then has
/// no positive-definite solution, ERRATA item 13), when Q is not symmetric, or when the result
/// is not symmetric positive definite.
template <int N>
Eigen::Matrix<double, N, N> solve_lyapunov(const Eigen::Matrix<double, N, N>& H,
                                           const Eigen::Matrix<double, N, N>& Q) {
  using Real = Eigen::Matrix<double, N, N>;
  using Complex = Eigen::Matrix<std::complex<double>, N, N>;
  require(H.allFinite() && Q.allFinite(), "solve_lyapunov: expected finite H and Q");
  require((Q - Q.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * (1.0 + Q.cwiseAbs().maxCoeff()),
          "solve_lyapunov: expected a symmetric Q");
  const Real A = H.transpose();
  Eigen::ComplexSchur<Real> schur(A);
  require(schur.info() == Eigen::Success, "solve_lyapunov: Schur decomposition failed");
  const Complex& T = schur.matrixT();
  const Complex& U = schur.matrixU();
  for (int i = 0; i < N; ++i) {
    require(T(i, i).real() < 0.0,
            "solve_lyapunov: expected a Hurwitz matrix (all eigenvalues with negative real part), "
            "got an eigenvalue with real part " +
                std::to_string(T(i, i).real()));
  }
  const Complex C = -(U.adjoint() * Q.template cast<std::complex<double>>() * U);
  Complex Y = Complex::Zero();
  for (int i = N - 1; i >= 0; --i) {
    for (int j = N - 1; j >= 0; --j) {
      std::complex<double> rhs = C(i, j);
      for (int k = i + 1; k < N; ++k) rhs -= T(i, k) * Y(k, j);
      for (int k = j + 1; k < N; ++k) rhs -= Y(i, k) * std::conj(T(j, k));
      Y(i, j) = rhs / (T(i, i) + std::conj(T(j, j)));  // (L2)
    }
  }
  Real P = (U * Y * U.adjoint()).real();
  P = 0.5 * (P + P.transpose()).eval();
  Eigen::LLT<Real> llt(P);
  require(llt.info() == Eigen::Success,
          "solve_lyapunov: the solution is not positive definite (is Q positive definite?)");
  return P;
}

/// max |H^T P + P H + Q| (entrywise), for checks.
template <int N>
double lyapunov_residual(const Eigen::Matrix<double, N, N>& H, const Eigen::Matrix<double, N, N>& P,
                         const Eigen::Matrix<double, N, N>& Q) {
  return (H.transpose() * P + P * H + Q).cwiseAbs().maxCoeff();
}

}  // namespace flatquad

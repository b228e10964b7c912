// Gains <-> poles, the Hurwitz test, and the Lyapunov solver against an independent Kronecker
// solve (vec(H^T P + P H) = (I (x) H^T + H^T (x) I) vec(P)).
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#include <complex>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>  // dynamic-size solvers only: one instantiation each

#include "flatquad/control/gains.hpp"
#include "flatquad/control/lyapunov.hpp"
#include "flatquad/control/robust_term.hpp"

namespace {

using namespace flatquad;

template <int N>
Eigen::Matrix<double, N, N> kronecker_lyapunov(const Eigen::Matrix<double, N, N>& H,
                                               const Eigen::Matrix<double, N, N>& Q) {
  const Eigen::Matrix<double, N, N> A = H.transpose();
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(N * N, N * N);
  // vec(A P) = (I (x) A) vec(P);  vec(P H) = (H^T (x) I) vec(P)
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      L.block(i * N, j * N, N, N) += (i == j ? A : Eigen::Matrix<double, N, N>::Zero().eval());
      L.block(i * N, j * N, N, N) += H(j, i) * Eigen::Matrix<double, N, N>::Identity();
    }
  }
  const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(Q.data(), N * N);
  const Eigen::VectorXd p = L.fullPivLu().solve(-q);
  return Eigen::Map<const Eigen::Matrix<double, N, N>>(p.data());
}

template <int N>
bool eigen_hurwitz(const std::array<double, std::size_t(N)>& k) {
  const auto H = companion_matrix(k);
  Eigen::EigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(H), false);
  for (int i = 0; i < N; ++i) {
    if (!(es.eigenvalues()[i].real() < 0.0)) return false;
  }
  return true;
}

TEST(Gains, CompanionMatrixHasTheCharacteristicPolynomialOfTheGains) {
  const std::array<double, 4> k{625.0, 500.0, 150.0, 20.0};
  const Eigen::Matrix4d H = companion_matrix(k);
  // det(sI - H) evaluated at a few s equals s^4 + 20 s^3 + 150 s^2 + 500 s + 625 = (s + 5)^4.
  for (double s : {-1.0, 0.5, 2.0, 7.0}) {
    const double det = (s * Eigen::Matrix4d::Identity() - H).determinant();
    EXPECT_NEAR(det, std::pow(s + 5.0, 4), 1e-9 * std::pow(std::abs(s) + 5.0, 4));
  }
  const auto poles = gains_to_poles(k);
  for (const auto& p : poles) EXPECT_NEAR(std::abs(p + 5.0), 0.0, 1e-2);  // quadruple root
}

TEST(Gains, PolesRoundTripToPolynomialGains) {
  const std::array<std::complex<double>, 4> poles{
      std::complex<double>(-2.0, 3.0), std::complex<double>(-2.0, -3.0),
      std::complex<double>(-7.0, 0.0), std::complex<double>(-0.5, 0.0)};
  const std::array<double, 4> k = poles_to_gains(poles);
  // (s^2 + 4 s + 13)(s + 7)(s + 0.5) expanded by hand:
  // (s^2 + 4s + 13)(s^2 + 7.5 s + 3.5) = s^4 + 11.5 s^3 + 46.5 s^2 + 111.5 s + 45.5
  EXPECT_NEAR(k[0], 45.5, 1e-12);
  EXPECT_NEAR(k[1], 111.5, 1e-12);
  EXPECT_NEAR(k[2], 46.5, 1e-12);
  EXPECT_NEAR(k[3], 11.5, 1e-12);
  const auto back = gains_to_poles(k);
  EXPECT_NEAR(back[0].real(), -7.0, 1e-9);
  EXPECT_NEAR(back[3].real(), -0.5, 1e-9);
  const std::array<double, 2> kz = poles_to_gains(std::array<std::complex<double>, 2>{-5.0, -5.0});
  EXPECT_DOUBLE_EQ(kz[0], 25.0);
  EXPECT_DOUBLE_EQ(kz[1], 10.0);
}

TEST(Gains, PolesOutsideTheLeftHalfPlaneOrUnpairedAreRejected) {
  try {
    poles_to_gains(std::array<std::complex<double>, 2>{-1.0, 0.5}, "gains.z.poles");
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("gains.z.poles"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("negative real part"), std::string::npos);
  }
  EXPECT_THROW(poles_to_gains(std::array<std::complex<double>, 2>{std::complex<double>(-1.0, 1.0),
                                                                  std::complex<double>(-1.0, 2.0)}),
               Error);
}

TEST(Gains, RouthHurwitzAgreesWithEigenvaluesOnRandomPolynomials) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 60.0);
  int stable = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const std::array<double, 4> k{u(rng), u(rng), u(rng), u(rng) / 3.0};
    const bool expected = eigen_hurwitz<4>(k);
    stable += expected;
    EXPECT_EQ(is_hurwitz(k), expected) << k[0] << " " << k[1] << " " << k[2] << " " << k[3];
    const std::array<double, 2> k2{u(rng), u(rng)};
    EXPECT_EQ(is_hurwitz(k2), eigen_hurwitz<2>(k2));
  }
  EXPECT_GT(stable, 100);  // both outcomes exercised
  EXPECT_LT(stable, 3900);
}

TEST(Gains, PolesAgreeWithTheEigenvaluesOfTheCompanionMatrix) {
  // gains_to_poles works on the polynomial (Aberth iteration); Eigen's EigenSolver on the
  // companion matrix is the independent reference. Random, mostly unstable, polynomials.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-50.0, 700.0);
  auto sorted_eigenvalues = [](const auto& k) {
    constexpr int N = int(std::tuple_size<std::decay_t<decltype(k)>>::value);
    Eigen::EigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(companion_matrix(k)), false);
    std::array<std::complex<double>, std::size_t(N)> e{};
    for (int i = 0; i < N; ++i) e[std::size_t(i)] = es.eigenvalues()[i];
    return e;
  };
  for (int trial = 0; trial < 500; ++trial) {
    const std::array<double, 4> k{u(rng), u(rng), u(rng), u(rng) / 10.0};
    const auto poles = gains_to_poles(k);
    const auto eig = sorted_eigenvalues(k);
    double scale = 1.0;
    for (const auto& e : eig) scale = std::max(scale, std::abs(e));
    for (const auto& e : eig) {  // every eigenvalue is one of the poles (order-free)
      double nearest = 1e300;
      for (const auto& p : poles) nearest = std::min(nearest, std::abs(p - e));
      EXPECT_LT(nearest, 1e-6 * scale) << k[0] << " " << k[1] << " " << k[2] << " " << k[3];
    }
    for (std::size_t i = 1; i < poles.size(); ++i) {  // sorted by real part
      EXPECT_LE(poles[i - 1].real(), poles[i].real());
    }
  }
  const auto nan = gains_to_poles(std::array<double, 2>{std::nan(""), 1.0});
  EXPECT_TRUE(std::isnan(nan[0].real()));
}

TEST(Gains, NonHurwitzGainsGiveAClearError) {
  FeedbackGains g;
  g.x = {625.0, 500.0, 150.0, -20.0};  // the paper's (54) sign error makes this effectively so
  try {
    validate_gains(g);
    FAIL() << "expected Error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("gains.x"), std::string::npos) << what;
    EXPECT_NE(what.find("Hurwitz"), std::string::npos) << what;
    EXPECT_NE(what.find("poles"), std::string::npos) << what;
  }
  g = FeedbackGains{};
  g.z = {25.0, 0.0};  // marginally stable: poles on the imaginary axis
  EXPECT_THROW(validate_gains(g), Error);
  g = FeedbackGains{};
  g.y = {1.0, 1.0, 1.0, 1.0};  // all positive but a3 a2 a1 < a1^2 + a3^2 a0: unstable
  EXPECT_FALSE(eigen_hurwitz<4>(g.y));
  EXPECT_THROW(validate_gains(g), Error);
  EXPECT_NO_THROW(validate_gains(FeedbackGains{}));
}

template <int N>
void check_lyapunov(const Eigen::Matrix<double, N, N>& H, const Eigen::Matrix<double, N, N>& Q) {
  const Eigen::Matrix<double, N, N> P = solve_lyapunov<N>(H, Q);
  const double scale = 1.0 + P.cwiseAbs().maxCoeff() * H.cwiseAbs().maxCoeff();
  EXPECT_LT(lyapunov_residual<N>(H, P, Q), 1e-10 * scale);
  EXPECT_LT((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-14 * (1.0 + P.cwiseAbs().maxCoeff()));
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(P), Eigen::EigenvaluesOnly);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  const Eigen::Matrix<double, N, N> Pk = kronecker_lyapunov<N>(H, Q);
  EXPECT_LT((P - Pk).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + Pk.cwiseAbs().maxCoeff()));
}

TEST(Lyapunov, SimulationOneBlocksResidualDefinitenessAndKroneckerAgreement) {
  const FeedbackGains g;  // the paper's Simulation 1 gains
  check_lyapunov<4>(companion_matrix(g.x), Eigen::Matrix4d::Identity());
  check_lyapunov<2>(companion_matrix(g.z), Eigen::Matrix2d::Identity());
  FeedbackGains g2;  // Simulation 2
  g2.x = {1e4, 4e3, 500.0, 40.0};
  g2.z = {100.0, 20.0};
  check_lyapunov<4>(companion_matrix(g2.x), Eigen::Matrix4d::Identity());
  check_lyapunov<2>(companion_matrix(g2.z), 3.0 * Eigen::Matrix2d::Identity());
  // ERRATA item 23's value, now against the independent Kronecker solve above.
  const Eigen::Matrix4d P = solve_lyapunov<4>(companion_matrix(g.x), Eigen::Matrix4d::Identity());
  const Eigen::Matrix4d Pk =
      kronecker_lyapunov<4>(companion_matrix(g.x), Eigen::Matrix4d::Identity());
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(P(3, j), Pk(3, j), 1e-12);
  EXPECT_NEAR(P(3, 1), 0.164, 5e-4);
}

TEST(Lyapunov, RandomHurwitzMatricesWithComplexSpectra) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix4d M;
    for (int i = 0; i < 16; ++i) M.data()[i] = n(rng);
    Eigen::EigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(M), false);
    const double shift = es.eigenvalues().real().maxCoeff() + 0.1 + std::abs(n(rng));
    const Eigen::Matrix4d H = M - shift * Eigen::Matrix4d::Identity();
    Eigen::Matrix4d B;
    for (int i = 0; i < 16; ++i) B.data()[i] = n(rng);
    const Eigen::Matrix4d Q = B * B.transpose() + 0.1 * Eigen::Matrix4d::Identity();
    check_lyapunov<4>(H, Q);
  }
}

TEST(Lyapunov, NonHurwitzOrAsymmetricInputIsRejected) {
  Eigen::Matrix2d H;
  H << 0.0, 1.0, 25.0, 10.0;  // the paper's printed sign (ERRATA item 13)
  EXPECT_THROW(solve_lyapunov<2>(H, Eigen::Matrix2d::Identity()), Error);
  Eigen::Matrix2d Q;
  Q << 1.0, 0.5, 0.0, 1.0;
  EXPECT_THROW(solve_lyapunov<2>(companion_matrix(std::array<double, 2>{25.0, 10.0}), Q), Error);
  // Q not positive definite: Lyapunov's theorem no longer decides stability, so it is rejected
  Q << 1.0, 0.0, 0.0, -1.0;
  EXPECT_THROW(solve_lyapunov<2>(companion_matrix(std::array<double, 2>{25.0, 10.0}), Q), Error);
  // eigenvalues +-1i sum to zero: a singular equation, not Hurwitz
  H << 0.0, 1.0, -1.0, 0.0;
  EXPECT_THROW(solve_lyapunov<2>(H, Eigen::Matrix2d::Identity()), Error);
  // Hurwitz but far from symmetric (non-normal), with a complex pair
  Eigen::Matrix4d H4;
  H4 << -1.0, 50.0, 0.0, 0.0, 0.0, -1.0, 50.0, 0.0, 0.0, 0.0, -2.0, 3.0, 0.0, 0.0, -3.0, -2.0;
  check_lyapunov<4>(H4, Eigen::Matrix4d::Identity());
}

TEST(RobustTerm, BlocksOfPSolveTheirLyapunovEquations) {
  RobustOptions o;
  o.q_scale = 2.0;
  const FeedbackGains g;
  const RobustTerm term(g, o);
  const Eigen::Matrix<double, 10, 10> H = error_matrix(g);
  const Eigen::Matrix<double, 10, 10> P = term.P();
  const Eigen::Matrix<double, 10, 10> R =
      H.transpose() * P + P * H + 2.0 * Eigen::Matrix<double, 10, 10>::Identity();
  EXPECT_LT(R.cwiseAbs().maxCoeff(), 1e-10);
  RobustOptions bad;
  bad.alpha = 1.0;
  EXPECT_THROW(RobustTerm(g, bad), Error);
  bad = RobustOptions{};
  bad.epsilon = 0.0;
  EXPECT_THROW(RobustTerm(g, bad), Error);
}

}  // namespace

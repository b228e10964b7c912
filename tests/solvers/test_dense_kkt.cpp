// The dense KKT solver (solvers/detail/ipopt_dense_kkt.hpp), first through the MA27 contract alone,
// the way Ipopt 3.11 drives it, against an independent dense solve (Eigen's FullPivLU) and an
// independent inertia (Eigen's SelfAdjointEigenSolver); then inside Ipopt, against MUMPS.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "allocation_counter.hpp"
#include "flatquad/planning/planner.hpp"
#include "flatquad/solvers/detail/ipopt_dense_kkt.hpp"
#include "flatquad/solvers/ipopt_solver.hpp"
#include "paper_scenarios.hpp"

namespace {

using namespace flatquad;
namespace fqt = flatquad::testing;
namespace dk = flatquad::dense_kkt;

/// A symmetric matrix as Ipopt hands it to MA27: 1-based triplets, one triangle per entry (either
/// one), in any order, some entries split into duplicates that must be summed.
struct Triplets {
  int n = 0;
  std::vector<int> irn, icn;
  std::vector<double> a;
  Eigen::MatrixXd dense() const {
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t k = 0; k < a.size(); ++k) {
      const int i = irn[k] - 1, j = icn[k] - 1;
      K(i, j) += a[k];
      if (i != j) K(j, i) += a[k];
    }
    return K;
  }
};

Triplets from_dense(const Eigen::MatrixXd& K, const Eigen::MatrixXi& structure, std::mt19937& rng) {
  Triplets t;
  t.n = static_cast<int>(K.rows());
  std::bernoulli_distribution coin(0.5), split(0.1);
  for (int j = 0; j < t.n; ++j) {
    for (int i = j; i < t.n; ++i) {
      if (structure(i, j) == 0) continue;
      const bool upper = coin(rng);
      const int r = upper ? j + 1 : i + 1, c = upper ? i + 1 : j + 1;
      if (split(rng)) {  // a duplicate: two halves of the value
        t.irn.push_back(r), t.icn.push_back(c), t.a.push_back(0.25 * K(i, j));
        t.irn.push_back(c), t.icn.push_back(r), t.a.push_back(0.75 * K(i, j));
      } else {
        t.irn.push_back(r), t.icn.push_back(c), t.a.push_back(K(i, j));
      }
    }
  }
  // shuffle the entries
  std::vector<std::size_t> order(t.a.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::shuffle(order.begin(), order.end(), rng);
  Triplets s = t;
  for (std::size_t k = 0; k < order.size(); ++k) {
    s.irn[k] = t.irn[order[k]], s.icn[k] = t.icn[order[k]], s.a[k] = t.a[order[k]];
  }
  return s;
}

/// Ipopt's side of the MA27 contract (Ma27TSolverInterface in Ipopt 3.11): the arrays it owns,
/// the sizes it allocates, and its reaction to IFLAG -3/-4.
struct Ma27Driver {
  int n = 0, nz = 0;
  std::vector<int> irn, icn, iw, ikeep;
  std::vector<double> a;
  int icntl[30], nsteps = 0, maxfrt = 0;
  double cntl[5];
  int ad_flag = 0;
  int bd_flag = 0;
  int negative = -1;
  int calls_again = 0;

  explicit Ma27Driver(const Triplets& t, double la_factor = 1.0)
      : n(t.n), nz(static_cast<int>(t.a.size())), irn(t.irn), icn(t.icn) {
    dk::ma27id(icntl, cntl);
    int liw = 2 * (2 * nz + 3 * n + 1);
    iw.assign(static_cast<std::size_t>(liw), 0);
    ikeep.assign(static_cast<std::size_t>(3 * n), 0);
    std::vector<int> iw1(static_cast<std::size_t>(2 * n));
    int iflag = 0, info[20];
    double ops = 0.0;
    dk::ma27ad(&n, &nz, irn.data(), icn.data(), iw.data(), &liw, ikeep.data(), iw1.data(), &nsteps,
               &iflag, icntl, cntl, info, &ops);
    ad_flag = info[0];
    if (ad_flag != 0) return;
    iw.assign(static_cast<std::size_t>(info[5]), 0);
    a.assign(static_cast<std::size_t>(std::max<double>(nz, la_factor * info[4])), 0.0);
  }

  /// Values in, factorization (repeated as Ipopt does after -3/-4); returns IFLAG.
  int factor(const std::vector<double>& values) {
    for (int attempt = 0; attempt < 5; ++attempt) {
      std::copy(values.begin(), values.end(), a.begin());
      int la = static_cast<int>(a.size()), liw = static_cast<int>(iw.size()), info[20];
      std::vector<int> iw1(static_cast<std::size_t>(2 * n));
      dk::ma27bd(&n, &nz, irn.data(), icn.data(), a.data(), &la, iw.data(), &liw, ikeep.data(),
                 &nsteps, &maxfrt, iw1.data(), icntl, cntl, info);
      bd_flag = info[0];
      if (bd_flag == -4) {
        a.assign(static_cast<std::size_t>(info[1]), 0.0);
        ++calls_again;
        continue;
      }
      if (bd_flag == -3) {
        iw.assign(static_cast<std::size_t>(info[1]), 0);
        ++calls_again;
        continue;
      }
      negative = info[14];
      return bd_flag;
    }
    return bd_flag;
  }

  Eigen::VectorXd solve(const Eigen::VectorXd& b) {
    Eigen::VectorXd x = b;
    std::vector<double> w(static_cast<std::size_t>(maxfrt));
    std::vector<int> iw1(static_cast<std::size_t>(nsteps));
    int la = static_cast<int>(a.size()), liw = static_cast<int>(iw.size());
    dk::ma27cd(&n, a.data(), &la, iw.data(), &liw, w.data(), &maxfrt, x.data(), iw1.data(), &nsteps,
               icntl, cntl);
    return x;
  }
};

int negative_eigenvalues(const Eigen::MatrixXd& K) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(K);
  const Eigen::VectorXd& ev = es.eigenvalues();
  int neg = 0;
  for (int i = 0; i < ev.size(); ++i) neg += ev[i] < 0.0 ? 1 : 0;
  return neg;
}

double relative_residual(const Eigen::MatrixXd& K, const Eigen::VectorXd& x,
                         const Eigen::VectorXd& b) {
  return (K * x - b).norm() / (K.norm() * x.norm() + b.norm());
}

/// Ipopt's KKT matrix: x (nx), s and d (one per inequality), c (equalities), with the barrier
/// diagonals spread over `decades` decades (active and inactive bounds) and the regularizations.
struct KktShape {
  int nx = 10, ni = 12, ne = 3;
  double decades = 8.0;
  double delta_x = 0.0, delta_c = 0.0, delta_d = 0.0;
  double jacobian_density = 0.6;
};

void random_kkt(const KktShape& sh, std::mt19937& rng, Eigen::MatrixXd& K, Eigen::MatrixXi& S) {
  const int nx = sh.nx, ni = sh.ni, ne = sh.ne, n = nx + 2 * ni + ne;
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-sh.decades, sh.decades);
  std::bernoulli_distribution nonzero(sh.jacobian_density);
  K = Eigen::MatrixXd::Zero(n, n);
  S = Eigen::MatrixXi::Zero(n, n);
  const auto set = [&](int i, int j, double v) {
    K(i, j) = K(j, i) = v;
    S(std::max(i, j), std::min(i, j)) = 1;
  };
  const int s0 = nx, c0 = nx + ni, d0 = nx + ni + ne;  // Ipopt's order: x, s, c, d
  for (int i = 0; i < nx; ++i) {  // W + Sx + dx I: symmetric, indefinite in general
    for (int j = 0; j <= i; ++j) set(i, j, g(rng));
    K(i, i) += std::pow(10.0, 0.5 * u(rng)) + sh.delta_x;
  }
  for (int k = 0; k < ni; ++k) {
    set(s0 + k, s0 + k, std::pow(10.0, u(rng)) + sh.delta_x);  // Ss: barrier, many decades
    set(d0 + k, s0 + k, -1.0);
    set(d0 + k, d0 + k, -sh.delta_d);
    for (int j = 0; j < nx; ++j) {
      if (nonzero(rng)) set(d0 + k, j, g(rng));
    }
  }
  for (int k = 0; k < ne; ++k) {
    set(c0 + k, c0 + k, -sh.delta_c);
    for (int j = 0; j < nx; ++j) set(c0 + k, j, g(rng));  // dense equality rows: full rank
  }
}

TEST(DenseKkt, SolvesIpoptsKktSystemsAndCountsTheirInertia) {
  std::mt19937 rng(7);
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    KktShape sh;
    sh.nx = 2 + trial % 13;
    sh.ni = trial % 17;
    sh.ne = std::min(sh.nx - 1, trial % 4);
    sh.decades = trial % 3 == 0 ? 10.0 : 4.0;
    sh.delta_x = trial % 5 == 0 ? 1e-4 : 0.0;
    sh.delta_d = trial % 7 == 0 ? 1e-8 : 0.0;
    sh.delta_c = trial % 7 == 0 ? 1e-8 : 0.0;
    Eigen::MatrixXd K;
    Eigen::MatrixXi S;
    random_kkt(sh, rng, K, S);
    const Triplets t = from_dense(K, S, rng);
    ASSERT_TRUE(t.dense().isApprox(K, 1e-14));
    Ma27Driver drv(t);
    ASSERT_EQ(drv.ad_flag, 0);
    ASSERT_EQ(drv.factor(t.a), 0) << "trial " << trial;
    EXPECT_EQ(drv.negative, negative_eigenvalues(K)) << "trial " << trial;
    const Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(
        K.rows(), [&] { return std::normal_distribution<double>()(rng); });
    const Eigen::VectorXd x = drv.solve(b);
    const Eigen::VectorXd reference = K.fullPivLu().solve(b);
    // as accurate as full pivoting (K spans up to 20 decades: both residuals are judged
    // against b, not against |K| |x|)
    const double ours = (K * x - b).norm() / b.norm();
    const double full_pivoting = (K * reference - b).norm() / b.norm();
    EXPECT_LT(ours, 10.0 * full_pivoting + 1e-13) << "trial " << trial;
    if (sh.decades <= 4.0) {  // condition number up to about 1e8: the solutions agree
      EXPECT_LT((x - reference).norm(), 1e-6 * (1.0 + reference.norm())) << "trial " << trial;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 60);
}

TEST(DenseKkt, PairsEveryInequalityWithItsSlack) {
  // The analysis keeps x and the equality multipliers in the dense part, nothing else.
  std::mt19937 rng(3);
  KktShape sh;
  sh.nx = 9, sh.ni = 40, sh.ne = 2;
  Eigen::MatrixXd K;
  Eigen::MatrixXi S;
  random_kkt(sh, rng, K, S);
  const Triplets t = from_dense(K, S, rng);
  Ma27Driver drv(t);
  ASSERT_EQ(drv.ad_flag, 0);
  int dense = 0, pairs = 0;
  for (int i = 0; i < t.n; ++i) {
    if (drv.ikeep[static_cast<std::size_t>(i)] < 0) ++dense;
    if (drv.ikeep[static_cast<std::size_t>(i)] >= 0 &&
        drv.ikeep[static_cast<std::size_t>(2 * t.n + i)] == 0)
      ++pairs;
  }
  EXPECT_EQ(dense, sh.nx + sh.ne);
  EXPECT_EQ(pairs, sh.ni);
  ASSERT_EQ(drv.factor(t.a), 0);
  // the order dsytrf factored: x, c, and the rows whose slack has Ss + dx >= 1 (|a_ss| >=
  // |a_sd|: the slack alone is eliminated, the row stays as a near-equality)
  int near_active = 0;
  for (int k = 0; k < sh.ni; ++k) near_active += K(sh.nx + k, sh.nx + k) >= 1.0 ? 1 : 0;
  EXPECT_GT(near_active, 0);
  EXPECT_LT(near_active, sh.ni);
  EXPECT_EQ(drv.iw[dk::kDenseSlot], sh.nx + sh.ne + near_active);
}

TEST(DenseKkt, SolvesGeneralSparseSymmetricMatrices) {
  // Random structures: chains, stars and isolated pairs give degree-one nodes next to each other
  // (the greedy pairing must keep pairs apart); values random and indefinite.
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 80; ++trial) {
    const int n = 1 + trial % 23;
    std::bernoulli_distribution edge(trial % 2 == 0 ? 0.08 : 0.3), diag(0.8);
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
    Eigen::MatrixXi S = Eigen::MatrixXi::Zero(n, n);
    for (int i = 0; i < n; ++i) {
      if (diag(rng)) K(i, i) = g(rng), S(i, i) = 1;
      if (i > 0 && trial % 3 == 0) {  // a chain: every inner node has two neighbours
        K(i, i - 1) = K(i - 1, i) = g(rng), S(i, i - 1) = 1;
      }
      for (int j = 0; j < i; ++j) {
        if (edge(rng)) K(i, j) = K(j, i) = g(rng), S(i, j) = 1;
      }
    }
    if (std::abs(K.fullPivLu().determinant()) < 1e-6)
      continue;  // singular by chance: see the next test
    const Triplets t = from_dense(K, S, rng);
    Ma27Driver drv(t);
    ASSERT_EQ(drv.ad_flag, 0);
    ASSERT_EQ(drv.factor(t.a), 0) << "trial " << trial;
    EXPECT_EQ(drv.negative, negative_eigenvalues(K)) << "trial " << trial;
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
    const Eigen::VectorXd x = drv.solve(b);
    EXPECT_LT(relative_residual(K, x, b), 1e-12) << "trial " << trial;
  }
}

/// Three nodes x0, x1 and a row r, x0 and x1 coupled to r only (x0 is paired with r by the
/// analysis): factors K (3x3, lower triangle used) and checks the order of S, inertia, solution.
void check_three_nodes(const Eigen::Matrix3d& K, int expected_dense_order) {
  Eigen::MatrixXi S = Eigen::MatrixXi::Zero(3, 3);
  S(0, 0) = S(1, 1) = S(2, 2) = 1;
  S(2, 0) = 1;  // x0 - r
  S(2, 1) = 1;  // x1 - r
  std::mt19937 rng(5);
  const Triplets t = from_dense(K, S, rng);
  Ma27Driver drv(t);
  ASSERT_EQ(drv.ad_flag, 0);
  ASSERT_EQ(drv.ikeep[0], 2) << "the analysis pairs x0 with its row";
  ASSERT_EQ(drv.factor(t.a), 0);
  EXPECT_EQ(drv.iw[dk::kDenseSlot], expected_dense_order);
  EXPECT_EQ(drv.negative, negative_eigenvalues(K));
  const Eigen::VectorXd b(Eigen::Vector3d(1.0, -2.0, 0.5));
  EXPECT_LT(relative_residual(K, drv.solve(b), b), 1e-14);
}

TEST(DenseKkt, PivotsOnTheSlackAloneWhenItDominates) {
  // x0 with a zero derivative in its row and no regularization: the pair's block [2 0; 0 0] is
  // singular, but its first pivot (2 >= |0|) is not: x0 alone is eliminated, x1 and r form S.
  Eigen::Matrix3d K;
  K << 2.0, 0.0, 0.0,  //
      0.0, 1.0, 3.0,   //
      0.0, 3.0, 0.0;
  check_three_nodes(K, 2);
}

TEST(DenseKkt, NearlySingularPairsJoinTheDensePart) {
  // The pair's block [1 2; 2 4]: |a_ss| < |a_sd| rules out the 1x1 pivot and det = 0 the 2x2
  // one, although K is not singular (det K = -9). Both nodes join S.
  Eigen::Matrix3d K;
  K << 1.0, 0.0, 2.0,  //
      0.0, 1.0, 3.0,   //
      2.0, 3.0, 4.0;
  check_three_nodes(K, 3);
}

TEST(DenseKkt, ReportsSingularNonFiniteAndMalformedInput) {
  std::mt19937 rng(9);
  Eigen::MatrixXd K;
  Eigen::MatrixXi S;
  KktShape sh;
  random_kkt(sh, rng, K, S);
  // an equality row of zeros: exactly rank deficient -> IFLAG 3 (Ipopt regularizes)
  const int c0 = sh.nx + sh.ni;
  for (int j = 0; j < sh.nx; ++j) K(c0, j) = K(j, c0) = 0.0;
  Triplets t = from_dense(K, S, rng);
  {
    Ma27Driver drv(t);
    EXPECT_EQ(drv.factor(t.a), 3);
  }
  // non-finite value -> its own flag, naming the entry
  {
    Triplets bad = t;
    bad.a[5] = std::nan("");
    Ma27Driver drv(bad);
    EXPECT_EQ(drv.factor(bad.a), dk::kNotFinite);
  }
  // index out of range -> MA27's flag 1 in the analysis
  {
    Triplets bad = t;
    bad.irn[2] = t.n + 1;
    Ma27Driver drv(bad);
    EXPECT_EQ(drv.ad_flag, 1);
  }
  // a solve without a factorization returns NaN, never a plausible vector
  {
    Ma27Driver drv(t);
    const Eigen::VectorXd x = drv.solve(Eigen::VectorXd::Ones(t.n));
    EXPECT_TRUE(x.array().isNaN().all());
  }
}

TEST(DenseKkt, AsksForMoreWorkspaceWhenAPairJoinsTheDensePart) {
  // The analysis sizes A for the dense nodes plus one row per pair; a pair whose two nodes join
  // S at factorization needs more, which the factorization asks for (IFLAG -4), as MA27 does.
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(4, 4);
  Eigen::MatrixXi S = Eigen::MatrixXi::Zero(4, 4);
  // x0, x1 dense (full 2x2), slack s (node 2) paired with row d (node 3) coupled to x0, x1
  K(0, 0) = 3.0, K(1, 1) = 2.0, K(1, 0) = K(0, 1) = 0.5;
  K(3, 0) = K(0, 3) = 1.0, K(3, 1) = K(1, 3) = -1.0;
  // the pair's block [1 2; 2 4] is singular and its 1x1 pivot too small (|1| < |2|)
  K(2, 2) = 1.0, K(2, 3) = K(3, 2) = 2.0, K(3, 3) = 4.0;
  ASSERT_GT(std::abs(K.fullPivLu().determinant()), 1e-3);
  for (int i = 0; i < 4; ++i) S(i, i) = 1;
  S(1, 0) = S(3, 0) = S(3, 1) = S(3, 2) = 1;
  std::mt19937 rng(1);
  const Triplets t = from_dense(K, S, rng);
  Ma27Driver drv(t);
  ASSERT_EQ(drv.ad_flag, 0);
  ASSERT_EQ(drv.factor(t.a), 0);
  EXPECT_GE(drv.calls_again, 1);
  EXPECT_EQ(drv.iw[dk::kDenseSlot], 4);
  EXPECT_EQ(drv.negative, negative_eigenvalues(K));
  const Eigen::VectorXd b(Eigen::Vector4d(1.0, 2.0, 3.0, 4.0));
  EXPECT_LT(relative_residual(K, drv.solve(b), b), 1e-14);
}

TEST(DenseKkt, FactorizationAndSolveDoNotAllocate) {
  std::mt19937 rng(2);
  KktShape sh;
  sh.nx = 16, sh.ni = 89, sh.ne = 0;  // the paper's Simulation 1 shape
  Eigen::MatrixXd K;
  Eigen::MatrixXi S;
  random_kkt(sh, rng, K, S);
  const Triplets t = from_dense(K, S, rng);
  Ma27Driver drv(t);
  ASSERT_EQ(drv.factor(t.a), 0);  // first call: sizes settled
  std::copy(t.a.begin(), t.a.end(), drv.a.begin());
  int la = static_cast<int>(drv.a.size()), liw = static_cast<int>(drv.iw.size()), info[20];
  std::vector<int> iw1(static_cast<std::size_t>(2 * t.n));
  std::vector<double> w(static_cast<std::size_t>(t.n));
  Eigen::VectorXd x = Eigen::VectorXd::Ones(t.n);
  int n = t.n, nz = static_cast<int>(t.a.size());
  const long before = fqt::heap_allocations();
  dk::ma27bd(&n, &nz, drv.irn.data(), drv.icn.data(), drv.a.data(), &la, drv.iw.data(), &liw,
             drv.ikeep.data(), &drv.nsteps, &drv.maxfrt, iw1.data(), drv.icntl, drv.cntl, info);
  dk::ma27cd(&n, drv.a.data(), &la, drv.iw.data(), &liw, w.data(), &drv.maxfrt, x.data(),
             iw1.data(), &drv.nsteps, drv.icntl, drv.cntl);
  EXPECT_EQ(fqt::heap_allocations() - before, 0);
  EXPECT_EQ(info[0], 0);
  EXPECT_LT(relative_residual(K, x, Eigen::VectorXd::Ones(t.n)), 1e-13);
}

// ---- inside Ipopt ------------------------------------------------------------------------------

PlanningProblem sim1_with(const std::string& linear_solver) {
  PlanningProblem p = fqt::paper_simulation_1();
  p.solver.ipopt_linear_solver = linear_solver;
  return p;
}

TEST(DenseKktInIpopt, PlansThePaperScenarioAsMumpsDoes) {
  if (!kDenseKktAvailable) GTEST_SKIP() << "this Ipopt has no linear-solver loader";
  const PlanResult dense = plan(sim1_with("dense"));
  const PlanResult mumps = plan(sim1_with("mumps"));
  ASSERT_EQ(dense.status, PlanStatus::kVerified) << dense.message;
  ASSERT_EQ(mumps.status, PlanStatus::kVerified) << mumps.message;
  EXPECT_EQ(dense.solve.linear_solver, "dense");
  EXPECT_EQ(mumps.solve.linear_solver, "mumps");
  EXPECT_EQ(plan(fqt::paper_simulation_1()).solve.linear_solver, "dense");  // auto
  // two independent linear solvers, the same Ipopt path: the same optimum and iterations
  EXPECT_NEAR(dense.objective, mumps.objective, 1e-7 * std::abs(mumps.objective));
  EXPECT_EQ(dense.total_iterations, mumps.total_iterations);
  for (int a = 0; a < 3; ++a) {
    EXPECT_LT((dense.trajectory.bspline().control_points(a) -
               mumps.trajectory.bspline().control_points(a))
                  .lpNorm<Eigen::Infinity>(),
              1e-6);
  }
}

/// min |x|^2 subject to x_i = 1/2 (m equality rows) and -1 <= x_i <= 1: the dense part of its
/// KKT matrix has order 2 m.
struct Equalities : nlp::Problem {
  int m;
  nlp::Sparsity jac, hes;
  explicit Equalities(int rows) : m(rows) {
    for (int i = 0; i < m; ++i) jac.rows.push_back(i), jac.cols.push_back(i);
    for (int i = 0; i < m; ++i) hes.rows.push_back(i), hes.cols.push_back(i);
  }
  int num_variables() const override { return m; }
  int num_constraints() const override { return m; }
  void bounds(double* xl, double* xu, double* gl, double* gu) const override {
    for (int i = 0; i < m; ++i) xl[i] = -1, xu[i] = 1, gl[i] = gu[i] = 0.5;
  }
  void initial_point(double* x) const override { std::fill(x, x + m, 0.0); }
  const nlp::Sparsity& jacobian_sparsity() const override { return jac; }
  const nlp::Sparsity& hessian_sparsity() const override { return hes; }
  bool objective(const double* x, bool, double* f) override {
    *f = 0;
    for (int i = 0; i < m; ++i) *f += x[i] * x[i];
    return true;
  }
  bool gradient(const double* x, bool, double* g) override {
    for (int i = 0; i < m; ++i) g[i] = 2 * x[i];
    return true;
  }
  bool constraints(const double* x, bool, double* g) override {
    std::copy(x, x + m, g);
    return true;
  }
  bool jacobian(const double*, bool, double* v) override {
    std::fill(v, v + m, 1.0);
    return true;
  }
  bool hessian(const double*, bool, double s, const double*, double* v) override {
    std::fill(v, v + m, 2.0 * s);
    return true;
  }
};

TEST(DenseKktInIpopt, AutoChoosesByTheSizeOfTheDensePart) {
  if (!kDenseKktAvailable) GTEST_SKIP() << "this Ipopt has no linear-solver loader";
  // (the paper's problem, 16 free variables and no equality rows, plans with "dense" by
  // default: PlansThePaperScenarioAsMumpsDoes)
  nlp::SolverOptions o;
  EXPECT_EQ(o.ipopt_linear_solver, "auto");  // the default
  Equalities small(kAutoDenseKktOrder / 2), large(kAutoDenseKktOrder / 2 + 1);
  EXPECT_EQ(detail::dense_kkt_order(small), kAutoDenseKktOrder);
  EXPECT_EQ(detail::ipopt_linear_solver_for(small, o), "dense");
  EXPECT_EQ(detail::ipopt_linear_solver_for(large, o), "mumps");
  o.ipopt_linear_solver = "mumps";
  EXPECT_EQ(detail::ipopt_linear_solver_for(small, o), "mumps");
  // both choices solve both problems to the same point
  for (const char* ls : {"dense", "mumps"}) {
    o.ipopt_linear_solver = ls;
    const nlp::SolveResult r = solve_with_ipopt(large, o);
    ASSERT_EQ(r.status, nlp::SolveStatus::kSuccess) << ls << ": " << r.message;
    EXPECT_NEAR(r.x.maxCoeff(), 0.5, 1e-9);
    EXPECT_NEAR(r.x.minCoeff(), 0.5, 1e-9);
  }
}

TEST(DenseKktInIpopt, ParallelSolvesNeedNoLockAndAgree) {
  if (!kDenseKktAvailable) GTEST_SKIP() << "this Ipopt has no linear-solver loader";
  PlanResult serial = plan(sim1_with("dense"));
  ASSERT_EQ(serial.status, PlanStatus::kVerified);
  PlanResult a, b;
  std::thread ta([&] { a = plan(sim1_with("dense")); });
  std::thread tb([&] { b = plan(sim1_with("dense")); });
  ta.join();
  tb.join();
  for (const PlanResult* r : {&a, &b}) {
    ASSERT_EQ(r->status, PlanStatus::kVerified);
    EXPECT_EQ(r->objective, serial.objective);  // bit for bit: nothing shared between solves
    EXPECT_EQ(r->total_iterations, serial.total_iterations);
  }
}

TEST(DenseKktInIpopt, RefusesADensePartAboveItsLimit) {
  if (!kDenseKktAvailable) GTEST_SKIP() << "this Ipopt has no linear-solver loader";
  // Equality rows alone above the limit: refused before Ipopt starts, with the numbers.
  Equalities problem(kMaxDenseKktOrder / 2 + 1);
  nlp::SolverOptions o;
  o.ipopt_linear_solver = "dense";
  const nlp::SolveResult r = solve_with_ipopt(problem, o);
  EXPECT_EQ(r.status, nlp::SolveStatus::kInvalidProblem);
  EXPECT_NE(r.message.find("dense"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find(std::to_string(kMaxDenseKktOrder)), std::string::npos) << r.message;
}

}  // namespace

// Campaign statistics against independent definitions: quantiles against numpy's documented
// values and the order-statistic definition, CVaR against the Rockafellar-Uryasev minimization,
// Wilson intervals against hand-computed values and their defining quadratic.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "campaign_stats.hpp"

namespace {

using namespace flatquad::cli::campaign;

TEST(CampaignStats, QuantilesAreNumpysLinearInterpolation) {
  // numpy.percentile examples: [[10, 7, 4], [3, 2, 1]] -> 3.5 at 50 %; 1..10 -> 9.1 at 90 %.
  EXPECT_DOUBLE_EQ(describe({10, 7, 4, 3, 2, 1}).p50, 3.5);
  std::vector<double> ten;
  for (int i = 1; i <= 10; ++i) ten.push_back(i);
  EXPECT_NEAR(describe(ten).p90, 9.1, 1e-14);
  EXPECT_NEAR(describe(ten).p99, 9.91, 1e-14);
  EXPECT_DOUBLE_EQ(describe({4.0}).p95, 4.0);
  // Type 7 = interpolation of the order statistics at rank 1 + (n - 1) p (1-based).
  std::mt19937_64 g(11);
  std::normal_distribution<double> n01;
  for (int n : {2, 3, 7, 20, 101, 1000}) {
    std::vector<double> x(static_cast<std::size_t>(n));
    for (double& v : x) v = n01(g);
    std::vector<double> s = x;
    std::sort(s.begin(), s.end());
    for (double p : {0.0, 0.1, 0.5, 0.9, 0.95, 0.99, 1.0}) {
      const double rank = 1.0 + (n - 1) * p;  // 1-based
      const int below = static_cast<int>(rank);
      const double value = below >= n
                               ? s[static_cast<std::size_t>(n - 1)]
                               : s[static_cast<std::size_t>(below - 1)] +
                                     (rank - below) * (s[static_cast<std::size_t>(below)] -
                                                       s[static_cast<std::size_t>(below - 1)]);
      EXPECT_NEAR(quantile_sorted(s, p), value, 1e-12) << n << " " << p;
    }
    const Distribution1D d = describe(x);
    double sum = 0.0;
    for (double v : x) sum += v;
    EXPECT_NEAR(d.mean, sum / n, 1e-14);
    double ss = 0.0;
    for (double v : x) ss += (v - d.mean) * (v - d.mean);
    EXPECT_NEAR(d.std, std::sqrt(ss / (n - 1)), 1e-14);
    EXPECT_EQ(d.min, s.front());
    EXPECT_EQ(d.max, s.back());
  }
  EXPECT_TRUE(std::isnan(describe({}).mean));
  EXPECT_TRUE(std::isnan(describe({1.0}).std));
}

// CVaR_0.95 as the minimum over c of c + E[max(0, X - c)] / 0.05 (Rockafellar and Uryasev):
// piecewise linear and convex in c, so the minimum is at a sample value.
double cvar_by_minimization(const std::vector<double>& x) {
  double best = INFINITY;
  for (double c : x) {
    double s = 0.0;
    for (double v : x) s += std::max(0.0, v - c);
    best = std::min(best, c + s / (0.05 * static_cast<double>(x.size())));
  }
  return best;
}

TEST(CampaignStats, Cvar95IsTheRockafellarUryasevMinimum) {
  std::mt19937_64 g(5);
  std::lognormal_distribution<double> dist(0.0, 1.0);
  for (int n : {1, 7, 19, 20, 21, 39, 40, 100, 137, 1000}) {
    std::vector<double> x(static_cast<std::size_t>(n));
    for (double& v : x) v = dist(g);
    const double expected = cvar_by_minimization(x);
    EXPECT_NEAR(describe(x).cvar95, expected, 1e-12 * expected) << n;
  }
  // A multiple of 20: the plain mean of the worst 5 %.
  std::vector<double> x;
  for (int i = 1; i <= 40; ++i) x.push_back(i);
  EXPECT_DOUBLE_EQ(describe(x).cvar95, 39.5);
}

TEST(CampaignStats, WilsonIntervalsMatchTheirDefinition) {
  // By hand: 0/10 -> [0, z^2 / (n + z^2)]; 5/10 -> 0.5 +- 0.26341.
  const Interval a = wilson95(0, 10);
  EXPECT_EQ(a.lo, 0.0);
  EXPECT_NEAR(a.hi, kZ95 * kZ95 / (10 + kZ95 * kZ95), 1e-15);
  EXPECT_NEAR(wilson95(5, 10).lo, 0.236593090512564, 1e-12);
  EXPECT_NEAR(wilson95(5, 10).hi, 0.763406909487436, 1e-12);
  EXPECT_NEAR(wilson95(10, 10).hi, 1.0, 1e-15);
  // The bounds are the roots p of (phat - p)^2 = z^2 p (1 - p) / n.
  for (long long n : {1LL, 13LL, 100LL, 1000LL}) {
    for (long long k = 0; k <= n; k += std::max(1LL, n / 7)) {
      const Interval w = wilson95(k, n);
      const double phat = static_cast<double>(k) / static_cast<double>(n);
      for (double p : {w.lo, w.hi}) {
        if (p <= 0.0 || p >= 1.0) continue;
        EXPECT_NEAR((phat - p) * (phat - p), kZ95 * kZ95 * p * (1 - p) / static_cast<double>(n),
                    1e-12)
            << k << "/" << n;
      }
      EXPECT_LE(w.lo, phat + 1e-15);
      EXPECT_GE(w.hi, phat - 1e-15);
    }
  }
}

TEST(CampaignStats, PairedComparison) {
  const std::vector<double> a{1.0, 2.0, 3.0, 4.0, 4.0};
  const std::vector<double> b{1.5, 1.0, 3.5, 4.5, 4.0};
  const PairedComparison c = compare_paired(a, b);
  EXPECT_EQ(c.pairs, 5u);
  // d = -0.5, 1, -0.5, -0.5, 0: mean -0.1, s^2 = (0.16 + 1.21 + 0.16 + 0.16 + 0.01) / 4 = 0.425
  EXPECT_NEAR(c.mean_difference, -0.1, 1e-15);
  EXPECT_NEAR(c.std_difference, std::sqrt(0.425), 1e-15);
  EXPECT_NEAR(c.ci95.hi - c.mean_difference, kZ95 * std::sqrt(0.425 / 5), 1e-15);
  EXPECT_EQ(c.a_lower, 3u);
  EXPECT_EQ(c.ties, 1u);
}

}  // namespace

// Campaign random numbers against independent references: SplitMix64 run sequentially as in
// its reference code, the normal quantile against erfc (its inverse) and known values, and every
// distribution against its exact CDF by a Kolmogorov-Smirnov test on fixed-seed draws.
#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "campaign_random.hpp"

namespace {

using namespace flatquad::cli::campaign;

// SplitMix64 as its reference implementation writes it: a state advanced by gamma, mixed.
struct SequentialSplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
};

TEST(CampaignRandom, RunSeedsAreTheSplitMix64SequenceOfTheCampaignSeed) {
  SequentialSplitMix64 zero{0};
  EXPECT_EQ(zero.next(), 0xe220a8397b1dcdafULL);  // the published first output for seed 0
  for (std::uint64_t seed : {0ULL, 1ULL, 20260101ULL, 0xffffffffffffffffULL}) {
    SequentialSplitMix64 g{seed};
    for (std::uint64_t i = 0; i < 1000; ++i)
      EXPECT_EQ(run_seed(seed, i), g.next()) << seed << " " << i;
  }
}

TEST(CampaignRandom, StreamsDependOnlyOnRunSeedAndName) {
  Stream a(run_seed(5, 17), "sample vehicle.mass");
  Stream b(run_seed(5, 17), "sample vehicle.mass");
  Stream c(run_seed(5, 17), "sample vehicle.masS");
  Stream d(run_seed(5, 18), "sample vehicle.mass");
  std::set<std::uint64_t> firsts;
  for (int k = 0; k < 100; ++k) {
    const std::uint64_t x = a.next();
    EXPECT_EQ(x, b.next());
    firsts.insert(x);
    firsts.insert(c.next());
    firsts.insert(d.next());
  }
  EXPECT_EQ(firsts.size(), 300u);  // no repeats across names and runs
  // A stream is SplitMix64 keyed by mix(run seed ^ FNV-1a(name)): number j = mix(key + j gamma).
  const std::uint64_t key = splitmix64_mix(run_seed(5, 17) ^ fnv1a64("sample vehicle.mass"));
  SequentialSplitMix64 g{key};
  Stream e(run_seed(5, 17), "sample vehicle.mass");
  for (int k = 0; k < 10; ++k) EXPECT_EQ(e.next(), g.next());
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);  // published FNV-1a test vectors
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
}

TEST(CampaignRandom, UniformsAreInTheirIntervals) {
  Stream s(1, "u");
  for (int k = 0; k < 100000; ++k) {
    const double u = s.uniform01();
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
    const double v = s.open01();
    EXPECT_GT(v, 0.0);
    EXPECT_LT(v, 1.0);
  }
}

TEST(CampaignRandom, NormalQuantileInvertsErfc) {
  // Known values.
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-15);
  EXPECT_EQ(normal_quantile(0.5), 0.0);
  EXPECT_NEAR(normal_quantile(1e-10), -6.361340902404056, 1e-13);
  // Phi(Phi^-1(p)) = p across 300 decades of tail probability: the error of x, (Phi(x) - p) /
  // phi(x), within a few ulps of x (the condition number of Phi in the tail is about x^2, so
  // the relative error of Phi(x) itself may reach x^2 ulps).
  for (double lp = -300; lp <= -0.31; lp += 0.37) {
    const double p = std::pow(10.0, lp);
    const double x = normal_quantile(p);
    const double density = std::exp(-0.5 * x * x) / std::sqrt(2.0 * 3.14159265358979323846);
    EXPECT_LE(std::abs((normal_cdf(x) - p) / density), 8e-16 * std::max(1.0, std::abs(x))) << p;
  }
  for (double p = 0.01; p < 1.0; p += 0.01) {
    const double x = normal_quantile(p);
    EXPECT_NEAR(normal_cdf(x), p, 2e-16 * 8) << p;
    EXPECT_NEAR(x, -normal_quantile(1.0 - p), 1e-14) << p;
  }
}

// Kolmogorov-Smirnov distance of the sample from the CDF.
double ks_distance(std::vector<double> x, const std::function<double(double)>& cdf) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f = cdf(x[i]);
    d = std::max({d, f - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - f});
  }
  return d;
}

std::vector<double> draws(const Distribution& d, int n, const char* name) {
  std::vector<double> x;
  for (int i = 0; i < n; ++i) {
    Stream s(run_seed(42, static_cast<std::uint64_t>(i)),
             name);  // one draw per run, as a campaign does
    x.push_back(d.draw(s));
  }
  return x;
}

constexpr int kDraws = 20000;
// The KS critical value at alpha = 0.001 is 1.949 / sqrt(n).
const double kKsCritical = 1.949 / std::sqrt(static_cast<double>(kDraws));

TEST(CampaignRandom, UniformMatchesItsCdf) {
  Distribution d;
  d.kind = Distribution::Kind::kUniform;
  d.a = -2.0;
  d.b = 3.0;
  const auto x = draws(d, kDraws, "uniform");
  for (double v : x) {
    EXPECT_GE(v, -2.0);
    EXPECT_LT(v, 3.0);
  }
  EXPECT_LT(ks_distance(x, [](double v) { return (v + 2.0) / 5.0; }), kKsCritical);
  EXPECT_EQ(d.central(), 0.5);
  d.b = d.a;
  EXPECT_EQ(draws(d, 3, "uniform")[2], -2.0);
}

TEST(CampaignRandom, NormalAndTruncatedNormalsMatchTheirCdfs) {
  Distribution d;
  d.kind = Distribution::Kind::kNormal;
  d.a = 0.5;
  d.b = 0.05;
  const auto phi = [&](double v) { return 0.5 * std::erfc(-(v - d.a) / (d.b * std::sqrt(2.0))); };
  EXPECT_LT(ks_distance(draws(d, kDraws, "normal"), phi), kKsCritical);
  // Two-sided, one-sided upper tail (lo above the mean) and a far tail [5 sigma, 6 sigma].
  for (const auto& [lo, hi] :
       std::vector<std::pair<double, double>>{{0.45, 0.6}, {0.52, 0.7}, {0.75, 0.8}, {0.2, 0.49}}) {
    d.truncated = true;
    d.lo = lo;
    d.hi = hi;
    const double mass = phi(hi) - phi(lo);
    if (lo > d.a) {
      const auto q = [&](double v) { return 0.5 * std::erfc((v - d.a) / (d.b * std::sqrt(2.0))); };
      EXPECT_NEAR(d.truncated_mass() / (q(lo) - q(hi)), 1.0, 1e-12);
    } else {
      EXPECT_NEAR(d.truncated_mass() / mass, 1.0, 1e-12);
    }
    const auto x = draws(d, kDraws, "truncated");
    for (double v : x) {
      EXPECT_GE(v, lo);
      EXPECT_LE(v, hi);
    }
    // CDF of the truncated normal, in the tail through the complement.
    const auto cdf = [&](double v) {
      const auto q = [&](double w) { return 0.5 * std::erfc((w - d.a) / (d.b * std::sqrt(2.0))); };
      return lo > d.a ? (q(lo) - q(v)) / (q(lo) - q(hi)) : (phi(v) - phi(lo)) / (phi(hi) - phi(lo));
    };
    EXPECT_LT(ks_distance(x, cdf), kKsCritical) << lo << " " << hi;
  }
  d.lo = 0.9;  // 8 sigma to 10 sigma: tiny but representable
  d.hi = 1.0;
  EXPECT_GT(d.truncated_mass(), 0.0);
  d.lo = 2.5;  // 40 sigma: probability 0 in doubles
  d.hi = 3.0;
  EXPECT_EQ(d.truncated_mass(), 0.0);
}

TEST(CampaignRandom, LognormalMatchesItsCdf) {
  Distribution d;
  d.kind = Distribution::Kind::kLognormal;
  d.a = -1.0;
  d.b = 0.5;
  const auto cdf = [&](double v) {
    return 0.5 * std::erfc(-(std::log(v) - d.a) / (d.b * std::sqrt(2.0)));
  };
  const auto x = draws(d, kDraws, "lognormal");
  for (double v : x) EXPECT_GT(v, 0.0);
  EXPECT_LT(ks_distance(x, cdf), kKsCritical);
  EXPECT_NEAR(d.central(), std::exp(-1.0), 1e-16);
  d.truncated = true;
  d.lo = 0.0;
  d.hi = 0.5;
  const auto y = draws(d, kDraws, "lognormal truncated");
  for (double v : y) EXPECT_LE(v, 0.5);
  EXPECT_LT(ks_distance(y, [&](double v) { return cdf(v) / cdf(0.5); }), kKsCritical);
}

TEST(CampaignRandom, ChoicesAreUniform) {
  Distribution d;
  d.kind = Distribution::Kind::kChoice;
  d.choices = 5;
  std::vector<int> counts(5, 0);
  const int n = 50000;
  for (int i = 0; i < n; ++i) {
    Stream s(run_seed(3, static_cast<std::uint64_t>(i)), "choice");
    const std::size_t k = d.draw_choice(s);
    ASSERT_LT(k, 5u);
    ++counts[k];
  }
  double chi2 = 0.0;
  for (int c : counts) chi2 += (c - n / 5.0) * (c - n / 5.0) / (n / 5.0);
  EXPECT_LT(chi2, 18.47);  // chi-square, 4 degrees of freedom, alpha = 0.001
}

}  // namespace

// The statistics of a campaign's summary.json (docs/campaign.md, "Statistics"), each a direct
// formula over the values of runs.csv in run order:
//   mean; std = sample standard deviation (divisor n - 1); quantiles by linear interpolation
//   between order statistics (Hyndman and Fan type 7, numpy's default): with the values sorted
//   x_0 <= ... <= x_{n-1} and h = (n - 1) p, Q(p) = x_floor(h) + (h - floor h)(x_floor(h)+1 -
//   x_floor(h)); CVaR95 = the mean of the worst 5 % of the probability mass (the upper tail),
//   with a fractional weight on the order statistic where the tail begins (Rockafellar and
//   Uryasev 2002), which is min over c of c + sum_i max(0, x_i - c) / (0.05 n);
//   Wilson 95 % score interval of a proportion k / n with z = 1.959963984540054;
//   paired differences a_i - b_i: mean with the normal-approximation interval
//   mean +- z s / sqrt(n), and the fraction of pairs with a_i < b_i with its Wilson interval.
#pragma once

#include <cstddef>
#include <vector>

namespace flatquad::cli::campaign {

inline constexpr double kZ95 = 1.959963984540054;

struct Distribution1D {
  std::size_t count = 0;
  double mean = 0.0, std = 0.0, min = 0.0, p50 = 0.0, p90 = 0.0, p95 = 0.0, p99 = 0.0, max = 0.0,
         cvar95 = 0.0;
};

/// Everything above for `values` (any order). std is NaN for fewer than 2 values; with no
/// values everything but count is NaN.
Distribution1D describe(const std::vector<double>& values);

/// Type-7 quantile of values sorted ascending (p in [0, 1]).
double quantile_sorted(const std::vector<double>& sorted, double p);

/// The mean of the upper tail of probability mass 1/tail_denominator (20 for CVaR95) of values
/// sorted ascending, computed with exact integer weights.
double upper_tail_mean_sorted(const std::vector<double>& sorted, std::size_t tail_denominator);

struct Interval {
  double lo = 0.0;
  double hi = 0.0;
};

/// Wilson score interval of k successes in n trials at 95 %; n > 0.
Interval wilson95(long long k, long long n);

struct PairedComparison {
  std::size_t pairs = 0;
  double mean_difference = 0.0;  ///< mean of a_i - b_i
  double std_difference = 0.0;   ///< its sample standard deviation
  Interval ci95;                 ///< mean +- z s / sqrt(n) (NaN for fewer than 2 pairs)
  std::size_t a_lower = 0;       ///< pairs with a_i < b_i
  std::size_t ties = 0;          ///< pairs with a_i == b_i
};

PairedComparison compare_paired(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace flatquad::cli::campaign

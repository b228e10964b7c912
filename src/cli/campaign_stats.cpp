// Campaign statistics; see campaign_stats.hpp.
#include "campaign_stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace flatquad::cli::campaign {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double sample_std(const std::vector<double>& v, double mean) {
  if (v.size() < 2) return kNaN;
  double s = 0.0;
  for (double x : v) s += (x - mean) * (x - mean);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace

double quantile_sorted(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return kNaN;
  const double h = static_cast<double>(sorted.size() - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  const double frac = h - static_cast<double>(lo);
  return sorted[lo] + frac * (sorted[lo + 1] - sorted[lo]);
}

double upper_tail_mean_sorted(const std::vector<double>& sorted, std::size_t tail_denominator) {
  const std::size_t n = sorted.size();
  if (n == 0) return kNaN;
  // Tail mass n / d in units of one value: k whole values and a fraction r / d of the next.
  const std::size_t k = n / tail_denominator;
  const std::size_t r = n % tail_denominator;
  double sum = 0.0;
  for (std::size_t j = 0; j < k; ++j) sum += sorted[n - 1 - j];
  if (r > 0)
    sum += static_cast<double>(r) / static_cast<double>(tail_denominator) * sorted[n - 1 - k];
  return sum / (static_cast<double>(n) / static_cast<double>(tail_denominator));
}

Distribution1D describe(const std::vector<double>& values) {
  Distribution1D d;
  d.count = values.size();
  if (values.empty()) {
    d.mean = d.std = d.min = d.p50 = d.p90 = d.p95 = d.p99 = d.max = d.cvar95 = kNaN;
    return d;
  }
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  d.mean = mean_of(values);
  d.std = sample_std(values, d.mean);
  d.min = sorted.front();
  d.max = sorted.back();
  d.p50 = quantile_sorted(sorted, 0.50);
  d.p90 = quantile_sorted(sorted, 0.90);
  d.p95 = quantile_sorted(sorted, 0.95);
  d.p99 = quantile_sorted(sorted, 0.99);
  d.cvar95 = upper_tail_mean_sorted(sorted, 20);
  return d;
}

Interval wilson95(long long k, long long n) {
  if (n <= 0) return {kNaN, kNaN};
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = kZ95 * kZ95;
  const double denominator = 1.0 + z2 / nn;
  const double center = (p + z2 / (2.0 * nn)) / denominator;
  const double half = kZ95 / denominator * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  // At k = 0 and k = n one bound is exactly 0 or 1 (center - half cancels to rounding noise).
  return {k == 0 ? 0.0 : std::max(0.0, center - half), k == n ? 1.0 : std::min(1.0, center + half)};
}

PairedComparison compare_paired(const std::vector<double>& a, const std::vector<double>& b) {
  PairedComparison c;
  const std::size_t n = std::min(a.size(), b.size());
  c.pairs = n;
  if (n == 0) {
    c.mean_difference = c.std_difference = kNaN;
    c.ci95 = {kNaN, kNaN};
    return c;
  }
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) {
    d[i] = a[i] - b[i];
    if (a[i] < b[i]) ++c.a_lower;
    if (a[i] == b[i]) ++c.ties;
  }
  c.mean_difference = mean_of(d);
  c.std_difference = sample_std(d, c.mean_difference);
  const double half = kZ95 * c.std_difference / std::sqrt(static_cast<double>(n));
  c.ci95 = {c.mean_difference - half, c.mean_difference + half};
  return c;
}

}  // namespace flatquad::cli::campaign

// Random numbers of a Monte Carlo campaign (docs/campaign.md, "Determinism"): stateless streams
// and the four distributions of `sample:` and `parameters:`.
//
// Everything a run draws is a pure function of (campaign seed, run index, stream name):
//   run_seed(S, i)   = the (i+1)-th output of SplitMix64 seeded with S, computed directly:
//                      mix(S + (i + 1) gamma);
//   stream(r, name)  = key mix(r XOR FNV-1a-64(name)); its j-th number is mix(key + (j + 1) gamma)
// (mix and gamma are SplitMix64's finalizer and increment; Steele, Lea and Flood, OOPSLA 2014).
// Every sampled value takes the first number of its own stream, so adding or removing another
// sampled key changes no other key's draws. The distributions are our own code (inverse CDFs,
// no std::*_distribution, whose algorithms differ between standard libraries); the only libm
// calls are log, exp, sqrt and erfc.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace flatquad::cli::campaign {

/// SplitMix64's increment (the golden ratio in 64 bits).
inline constexpr std::uint64_t kSplitMixGamma = 0x9e3779b97f4a7c15ULL;

/// SplitMix64's output function (a bijection of 64-bit words).
constexpr std::uint64_t splitmix64_mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// FNV-1a, 64 bits, of the bytes of `s`.
std::uint64_t fnv1a64(const std::string& s);

/// The seed of run `index` of a campaign with seed `campaign_seed`.
constexpr std::uint64_t run_seed(std::uint64_t campaign_seed, std::uint64_t index) {
  return splitmix64_mix(campaign_seed + (index + 1) * kSplitMixGamma);
}

/// One named stream of a run: a counter-based generator (number j is a function of the key and
/// j only).
class Stream {
 public:
  Stream(std::uint64_t run_seed, const std::string& name)
      : key_(splitmix64_mix(run_seed ^ fnv1a64(name))) {}

  /// The next 64-bit number.
  std::uint64_t next() { return splitmix64_mix(key_ + (++counter_) * kSplitMixGamma); }
  /// Uniform on [0, 1): the top 53 bits of next() times 2^-53.
  double uniform01();
  /// Uniform on (0, 1): (top 53 bits + 1/2) 2^-53; never 0 or 1 (for inverse CDFs).
  double open01();
  /// Uniform on {0, ..., n - 1} (n >= 1): floor(next() n / 2^64), a bias below n / 2^64.
  std::size_t index(std::size_t n);

 private:
  std::uint64_t key_;
  std::uint64_t counter_ = 0;
};

/// The standard normal CDF Phi(x) = erfc(-x / sqrt 2) / 2.
double normal_cdf(double x);
/// Its complement 1 - Phi(x) = erfc(x / sqrt 2) / 2, accurate in the upper tail.
double normal_ccdf(double x);
/// The standard normal quantile Phi^-1(p) for p in (0, 1): Acklam's rational approximation
/// (relative error 1.2e-9) and one Halley step on erfc, which brings it to a few ulps.
double normal_quantile(double p);

/// A distribution of `sample:` or `parameters:` (docs/campaign.md, "Distributions").
struct Distribution {
  enum class Kind { kUniform, kNormal, kLognormal, kChoice };
  Kind kind = Kind::kUniform;
  /// uniform: [a, b]; normal: mean a, standard deviation b; lognormal: mu a, sigma b of the log.
  double a = 0.0;
  double b = 0.0;
  /// normal and lognormal: truncated to [lo, hi] (in value space), by inverse CDF (no rejection).
  bool truncated = false;
  double lo = 0.0;
  double hi = 0.0;
  std::size_t choices = 0;  ///< choice: the number of items

  /// The value of a numeric distribution from one open01() of `s` (uniform: one uniform01()).
  double draw(Stream& s) const;
  /// The item of a choice: one index() of `s`.
  std::size_t draw_choice(Stream& s) const { return s.index(choices); }
  /// A value typical of the distribution, for the campaign's load-time check: the midpoint of
  /// a uniform, the mean (normal) or exp(mu) (lognormal) clamped to the truncation interval.
  double central() const;
  /// normal and lognormal: the probability of [lo, hi] under the untruncated distribution (1
  /// when not truncated); the loader refuses a truncation whose probability is 0 in doubles.
  double truncated_mass() const;
};

}  // namespace flatquad::cli::campaign

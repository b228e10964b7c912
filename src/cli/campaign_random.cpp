// Campaign random numbers; see campaign_random.hpp.
#include "campaign_random.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace flatquad::cli::campaign {

namespace {

constexpr double kTwoPow53Inverse = 1.0 / 9007199254740992.0;  // 2^-53
constexpr double kSqrt2 = 1.41421356237309504880;
constexpr double kSqrt2Pi = 2.50662827463100050242;

// A standard normal truncated to [za, zb] (za <= zb, either may be infinite) by inverse CDF
// from one u in (0, 1). In the upper tail (za >= 0) the complement is used so that the
// probabilities keep their precision.
double truncated_standard_normal(double u, double za, double zb) {
  double x = 0.0;
  if (za >= 0.0) {
    const double q_hi = normal_ccdf(za), q_lo = normal_ccdf(zb);
    const double q = q_lo + u * (q_hi - q_lo);
    x = q > 0.0 ? -normal_quantile(q) : zb;
  } else {
    const double p_lo = normal_cdf(za), p_hi = normal_cdf(zb);
    const double p = p_lo + u * (p_hi - p_lo);
    x = p <= 0.0 ? za : (p >= 1.0 ? zb : normal_quantile(p));
  }
  return std::clamp(x, za, zb);
}

// The standardized truncation interval of a normal (mean, std) on [lo, hi].
void standardized(double mean, double std_dev, double lo, double hi, double* za, double* zb) {
  *za = (lo - mean) / std_dev;
  *zb = (hi - mean) / std_dev;
}

}  // namespace

std::uint64_t fnv1a64(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

double Stream::uniform01() { return static_cast<double>(next() >> 11) * kTwoPow53Inverse; }

double Stream::open01() { return (static_cast<double>(next() >> 11) + 0.5) * kTwoPow53Inverse; }

__extension__ typedef unsigned __int128 Uint128;  // GCC and Clang; exact 64 x 64 -> 128 bits

std::size_t Stream::index(std::size_t n) {
  const Uint128 product = static_cast<Uint128>(next()) * n;
  return static_cast<std::size_t>(product >> 64);
}

double normal_cdf(double x) { return 0.5 * std::erfc(-x / kSqrt2); }

double normal_ccdf(double x) { return 0.5 * std::erfc(x / kSqrt2); }

double normal_quantile(double p) {
  if (!(p > 0.0)) return -std::numeric_limits<double>::infinity();
  if (!(p < 1.0)) return std::numeric_limits<double>::infinity();
  // P. J. Acklam's algorithm (2003): rational approximations in a central region and two tails.
  static const double a[6] = {-3.969683028665376e+01, 2.209460984245205e+02,
                              -2.759285104469687e+02, 1.383577518672690e+02,
                              -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[5] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                              6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[6] = {-7.784894002430293e-03, -3.223964580411365e-01,
                              -2.400758277161838e+00, -2.549732539343734e+00,
                              4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[4] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                              3.754408661907416e+00};
  constexpr double p_low = 0.02425;
  double x = 0.0;
  if (p < p_low) {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  } else if (p <= 1.0 - p_low) {
    const double q = p - 0.5;
    const double r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  } else {
    const double q = std::sqrt(-2.0 * std::log1p(-p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  // One Halley step on Phi(x) - p (Acklam's refinement). In the upper half the error is taken
  // on the complement, which erfc gives without cancellation.
  const double e = p < 0.5 ? normal_cdf(x) - p : (1.0 - p) - normal_ccdf(x);
  const double u = e * kSqrt2Pi * std::exp(0.5 * x * x);
  if (std::isfinite(u)) x -= u / (1.0 + 0.5 * x * u);
  return x;
}

double Distribution::draw(Stream& s) const {
  switch (kind) {
    case Kind::kUniform:
      return a == b ? a : a + (b - a) * s.uniform01();
    case Kind::kNormal:
    case Kind::kLognormal: {
      const double u = s.open01();
      if (b == 0.0) return kind == Kind::kNormal ? a : std::exp(a);
      double x = 0.0;
      if (truncated) {
        double za = 0.0, zb = 0.0;
        if (kind == Kind::kNormal) {
          standardized(a, b, lo, hi, &za, &zb);
        } else {
          standardized(a, b, lo > 0.0 ? std::log(lo) : -std::numeric_limits<double>::infinity(),
                       std::log(hi), &za, &zb);
        }
        x = truncated_standard_normal(u, za, zb);
      } else {
        x = u < 0.5 ? normal_quantile(u) : -normal_quantile(1.0 - u);
      }
      double v = kind == Kind::kNormal ? a + b * x : std::exp(a + b * x);
      if (truncated) v = std::clamp(v, lo, hi);
      return v;
    }
    case Kind::kChoice:
      return static_cast<double>(draw_choice(s));
  }
  return 0.0;
}

double Distribution::central() const {
  switch (kind) {
    case Kind::kUniform:
      return 0.5 * (a + b);
    case Kind::kNormal:
      return truncated ? std::clamp(a, lo, hi) : a;
    case Kind::kLognormal:
      return truncated ? std::clamp(std::exp(a), lo, hi) : std::exp(a);
    case Kind::kChoice:
      return 0.0;
  }
  return 0.0;
}

double Distribution::truncated_mass() const {
  if (!truncated || (kind != Kind::kNormal && kind != Kind::kLognormal)) return 1.0;
  const double mean = a, std_dev = b;
  double l = lo, h = hi;
  if (kind == Kind::kLognormal) {
    l = lo > 0.0 ? std::log(lo) : -std::numeric_limits<double>::infinity();
    h = std::log(hi);
  }
  if (std_dev == 0.0) return (mean >= l && mean <= h) ? 1.0 : 0.0;
  double za = 0.0, zb = 0.0;
  standardized(mean, std_dev, l, h, &za, &zb);
  return za >= 0.0 ? normal_ccdf(za) - normal_ccdf(zb) : normal_cdf(zb) - normal_cdf(za);
}

}  // namespace flatquad::cli::campaign

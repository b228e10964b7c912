// Dual2<N>: forward-mode automatic differentiation to second order in N variables.
//
// A Dual2 carries a value, its gradient and its (symmetric) Hessian with respect to N independent
// variables, and propagates all three exactly through arithmetic and elementary functions. The
// planner evaluates every pointwise constraint and cost term (obstacle level sets, exact flatness
// maps of attitude, rates and inputs) on Dual2 numbers, so the Jacobian and the Hessian of the
// Lagrangian handed to the solvers are exact, not finite differences.
//
// Storage is fixed-size (no allocation). The Hessian keeps its lower triangle, row-major:
// entry (i, j) with i >= j lives at i * (i + 1) / 2 + j. Cost per operation is O(N^2), so callers
// keep N to the handful of jet entries a function really depends on.
#pragma once

#include <array>
#include <cmath>
#include <type_traits>

#include "flatquad/detail/autodiff/dual_arithmetic.hpp"

namespace flatquad::autodiff {

template <int N>
struct Dual2 {
  static_assert(N >= 1, "Dual2 needs at least one variable");
  static constexpr int kSize = N;
  static constexpr int kHessianSize = N * (N + 1) / 2;

  double v = 0.0;                        ///< value
  std::array<double, N> g{};             ///< gradient
  std::array<double, kHessianSize> h{};  ///< Hessian, lower triangle, row-major

  Dual2() = default;
  /*implicit*/ Dual2(double value) : v(value) {}  // NOLINT: constants mix freely

  /// The independent variable number `index` (0-based) at `value`.
  static Dual2 variable(double value, int index) {
    Dual2 d(value);
    d.g[static_cast<std::size_t>(index)] = 1.0;
    return d;
  }

  static constexpr int hessian_index(int i, int j) {
    return i >= j ? i * (i + 1) / 2 + j : j * (j + 1) / 2 + i;
  }
  double hessian(int i, int j) const { return h[static_cast<std::size_t>(hessian_index(i, j))]; }

  Dual2& operator+=(const Dual2& o) {
    v += o.v;
    for (int i = 0; i < N; ++i) g[i] += o.g[i];
    for (int k = 0; k < kHessianSize; ++k) h[k] += o.h[k];
    return *this;
  }
  Dual2& operator-=(const Dual2& o) {
    v -= o.v;
    for (int i = 0; i < N; ++i) g[i] -= o.g[i];
    for (int k = 0; k < kHessianSize; ++k) h[k] -= o.h[k];
    return *this;
  }
  Dual2& operator+=(double c) {
    v += c;
    return *this;
  }
  Dual2& operator-=(double c) {
    v -= c;
    return *this;
  }
  Dual2& operator*=(double c) {
    v *= c;
    for (int i = 0; i < N; ++i) g[i] *= c;
    for (int k = 0; k < kHessianSize; ++k) h[k] *= c;
    return *this;
  }
  Dual2& operator/=(double c) { return *this *= (1.0 / c); }
  Dual2& operator*=(const Dual2& o);
  Dual2& operator/=(const Dual2& o);
};

/// Dual2 takes the shared operators of dual_arithmetic.hpp.
template <int N>
struct is_dual<Dual2<N>> : std::true_type {};

/// Value of a double or a Dual2, for branches in code templated on the scalar type.
inline double value_of(double x) { return x; }
template <int N>
double value_of(const Dual2<N>& x) {
  return x.v;
}

namespace detail {

// r = f(a) with f(a.v) = f0, f'(a.v) = f1, f''(a.v) = f2.
template <int N>
Dual2<N> chain(const Dual2<N>& a, double f0, double f1, double f2) {
  Dual2<N> r;
  r.v = f0;
  for (int i = 0; i < N; ++i) r.g[i] = f1 * a.g[i];
  int k = 0;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j <= i; ++j, ++k) r.h[k] = f1 * a.h[k] + f2 * a.g[i] * a.g[j];
  }
  return r;
}

// r = f(a, b) with value f0, first partials fa, fb and second partials faa, fab, fbb.
template <int N>
Dual2<N> chain2(const Dual2<N>& a, const Dual2<N>& b, double f0, double fa, double fb, double faa,
                double fab, double fbb) {
  Dual2<N> r;
  r.v = f0;
  for (int i = 0; i < N; ++i) r.g[i] = fa * a.g[i] + fb * b.g[i];
  int k = 0;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j <= i; ++j, ++k) {
      r.h[k] = fa * a.h[k] + fb * b.h[k] + faa * a.g[i] * a.g[j] + fbb * b.g[i] * b.g[j] +
               fab * (a.g[i] * b.g[j] + b.g[i] * a.g[j]);
    }
  }
  return r;
}

}  // namespace detail

template <int N>
Dual2<N>& Dual2<N>::operator*=(const Dual2<N>& o) {
  *this = detail::chain2(*this, o, v * o.v, o.v, v, 0.0, 1.0, 0.0);
  return *this;
}
template <int N>
Dual2<N>& Dual2<N>::operator/=(const Dual2<N>& o) {
  const double inv = 1.0 / o.v;
  const double q = v * inv;
  // f(a, b) = a / b: fa = 1/b, fb = -a/b^2, faa = 0, fab = -1/b^2, fbb = 2a/b^3
  *this = detail::chain2(*this, o, q, inv, -q * inv, 0.0, -inv * inv, 2.0 * q * inv * inv);
  return *this;
}

template <int N>
Dual2<N> operator/(double c, const Dual2<N>& a) {
  const double inv = 1.0 / a.v;
  return detail::chain(a, c * inv, -c * inv * inv, 2.0 * c * inv * inv * inv);
}

template <int N>
Dual2<N> sqrt(const Dual2<N>& a) {
  const double s = std::sqrt(a.v);
  return detail::chain(a, s, 0.5 / s, -0.25 / (s * a.v));
}
template <int N>
Dual2<N> sin(const Dual2<N>& a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return detail::chain(a, s, c, -s);
}
template <int N>
Dual2<N> cos(const Dual2<N>& a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return detail::chain(a, c, -s, -c);
}
template <int N>
Dual2<N> tan(const Dual2<N>& a) {
  const double t = std::tan(a.v);
  const double d = 1.0 + t * t;
  return detail::chain(a, t, d, 2.0 * t * d);
}
template <int N>
Dual2<N> exp(const Dual2<N>& a) {
  const double e = std::exp(a.v);
  return detail::chain(a, e, e, e);
}
template <int N>
Dual2<N> log(const Dual2<N>& a) {
  return detail::chain(a, std::log(a.v), 1.0 / a.v, -1.0 / (a.v * a.v));
}
template <int N>
Dual2<N> atan(const Dual2<N>& a) {
  const double d = 1.0 / (1.0 + a.v * a.v);
  return detail::chain(a, std::atan(a.v), d, -2.0 * a.v * d * d);
}
template <int N>
Dual2<N> asin(const Dual2<N>& a) {
  const double w = 1.0 - a.v * a.v;
  const double d = 1.0 / std::sqrt(w);
  return detail::chain(a, std::asin(a.v), d, a.v * d / w);
}
template <int N>
Dual2<N> abs(const Dual2<N>& a) {
  return a.v < 0.0 ? -a : a;
}
/// |a|^p for real p > 0; smooth at 0 to second order when p >= 2.
template <int N>
Dual2<N> pow_abs(const Dual2<N>& a, double p) {
  const double x = std::abs(a.v);
  if (x == 0.0) {
    const double f2 = (p == 2.0) ? 2.0 : 0.0;
    return detail::chain(a, 0.0, 0.0, f2);
  }
  const double sign = a.v < 0.0 ? -1.0 : 1.0;
  const double f0 = std::pow(x, p);
  const double f1 = sign * p * f0 / x;
  const double f2 = p * (p - 1.0) * f0 / (x * x);
  return detail::chain(a, f0, f1, f2);
}
inline double pow_abs(double a, double p) { return std::pow(std::abs(a), p); }

/// atan2(y, x), with the partial derivatives of the two-argument arctangent.
template <int N>
Dual2<N> atan2(const Dual2<N>& y, const Dual2<N>& x) {
  const double s = x.v * x.v + y.v * y.v;
  const double is = 1.0 / s;
  const double is2 = is * is;
  // f(y, x): fy = x/s, fx = -y/s, fyy = -2xy/s^2, fxx = 2xy/s^2, fyx = (y^2 - x^2)/s^2
  return detail::chain2(y, x, std::atan2(y.v, x.v), x.v * is, -y.v * is, -2.0 * x.v * y.v * is2,
                        (y.v * y.v - x.v * x.v) * is2, 2.0 * x.v * y.v * is2);
}

}  // namespace flatquad::autodiff

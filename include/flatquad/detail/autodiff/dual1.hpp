// Dual1<N>: forward-mode automatic differentiation to first order in N variables.
//
// The gradient-only companion of Dual2 (dual2.hpp): a value and its gradient with respect to N
// independent variables, propagated exactly through arithmetic and the elementary functions the
// point functions use (sqrt, log, exp, atan2). The planner's NLP evaluates its rows on Dual1 when
// no solver has asked for the Hessian (NLopt's algorithms are quasi-Newton), which costs O(N) per
// operation instead of Dual2's O(N^2). Same chain rules as Dual2, so gradients agree to rounding
// (tested). Storage is fixed-size (no allocation).
#pragma once

#include <array>
#include <cmath>
#include <type_traits>

#include "flatquad/detail/autodiff/dual_arithmetic.hpp"

namespace flatquad::autodiff {

template <int N>
struct Dual1 {
  static_assert(N >= 1, "Dual1 needs at least one variable");
  static constexpr int kSize = N;

  double v = 0.0;             ///< value
  std::array<double, N> g{};  ///< gradient

  Dual1() = default;
  /*implicit*/ Dual1(double value) : v(value) {}  // NOLINT: constants mix freely

  /// The independent variable number `index` (0-based) at `value`.
  static Dual1 variable(double value, int index) {
    Dual1 d(value);
    d.g[static_cast<std::size_t>(index)] = 1.0;
    return d;
  }

  Dual1& operator+=(const Dual1& o) {
    v += o.v;
    for (int i = 0; i < N; ++i) g[i] += o.g[i];
    return *this;
  }
  Dual1& operator-=(const Dual1& o) {
    v -= o.v;
    for (int i = 0; i < N; ++i) g[i] -= o.g[i];
    return *this;
  }
  Dual1& operator+=(double c) {
    v += c;
    return *this;
  }
  Dual1& operator-=(double c) {
    v -= c;
    return *this;
  }
  Dual1& operator*=(double c) {
    v *= c;
    for (int i = 0; i < N; ++i) g[i] *= c;
    return *this;
  }
  Dual1& operator/=(double c) { return *this *= (1.0 / c); }
  Dual1& operator*=(const Dual1& o) {
    for (int i = 0; i < N; ++i) g[i] = g[i] * o.v + v * o.g[i];
    v *= o.v;
    return *this;
  }
  Dual1& operator/=(const Dual1& o) {
    const double inv = 1.0 / o.v;
    const double q = v * inv;
    for (int i = 0; i < N; ++i) g[i] = (g[i] - q * o.g[i]) * inv;
    v = q;
    return *this;
  }
};

/// Dual1 takes the shared operators of dual_arithmetic.hpp.
template <int N>
struct is_dual<Dual1<N>> : std::true_type {};

template <int N>
double value_of(const Dual1<N>& x) {
  return x.v;
}

namespace detail {
/// f(a) with f' = d1 at a.v: the chain rule.
template <int N>
Dual1<N> chain1(const Dual1<N>& a, double f0, double d1) {
  Dual1<N> r(f0);
  for (int i = 0; i < N; ++i) r.g[i] = d1 * a.g[i];
  return r;
}
}  // namespace detail

template <int N>
Dual1<N> operator/(double c, const Dual1<N>& a) {
  const double inv = 1.0 / a.v;
  return detail::chain1(a, c * inv, -c * inv * inv);
}
template <int N>
Dual1<N> sqrt(const Dual1<N>& a) {
  const double s = std::sqrt(a.v);
  return detail::chain1(a, s, 0.5 / s);
}
template <int N>
Dual1<N> log(const Dual1<N>& a) {
  return detail::chain1(a, std::log(a.v), 1.0 / a.v);
}
template <int N>
Dual1<N> exp(const Dual1<N>& a) {
  const double e = std::exp(a.v);
  return detail::chain1(a, e, e);
}
/// atan2(y, x) with d/dy = x / (x^2 + y^2), d/dx = -y / (x^2 + y^2).
template <int N>
Dual1<N> atan2(const Dual1<N>& y, const Dual1<N>& x) {
  const double r2 = x.v * x.v + y.v * y.v;
  Dual1<N> out(std::atan2(y.v, x.v));
  const double dy = x.v / r2, dx = -y.v / r2;
  for (int i = 0; i < N; ++i) out.g[i] = dy * y.g[i] + dx * x.g[i];
  return out;
}
template <int N>
Dual1<N> atan2(const Dual1<N>& y, double x) {
  return atan2(y, Dual1<N>(x));
}
template <int N>
Dual1<N> atan2(double y, const Dual1<N>& x) {
  return atan2(Dual1<N>(y), x);
}

}  // namespace flatquad::autodiff

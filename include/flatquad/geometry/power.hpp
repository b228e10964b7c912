// |a|^p for p >= 2: the one kernel of the superellipsoid obstacles (geometry/superellipsoid.hpp),
// for doubles and for autodiff numbers (value, gradient, Hessian).
//
// Two methods, the same function: PowerMethod::kStdPow evaluates std::pow (the reference);
// kIntegerSquaring evaluates integer exponents in [2, 64] (the paper's 2 and 10) by repeated
// squaring, about ten times faster, and agrees with the reference to a few ulps (tested in
// tests/geometry). Each caller picks one and keeps it, so its results stay bit for bit: the flat
// planner's NLP rows and dense check square, the full-collocation baseline and the distance
// computations use std::pow.
#pragma once

#include <cmath>

#include "flatquad/detail/autodiff/dual1.hpp"
#include "flatquad/detail/autodiff/dual2.hpp"

namespace flatquad {

enum class PowerMethod {
  kStdPow,           ///< std::pow(|a|, p): the reference
  kIntegerSquaring,  ///< repeated squaring when p is an integer in [2, 64], std::pow otherwise
};

/// An exponent p >= 2 with its class found once: `squarings` = p - 2 when p is an integer in
/// [2, 64], -1 otherwise. Implicit from a double, so pow_abs<M>(a, 10.0) reads naturally; code
/// that evaluates the same exponent many times keeps the Exponent.
struct Exponent {
  double p = 2.0;
  int squarings = 0;
  Exponent(double exponent)  // NOLINT(google-explicit-constructor): a classified double
      : p(exponent),
        squarings(exponent == std::floor(exponent) && exponent >= 2.0 && exponent <= 64.0
                      ? static_cast<int>(exponent) - 2
                      : -1) {}
};

namespace detail {

// x^n for a small non-negative integer n, by repeated squaring.
inline double integer_power(double x, int n) {
  double r = 1.0;
  while (n > 0) {
    if (n & 1) r *= x;
    x *= x;
    n >>= 1;
  }
  return r;
}

// x^(p - 2) for x > 0 by repeated squaring (integer p) or std::pow. The case p = 10 is spelled
// out: the same three squarings integer_power(x, 8) performs, without its loop.
inline double power_minus_two(double x, const Exponent& e) {
  switch (e.squarings) {
    case -1:
      return std::pow(x, e.p - 2.0);
    case 0:
      return 1.0;
    case 8: {
      const double x2 = x * x, x4 = x2 * x2;
      return x4 * x4;
    }
    default:
      return integer_power(x, e.squarings);
  }
}

// |a|^p by repeated squaring with its first and second derivatives (p >= 2: smooth at 0).
inline void pow_abs_with_derivatives(double a, const Exponent& e, double* f0, double* f1,
                                     double* f2) {
  const double x = std::abs(a);
  const double sign = a < 0.0 ? -1.0 : 1.0;
  const double p = e.p;
  if (x == 0.0) {
    *f0 = 0.0;
    *f1 = 0.0;
    *f2 = p == 2.0 ? 2.0 : 0.0;
    return;
  }
  const double xm2 = power_minus_two(x, e);
  *f2 = p * (p - 1.0) * xm2;
  *f1 = sign * p * xm2 * x;
  *f0 = xm2 * x * x;
}

}  // namespace detail

/// |a|^p (p >= 2) for a double.
template <PowerMethod M = PowerMethod::kIntegerSquaring>
double pow_abs(double a, const Exponent& e) {
  if constexpr (M == PowerMethod::kStdPow) {
    return std::pow(std::abs(a), e.p);
  } else {
    const double x = std::abs(a);
    if (x == 0.0) return 0.0;
    return detail::power_minus_two(x, e) * x * x;
  }
}

/// |a|^p with its gradient (autodiff::Dual1).
template <PowerMethod M = PowerMethod::kIntegerSquaring, int N>
autodiff::Dual1<N> pow_abs(const autodiff::Dual1<N>& a, const Exponent& e) {
  static_assert(M == PowerMethod::kIntegerSquaring, "Dual1: only the squaring form is used");
  double f0, f1, f2;
  detail::pow_abs_with_derivatives(a.v, e, &f0, &f1, &f2);
  return autodiff::detail::chain1(a, f0, f1);
}

/// |a|^p with its gradient and Hessian (autodiff::Dual2).
template <PowerMethod M = PowerMethod::kIntegerSquaring, int N>
autodiff::Dual2<N> pow_abs(const autodiff::Dual2<N>& a, const Exponent& e) {
  if constexpr (M == PowerMethod::kStdPow) {
    return autodiff::pow_abs(a, e.p);
  } else {
    double f0, f1, f2;
    detail::pow_abs_with_derivatives(a.v, e, &f0, &f1, &f2);
    return autodiff::detail::chain(a, f0, f1, f2);
  }
}

}  // namespace flatquad

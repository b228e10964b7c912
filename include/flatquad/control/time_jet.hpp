// TimeJet<N>: a number with its first N time derivatives (truncated Taylor arithmetic).
//
// The robust term needs v_r3' and v_r3'' "along the error model" e' = H e + J v_r (ERRATA items
// 20, 21). Writing v_r once as a function template and evaluating it on TimeJet<1> and
// TimeJet<2> inputs (e, e', e'') gives those derivatives exactly, by the Leibniz rule, without a
// hand-expanded formula per saturation and form. N = 0 is a plain value. Never allocates.
// ERRATA n cites item n of docs/errata.md, the list of the paper's misprints.
#pragma once

#include <array>
#include <cmath>

namespace flatquad {

template <int N>
struct TimeJet {
  static_assert(N >= 0 && N <= 2, "TimeJet supports up to the second derivative");
  std::array<double, N + 1> d{};  ///< d[k] = k-th time derivative

  TimeJet() = default;
  /// A constant (all derivatives zero).
  TimeJet(double value) { d[0] = value; }  // NOLINT(google-explicit-constructor): constants mix in

  double value() const { return d[0]; }
  double operator[](int k) const { return d[static_cast<std::size_t>(k)]; }
  double& operator[](int k) { return d[static_cast<std::size_t>(k)]; }

  TimeJet& operator+=(const TimeJet& b) {
    for (int k = 0; k <= N; ++k) (*this)[k] += b[k];
    return *this;
  }
  TimeJet& operator-=(const TimeJet& b) {
    for (int k = 0; k <= N; ++k) (*this)[k] -= b[k];
    return *this;
  }
};

template <int N>
TimeJet<N> operator+(TimeJet<N> a, const TimeJet<N>& b) {
  return a += b;
}
template <int N>
TimeJet<N> operator-(TimeJet<N> a, const TimeJet<N>& b) {
  return a -= b;
}
template <int N>
TimeJet<N> operator-(TimeJet<N> a) {
  for (int k = 0; k <= N; ++k) a[k] = -a[k];
  return a;
}
template <int N>
TimeJet<N> operator*(double s, TimeJet<N> a) {
  for (int k = 0; k <= N; ++k) a[k] *= s;
  return a;
}
template <int N>
TimeJet<N> operator*(TimeJet<N> a, double s) {
  return s * a;
}
template <int N>
TimeJet<N> operator+(TimeJet<N> a, double s) {
  a[0] += s;
  return a;
}
template <int N>
TimeJet<N> operator+(double s, TimeJet<N> a) {
  a[0] += s;
  return a;
}
template <int N>
TimeJet<N> operator-(TimeJet<N> a, double s) {
  a[0] -= s;
  return a;
}

/// Leibniz rule: (ab)' = a'b + ab', (ab)'' = a''b + 2a'b' + ab''.
template <int N>
TimeJet<N> operator*(const TimeJet<N>& a, const TimeJet<N>& b) {
  TimeJet<N> c;
  c[0] = a[0] * b[0];
  if constexpr (N >= 1) c[1] = a[1] * b[0] + a[0] * b[1];
  if constexpr (N >= 2) c[2] = a[2] * b[0] + 2.0 * a[1] * b[1] + a[0] * b[2];
  return c;
}

/// c = a / b:  c' = (a' - c b') / b,  c'' = (a'' - 2 c' b' - c b'') / b.
template <int N>
TimeJet<N> operator/(const TimeJet<N>& a, const TimeJet<N>& b) {
  TimeJet<N> c;
  c[0] = a[0] / b[0];
  if constexpr (N >= 1) c[1] = (a[1] - c[0] * b[1]) / b[0];
  if constexpr (N >= 2) c[2] = (a[2] - 2.0 * c[1] * b[1] - c[0] * b[2]) / b[0];
  return c;
}

/// s = sqrt(a):  s' = a' / (2 s),  s'' = (a'' - 2 s'^2) / (2 s). At a = 0 the derivatives are
/// set to zero (a one-sided choice; used only for norms, which are then at a kink).
template <int N>
TimeJet<N> sqrt(const TimeJet<N>& a) {
  TimeJet<N> s;
  s[0] = std::sqrt(a[0]);
  if (!(s[0] > 0.0)) return s;
  if constexpr (N >= 1) s[1] = a[1] / (2.0 * s[0]);
  if constexpr (N >= 2) s[2] = (a[2] - 2.0 * s[1] * s[1]) / (2.0 * s[0]);
  return s;
}

/// |a|, branching on the value (derivatives of the active branch).
template <int N>
TimeJet<N> abs(const TimeJet<N>& a) {
  return a[0] < 0.0 ? -a : a;
}

// Plain-double overloads so the same templates run on double.
inline double value_of(double a) { return a; }
template <int N>
double value_of(const TimeJet<N>& a) {
  return a[0];
}

}  // namespace flatquad

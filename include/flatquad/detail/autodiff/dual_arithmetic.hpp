// The arithmetic and comparison operators every dual number type shares (Dual1, Dual2), written
// once. Each operator delegates to the type's own compound assignments (+=, -=, *=, /= with the
// type and with double), so the types differ only in those and in their chain rules (division of
// a constant by a dual, the elementary functions), which stay with each type. Comparisons read
// the value. A type opts in by specializing is_dual.
#pragma once

#include <type_traits>

namespace flatquad::autodiff {

template <class T>
struct is_dual : std::false_type {};
template <class T>
inline constexpr bool is_dual_v = is_dual<T>::value;
/// D when D is a dual number type (the operators below exist only for those).
template <class D, class R = D>
using if_dual = std::enable_if_t<is_dual_v<D>, R>;

template <class D>
if_dual<D> operator+(D a, const D& b) {
  return a += b;
}
template <class D>
if_dual<D> operator-(D a, const D& b) {
  return a -= b;
}
template <class D>
if_dual<D> operator*(D a, const D& b) {
  return a *= b;
}
template <class D>
if_dual<D> operator/(D a, const D& b) {
  return a /= b;
}
template <class D>
if_dual<D> operator+(D a, double c) {
  return a += c;
}
template <class D>
if_dual<D> operator+(double c, D a) {
  return a += c;
}
template <class D>
if_dual<D> operator-(D a, double c) {
  return a -= c;
}
template <class D>
if_dual<D> operator*(D a, double c) {
  return a *= c;
}
template <class D>
if_dual<D> operator*(double c, D a) {
  return a *= c;
}
template <class D>
if_dual<D> operator/(D a, double c) {
  return a /= c;
}
template <class D>
if_dual<D> operator-(D a) {
  return a *= -1.0;
}
template <class D>
if_dual<D> operator+(const D& a) {
  return a;
}
template <class D>
if_dual<D> operator-(double c, const D& a) {
  D r = -a;
  return r += c;
}

template <class D>
if_dual<D, bool> operator<(const D& a, const D& b) {
  return a.v < b.v;
}
template <class D>
if_dual<D, bool> operator>(const D& a, const D& b) {
  return a.v > b.v;
}
template <class D>
if_dual<D, bool> operator<(const D& a, double b) {
  return a.v < b;
}
template <class D>
if_dual<D, bool> operator>(const D& a, double b) {
  return a.v > b;
}

}  // namespace flatquad::autodiff

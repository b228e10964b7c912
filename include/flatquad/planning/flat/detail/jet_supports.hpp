// The tau-jets of the flat outputs at the flat NLP's instants, as affine functions of its free
// variables y (the spline's local support: about r variables per axis and instant).
//
// At instant tau, d^k/dtau^k of axis a is s_k = offset[k] + sum_v coef[k][v] y[var v], from the
// basis derivatives at tau and the control-point map alpha = G y + g0. Built once per NLP
// (instant_of() for every row and quadrature point, then finish()); evaluate() fills the jets of
// every instant at a point without allocating.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <map>
#include <vector>

#include "flatquad/planning/flat/detail/control_point_map.hpp"
#include "flatquad/spline/bspline.hpp"
#include "flatquad/spline/knot_vector.hpp"

namespace flatquad::detail {

class JetSupports {
 public:
  static constexpr int kOrders = 5;  // jet orders 0..4

  /// The tau-jets of one axis at one instant: s_k = offset[k] + sum_v coef[k][v] y[var v].
  struct AxisSupport {
    int var_begin = 0, var_count = 0;  ///< into vars()
    int coef_begin = 0;                ///< into coefs(), kOrders * var_count, by order
    std::array<double, kOrders> offset{};
  };

  /// `num_variables` bounds the y indices (scratch size).
  JetSupports() = default;
  JetSupports(const KnotVector& knots, int num_variables) : knots_(knots), n_(num_variables) {}

  /// The instant at tau, added with its supports through `map` when new (construction only).
  int instant_of(double tau, const ControlPointMap& map) {
    const auto it = instant_index_.find(tau);
    if (it != instant_index_.end()) return it->second;
    const int index = static_cast<int>(instant_index_.size());
    instant_index_.emplace(tau, index);
    const int r = knots_.order(), nc = knots_.num_control_points();
    std::array<double, kOrders * kMaxSplineOrder> b{};
    const int first = basis_derivatives(knots_, tau, kOrders - 1, b.data());
    // dense scratch indexed by variable (construction only): the same sums, in the same order,
    // as a map keyed by variable, without a node allocation per entry
    if (scratch_.size() != static_cast<std::size_t>(n_)) {
      scratch_.assign(static_cast<std::size_t>(n_), {});
      touched_.assign(static_cast<std::size_t>(n_), 0);
    }
    std::vector<int>& used = used_;
    for (int a = 0; a < 3; ++a) {
      // support: union of the dependencies of the r control points in the span
      used.clear();
      AxisSupport s;
      for (int j = 0; j < r; ++j) {
        const ControlPointDependency& d =
            map.dependency[static_cast<std::size_t>(a * nc + first + j)];
        for (std::size_t q = 0; q < d.vars.size(); ++q) {
          const auto v = static_cast<std::size_t>(d.vars[q]);
          if (!touched_[v]) {
            touched_[v] = 1;
            scratch_[v] = {};
            used.push_back(d.vars[q]);
          }
        }
        for (int k = 0; k < kOrders; ++k) {
          const double bk = b[static_cast<std::size_t>(k * r + j)];
          s.offset[static_cast<std::size_t>(k)] += bk * d.offset;
          for (std::size_t q = 0; q < d.vars.size(); ++q) {
            scratch_[static_cast<std::size_t>(d.vars[q])][static_cast<std::size_t>(k)] +=
                bk * d.coefs[q];
          }
        }
      }
      std::sort(used.begin(), used.end());
      s.var_begin = static_cast<int>(vars_.size());
      s.var_count = static_cast<int>(used.size());
      s.coef_begin = static_cast<int>(coefs_.size());
      for (int v : used) vars_.push_back(v);
      for (int k = 0; k < kOrders; ++k) {
        for (int v : used) {
          coefs_.push_back(scratch_[static_cast<std::size_t>(v)][static_cast<std::size_t>(k)]);
        }
      }
      for (int v : used) touched_[static_cast<std::size_t>(v)] = 0;
      supports_.push_back(s);
    }
    return index;
  }

  /// Ends construction: frees the scratch, sizes the jets.
  void finish() {
    jets_.assign(supports_.size() * kOrders, 0.0);
    scratch_ = {};
    touched_ = {};
    used_ = {};
  }

  const AxisSupport& support(int instant, int axis) const {
    return supports_[static_cast<std::size_t>(instant * 3 + axis)];
  }
  /// Variable q of a support.
  int var(const AxisSupport& s, int q) const {
    return vars_[static_cast<std::size_t>(s.var_begin + q)];
  }
  /// Coefficient of its variable q in the order-k entry.
  double coef(const AxisSupport& s, int order, int q) const {
    return coefs_[static_cast<std::size_t>(s.coef_begin + order * s.var_count + q)];
  }

  /// The tau-jets of every instant at y = x.
  void evaluate(const double* x) {
    for (std::size_t s = 0; s < supports_.size(); ++s) {
      const AxisSupport& sup = supports_[s];
      const int* vars = vars_.data() + sup.var_begin;
      for (int k = 0; k < kOrders; ++k) {
        const double* coef = coefs_.data() + sup.coef_begin + k * sup.var_count;
        double v = sup.offset[static_cast<std::size_t>(k)];
        for (int q = 0; q < sup.var_count; ++q) v += coef[q] * x[vars[q]];
        jets_[s * kOrders + static_cast<std::size_t>(k)] = v;
      }
    }
  }

  /// d^order/dtau^order of `axis` at `instant`, at the point of the last evaluate().
  double tau_jet(int instant, int axis, int order) const {
    return jets_[static_cast<std::size_t>((instant * 3 + axis) * kOrders + order)];
  }

 private:
  KnotVector knots_;
  int n_ = 0;
  std::map<double, int> instant_index_;
  std::vector<AxisSupport> supports_;                 ///< instant * 3 + axis
  std::vector<std::array<double, kOrders>> scratch_;  ///< construction only
  std::vector<char> touched_;                         ///< construction only
  std::vector<int> used_;                             ///< construction only
  std::vector<int> vars_;
  std::vector<double> coefs_;
  std::vector<double> jets_;  ///< (instant * 3 + axis) * kOrders + order
};

}  // namespace flatquad::detail

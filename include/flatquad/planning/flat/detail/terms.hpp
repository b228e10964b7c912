// The terms of the flat NLP: a point function (planning/detail/point_functions.hpp) at one
// instant, as a constraint row or a quadrature term of the effort integral, and their exact
// derivatives in the NLP's variables.
//
// A term reads K jet entries e_i = c^k s_k (s the tau-jets of jet_supports.hpp, c = 2/T) and, with
// a free horizon, T. It is evaluated on autodiff numbers in (e, T); its gradient and Hessian map to
// its L local variables y_v through C(v, i) = d e_i / d y_v (constant: the supports are affine):
//   dJ/dy = C grad_e,  d2J/dy2 = C H_ee C^T,  plus the T rows and columns.
// TermTable keeps every term's local variables, C, the derivative buffers and the Hessian pairs
// with their value positions. Evaluation never allocates.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <utility>
#include <vector>

#include "flatquad/core/vehicle.hpp"
#include "flatquad/detail/autodiff/dual1.hpp"
#include "flatquad/detail/autodiff/dual2.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/nlp/slot_table.hpp"
#include "flatquad/planning/detail/point_functions.hpp"
#include "flatquad/planning/flat/detail/jet_supports.hpp"

namespace flatquad::detail {

/// A point function at an instant: a constraint row or an effort quadrature term.
struct Term {
  PointFunction function;
  EntryList entries;
  int instant = 0;
  double lower = 0.0, upper = 0.0;   ///< rows
  double weight = 1.0;               ///< effort terms: Gauss-Legendre weight
  bool time_weighted = false;        ///< multiply by T / 2 (an integral over t)
  bool uses_horizon = false;         ///< T is one of the autodiff variables
  int var_begin = 0, var_count = 0;  ///< local variables (sorted y indices)
  int coef_begin = 0;                ///< C (var_count x entries)
  int deriv_begin = 0;               ///< gradient (nv) then Hessian (lower, row-major)
  int nv = 0;                        ///< autodiff variables: entries (+ 1 for T)
  double value = 0.0;                ///< cached value
  /// An obstacle row of a moving obstacle with a free horizon: its centre is taken at
  /// t = moving_t0 + time_fraction T, a function of T (geometry/obstacle_motion.hpp). Null
  /// otherwise (a fixed horizon puts the centre at the row's time into `function`).
  const Superellipsoid* moving_obstacle = nullptr;
  double moving_t0 = 0.0, time_fraction = 0.0;
};

class TermTable {
 public:
  static constexpr int kOrders = JetSupports::kOrders;

  // ---- construction -------------------------------------------------------------------------

  /// The local variables and C of t (variables whose row of C is zero, an order that does not
  /// reach them, are dropped to keep the Jacobian sparse), and its place in the derivative
  /// buffer.
  void add(Term& t, const JetSupports& supports) {
    const int K = t.entries.count;
    std::vector<int> vars;
    for (int i = 0; i < K; ++i) {
      const JetSupports::AxisSupport& s =
          supports.support(t.instant, t.entries.entries[static_cast<std::size_t>(i)].axis);
      for (int q = 0; q < s.var_count; ++q) vars.push_back(supports.var(s, q));
    }
    std::sort(vars.begin(), vars.end());
    vars.erase(std::unique(vars.begin(), vars.end()), vars.end());
    // C(v, i) = coefficient of y[vars[v]] in tau-jet entry i
    std::vector<double> full(vars.size() * static_cast<std::size_t>(K), 0.0);
    for (int i = 0; i < K; ++i) {
      const JetEntry& e = t.entries.entries[static_cast<std::size_t>(i)];
      const JetSupports::AxisSupport& s = supports.support(t.instant, e.axis);
      for (int q = 0; q < s.var_count; ++q) {
        const int var = supports.var(s, q);
        const auto v = static_cast<std::size_t>(std::lower_bound(vars.begin(), vars.end(), var) -
                                                vars.begin());
        full[v * static_cast<std::size_t>(K) + static_cast<std::size_t>(i)] =
            supports.coef(s, e.order, q);
      }
    }
    t.var_begin = static_cast<int>(vars_.size());
    t.coef_begin = static_cast<int>(coefs_.size());
    int L = 0;
    for (std::size_t v = 0; v < vars.size(); ++v) {
      bool any = false;
      for (int i = 0; i < K; ++i)
        any = any || full[v * static_cast<std::size_t>(K) + static_cast<std::size_t>(i)] != 0.0;
      if (!any) continue;
      ++L;
      vars_.push_back(vars[v]);
      for (int i = 0; i < K; ++i)
        coefs_.push_back(full[v * static_cast<std::size_t>(K) + static_cast<std::size_t>(i)]);
    }
    t.var_count = L;
    t.nv = K + (t.uses_horizon ? 1 : 0);
    t.deriv_begin = deriv_size_;
    deriv_size_ += t.nv + t.nv * (t.nv + 1) / 2;
    max_local_ = std::max(max_local_, L * K);
  }

  /// Ends construction: sizes the derivative buffer and the scratch.
  void finish() {
    derivs_.assign(static_cast<std::size_t>(deriv_size_), 0.0);
    scratch_.assign(static_cast<std::size_t>(std::max(1, max_local_)), 0.0);
  }

  /// The structural Hessian pairs (v >= w) of the next term, in the order of its local variables,
  /// with their positions in `hessian` (`horizon` is T's index). Terms are registered in the
  /// order add_hessian() later receives them.
  void register_hessian_pairs(const Term& t, int horizon, nlp::SlotTable& hessian) {
    const int K = t.entries.count, L = t.var_count;
    const int* vars = vars_.data() + t.var_begin;
    const double* C = coefs_.data() + t.coef_begin;
    const int pair_begin = static_cast<int>(pairs_.size());
    if (!t.entries.linear) {
      // axes through which each local variable enters; a separable function couples two
      // variables only through a common axis
      std::array<unsigned, 64> small_mask{};
      std::vector<unsigned> big_mask;
      unsigned* mask = small_mask.data();
      if (L > 64) {
        big_mask.assign(static_cast<std::size_t>(L), 0u);
        mask = big_mask.data();
      }
      for (int v = 0; v < L; ++v) {
        mask[v] = 0u;
        for (int i = 0; i < K; ++i) {
          if (C[v * K + i] != 0.0)
            mask[v] |= 1u << t.entries.entries[static_cast<std::size_t>(i)].axis;
        }
      }
      for (int v = 0; v < L; ++v) {
        for (int w = 0; w <= v; ++w) {
          const bool nonzero = t.entries.separable ? (mask[v] & mask[w]) != 0u : true;
          if (nonzero) {
            pairs_.push_back({v, w});
            pair_positions_.push_back(hessian.slot(vars[v], vars[w]));
          }
        }
      }
    }
    if (t.uses_horizon) {
      for (int v = 0; v < L; ++v) {
        pairs_.push_back({-1, v});
        pair_positions_.push_back(hessian.slot(horizon, vars[v]));
      }
      pairs_.push_back({-1, -1});
      pair_positions_.push_back(hessian.slot(horizon, horizon));
    }
    pair_range_.push_back({pair_begin, static_cast<int>(pairs_.size()) - pair_begin});
  }
  void reserve_hessian_terms(std::size_t count) { pair_range_.reserve(count); }

  // ---- access -------------------------------------------------------------------------------

  /// Local variable v of t.
  int var(const Term& t, int v) const { return vars_[static_cast<std::size_t>(t.var_begin + v)]; }

  // ---- evaluation ---------------------------------------------------------------------------

  /// The value of t at the tau-jets of `supports`, horizon T.
  double value(const Term& t, const JetSupports& supports, double T,
               const VehicleParameters& vehicle) const {
    std::array<double, kMaxPointEntries> e{};
    const double c = 2.0 / T;
    for (int i = 0; i < t.entries.count; ++i) {
      const JetEntry& en = t.entries.entries[static_cast<std::size_t>(i)];
      double ck = 1.0;
      for (int k = 0; k < en.order; ++k) ck *= c;
      e[static_cast<std::size_t>(i)] = supports.tau_jet(t.instant, en.axis, en.order) * ck;
    }
    if (t.moving_obstacle != nullptr) {
      // p - c(t) = (e - shift) - surface centre, shift = c(t) - surface centre
      const Eigen::Vector3d c = t.moving_obstacle->center_at(t.moving_t0 + t.time_fraction * T);
      for (int a = 0; a < 3; ++a)
        e[static_cast<std::size_t>(a)] -= c[a] - t.function.surface.center[a];
    }
    double f = evaluate_point_function(t.function, e.data(), vehicle);
    if (t.time_weighted) f *= 0.5 * t.weight * T;
    return f;
  }

  /// The gradient (and, when `second`, the Hessian) of t in (e, T) into the derivative buffer;
  /// false when not finite.
  bool differentiate(const Term& t, const JetSupports& supports, double T, bool second,
                     const VehicleParameters& vehicle) {
    switch (t.nv) {
      case 1:
        return differentiate<1>(t, supports, T, second, vehicle);
      case 2:
        return differentiate<2>(t, supports, T, second, vehicle);
      case 3:
        return differentiate<3>(t, supports, T, second, vehicle);
      case 4:
        return differentiate<4>(t, supports, T, second, vehicle);
      case 5:
        return differentiate<5>(t, supports, T, second, vehicle);
      case 6:
        return differentiate<6>(t, supports, T, second, vehicle);
      case 7:
        return differentiate<7>(t, supports, T, second, vehicle);
      case 8:
        return differentiate<8>(t, supports, T, second, vehicle);
      case 9:
        return differentiate<9>(t, supports, T, second, vehicle);
      case 10:
        return differentiate<10>(t, supports, T, second, vehicle);
      default:
        return false;
    }
  }

  /// The Jacobian row of t (its local variables, then T when used); returns its length.
  int write_jacobian_row(const Term& t, double* out) const {
    const double* grad = derivs_.data() + t.deriv_begin;
    const double* C = coefs_.data() + t.coef_begin;
    const int K = t.entries.count;
    for (int v = 0; v < t.var_count; ++v) {
      double s = 0.0;
      for (int i = 0; i < K; ++i) s += grad[i] * C[v * K + i];
      out[v] = s;
    }
    int k = t.var_count;
    if (t.uses_horizon) out[k++] = grad[K];
    return k;
  }

  /// g += the gradient of t in the NLP's variables (`horizon` is T's index).
  void add_gradient(const Term& t, int horizon, double* g) const {
    const double* grad = derivs_.data() + t.deriv_begin;
    const double* C = coefs_.data() + t.coef_begin;
    const int* vars = vars_.data() + t.var_begin;
    const int K = t.entries.count;
    for (int v = 0; v < t.var_count; ++v) {
      double s = 0.0;
      for (int i = 0; i < K; ++i) s += grad[i] * C[v * K + i];
      g[vars[v]] += s;
    }
    if (t.uses_horizon) g[horizon] += grad[K];
  }

  /// values += weight * the Hessian of the `term`-th registered term t.
  void add_hessian(const Term& t, std::size_t term, double weight, double* values) {
    const double* h = derivs_.data() + t.deriv_begin + t.nv;
    const auto H = [h](int i, int j) {
      return h[i >= j ? i * (i + 1) / 2 + j : j * (j + 1) / 2 + i];
    };
    const double* C = coefs_.data() + t.coef_begin;
    const int K = t.entries.count;
    // M = C H_ee (L x K). C is sparse: an entry (axis, order) depends on the variables of its
    // axis only, so about two thirds of C are zeros, skipped here and below (same sums, in the
    // same order, without their zero terms).
    double* M = scratch_.data();
    if (!t.entries.linear) {
      for (int v = 0; v < t.var_count; ++v) {
        double* Mv = M + v * K;
        for (int i2 = 0; i2 < K; ++i2) Mv[i2] = 0.0;
        for (int i = 0; i < K; ++i) {
          const double c = C[v * K + i];
          if (c == 0.0) continue;
          for (int i2 = 0; i2 < K; ++i2) Mv[i2] += c * H(i, i2);
        }
      }
    }
    const auto [pair_begin, pair_count] = pair_range_[term];
    const std::pair<int, int>* pairs = pairs_.data() + pair_begin;
    const int* positions = pair_positions_.data() + pair_begin;
    const int iT = K;
    for (int p = 0; p < pair_count; ++p) {
      const int v = pairs[p].first, w = pairs[p].second;
      double s = 0.0;
      if (v >= 0) {
        for (int i = 0; i < K; ++i) {
          const double c = C[w * K + i];
          if (c != 0.0) s += M[v * K + i] * c;
        }
      } else if (w >= 0) {
        for (int i = 0; i < K; ++i) s += H(iT, i) * C[w * K + i];
      } else {
        s = H(iT, iT);
      }
      values[positions[p]] += weight * s;
    }
  }

 private:
  // D = Dual2<NV> (gradient and Hessian) or Dual1<NV> (gradient only).
  template <class D>
  bool differentiate(const Term& t, const JetSupports& supports, double T,
                     const VehicleParameters& vehicle) {
    constexpr int NV = D::kSize;
    std::array<D, kMaxPointEntries> e{};
    const int count = t.entries.count;
    const D horizon = t.uses_horizon ? D::variable(T, count) : D(T);
    const D c = 2.0 / horizon;
    std::array<D, kOrders> cp{};
    cp[0] = D(1.0);
    for (int k = 1; k < kOrders; ++k) {
      cp[static_cast<std::size_t>(k)] = cp[static_cast<std::size_t>(k - 1)] * c;
    }
    for (int i = 0; i < count; ++i) {
      const JetEntry& en = t.entries.entries[static_cast<std::size_t>(i)];
      e[static_cast<std::size_t>(i)] =
          D::variable(supports.tau_jet(t.instant, en.axis, en.order), i) *
          cp[static_cast<std::size_t>(en.order)];
    }
    if (t.moving_obstacle != nullptr) {
      // the centre c(t(T)), t = t0 + s T, to second order in T (exact value, gradient and
      // Hessian): c + c' s dT + c'' s^2 dT^2 / 2, dT = T - T (zero value, unit derivative)
      const double s = t.time_fraction;
      const Superellipsoid& ob = *t.moving_obstacle;
      const ObstaclePathSample m = ob.motion.offset_at(t.moving_t0 + s * T);
      const D dT = horizon - T;
      for (int a = 0; a < 3; ++a) {
        const double shift = ob.center[a] + m.displacement[a] - t.function.surface.center[a];
        e[static_cast<std::size_t>(a)] =
            e[static_cast<std::size_t>(a)] -
            (D(shift) + dT * (m.velocity[a] * s) + (dT * dT) * (0.5 * m.acceleration[a] * s * s));
      }
    }
    D f = evaluate_point_function(t.function, e.data(), vehicle);
    if (t.time_weighted) f = f * (0.5 * t.weight) * horizon;
    if (!std::isfinite(f.v)) return false;
    double* out = derivs_.data() + t.deriv_begin;
    for (int i = 0; i < NV; ++i) out[i] = f.g[static_cast<std::size_t>(i)];
    int size = NV;
    if constexpr (!std::is_same_v<D, autodiff::Dual1<NV>>) {
      for (int k = 0; k < D::kHessianSize; ++k) out[NV + k] = f.h[static_cast<std::size_t>(k)];
      size += D::kHessianSize;
    }
    for (int k = 0; k < size; ++k) {
      if (!std::isfinite(out[k])) return false;
    }
    return true;
  }

  template <int NV>
  bool differentiate(const Term& t, const JetSupports& supports, double T, bool second,
                     const VehicleParameters& vehicle) {
    return second ? differentiate<autodiff::Dual2<NV>>(t, supports, T, vehicle)
                  : differentiate<autodiff::Dual1<NV>>(t, supports, T, vehicle);
  }

  std::vector<int> vars_;      ///< every term's local variables
  std::vector<double> coefs_;  ///< every term's C
  int deriv_size_ = 0;
  int max_local_ = 0;
  std::vector<double> derivs_;              ///< per term: gradient then Hessian (lower, row-major)
  std::vector<double> scratch_;             ///< M = C H of add_hessian
  std::vector<std::pair<int, int>> pairs_;  ///< (v, w) local; -1 stands for T
  std::vector<int> pair_positions_;
  std::vector<std::pair<int, int>> pair_range_;  ///< per registered term: first pair, count
};

}  // namespace flatquad::detail

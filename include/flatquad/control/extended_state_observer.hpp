// One channel of the disturbance observer: an extended-state (generalized proportional-integral)
// observer for a measured rate y driven by a known input b and an unknown lumped disturbance w,
//
//   y' = b + w,        w^(m) = 0   (w modelled as a polynomial of degree m - 1)        (O1)
//
// with state z = (y, w, w', ..., w^(m-1)) of dimension n = m + 1 and the chain-of-integrators
// matrices A (A_{i,i+1} = 1), B = e_0, C = e_0^T. docs/controllers.md derives it.
//
// Continuous time (observer canonical form):
//
//   zhat' = A zhat + B b + L (y - C zhat),    L_k = a_(k+1)                             (O2)
//
// so that the estimation error eps = z - zhat obeys eps' = (A - L C) eps + e_m w^(m), whose
// characteristic polynomial is s^n + a_1 s^(n-1) + ... + a_n = prod (s - p_i): the designed
// poles p_i (all at -bandwidth by default).
//
// Sampled (period T, input b held over each period: zero-order hold): the extended model (O1) is
// a chain of integrators, so its exact discretization is Phi = exp(A T) with Phi_ij =
// T^(j-i)/(j-i)!, and b enters through T e_0. The observer is the current estimator
//
//   corrected:  zhat+_k   = zhat-_k + M (y_k - C zhat-_k),        M = Phi^-1 L_d           (O3)
//   predicted:  zhat-_k+1 = Phi zhat+_k + T e_0 b_k                                      (O4)
//
// with L_d placing the eigenvalues of Phi - L_d C at exp(p_i T) (Ackermann's formula, computed in
// the scaled coordinates D z, D = diag(1, T, T^2, ...), where Phi is independent of T and the
// formula is well conditioned for any T). The predicted error obeys e_{k+1} = (Phi - L_d C) e_k
// exactly when w is a polynomial of degree < m and b is held.
//
// Nothing here allocates; discretize() may run inside a control step.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <string>

#include <Eigen/Core>
#include <Eigen/LU>

#include "flatquad/core/error.hpp"

namespace flatquad {

/// Largest number of extended states m of one channel (w modelled up to degree m - 1 = 2).
inline constexpr int kMaxObserverOrder = 3;
/// Largest observer dimension of one channel, m + 1.
inline constexpr int kMaxObserverChannelStates = kMaxObserverOrder + 1;

/// How one observer channel is designed: the order m and the poles of its error dynamics.
struct ObserverChannelOptions {
  /// Extended states m in [1, kMaxObserverOrder]: 1 estimates constant disturbances exactly,
  /// 2 ramps, 3 parabolas (and sinusoids with a smaller lag).
  int order = 2;
  /// All m + 1 poles at -bandwidth [rad/s] unless `poles_given` is set.
  double bandwidth = 20.0;
  /// When set, the first m + 1 entries of `poles` are the poles [rad/s] (conjugate pairs, real
  /// parts < 0) and `bandwidth` is not used.
  bool poles_given = false;
  std::array<std::complex<double>, kMaxObserverChannelStates> poles{};

  /// The m + 1 poles in use (the rest zero).
  std::array<std::complex<double>, kMaxObserverChannelStates> design_poles() const {
    std::array<std::complex<double>, kMaxObserverChannelStates> p{};
    for (int k = 0; k < order + 1 && k < kMaxObserverChannelStates; ++k) {
      p[static_cast<std::size_t>(k)] =
          poles_given ? poles[static_cast<std::size_t>(k)] : std::complex<double>(-bandwidth, 0.0);
    }
    return p;
  }
};

/// Throws Error (naming `name`) unless the order is in range and every pole is finite, in the
/// open left half plane and paired with its conjugate.
inline void validate_observer_channel(const ObserverChannelOptions& o, const std::string& name) {
  require(o.order >= 1 && o.order <= kMaxObserverOrder, name + ".order: expected an order in [1, " +
                                                            std::to_string(kMaxObserverOrder) +
                                                            "], got " + std::to_string(o.order));
  if (!o.poles_given) {
    require(std::isfinite(o.bandwidth) && o.bandwidth > 0.0,
            name + ".bandwidth: expected a finite bandwidth > 0 rad/s, got " +
                std::to_string(o.bandwidth));
    return;
  }
  const auto p = o.design_poles();
  double scale = 1.0;
  for (int k = 0; k <= o.order; ++k) {
    const std::complex<double> pk = p[static_cast<std::size_t>(k)];
    require(std::isfinite(pk.real()) && std::isfinite(pk.imag()),
            name + ".poles: expected finite poles");
    require(pk.real() < 0.0, name + ".poles: expected poles with negative real part, got " +
                                 std::to_string(pk.real()) + (pk.imag() >= 0 ? "+" : "") +
                                 std::to_string(pk.imag()) + "i");
    scale = std::max(scale, std::abs(pk));
  }
  for (int k = 0; k <= o.order; ++k) {
    const std::complex<double> pk = p[static_cast<std::size_t>(k)];
    if (pk.imag() == 0.0) continue;
    bool paired = false;
    for (int j = 0; j <= o.order && !paired; ++j) {
      paired = j != k && std::abs(p[static_cast<std::size_t>(j)] - std::conj(pk)) <= 1e-9 * scale;
    }
    require(paired, name + ".poles: complex poles must come in conjugate pairs");
  }
}

namespace detail {

/// Real coefficients (a_1, ..., a_n) of prod_{i<n} (s - r_i) = s^n + a_1 s^(n-1) + ... + a_n,
/// for roots closed under conjugation.
inline std::array<double, kMaxObserverChannelStates> monic_coefficients(
    const std::array<std::complex<double>, kMaxObserverChannelStates>& roots, int n) noexcept {
  std::array<std::complex<double>, kMaxObserverChannelStates + 1> c{};  // c[k] multiplies s^(n-k)
  c[0] = 1.0;
  for (int i = 0; i < n; ++i) {
    const std::complex<double> r = roots[static_cast<std::size_t>(i)];
    for (int k = i + 1; k > 0; --k) {
      c[static_cast<std::size_t>(k)] -= r * c[static_cast<std::size_t>(k - 1)];
    }
  }
  std::array<double, kMaxObserverChannelStates> a{};
  for (int k = 1; k <= n; ++k)
    a[static_cast<std::size_t>(k - 1)] = c[static_cast<std::size_t>(k)].real();
  return a;
}

}  // namespace detail

/// One channel's observer for a sample period T: the matrices of (O3)-(O4).
struct ObserverChannelDiscretization {
  double period = 0.0;                                   ///< T [s]; 0 means not computed
  Eigen::Matrix4d phi = Eigen::Matrix4d::Identity();     ///< exp(A T), top-left n x n used
  Eigen::Vector4d correction = Eigen::Vector4d::Zero();  ///< M = Phi^-1 L_d of (O3)
};

/// The observer of one channel (O1)-(O4). Immutable after construction; the state lives with the
/// caller (Eigen::Vector4d, first n = order + 1 entries used).
class ExtendedStateObserver {
 public:
  using Vector = Eigen::Vector4d;

  ExtendedStateObserver() : ExtendedStateObserver(ObserverChannelOptions{}) {}

  /// Throws Error for invalid options (validate_observer_channel).
  explicit ExtendedStateObserver(const ObserverChannelOptions& options,
                                 const std::string& name = "observer")
      : options_(options) {
    validate_observer_channel(options, name);
    n_ = options.order + 1;
    poles_ = options.design_poles();
    const auto a = detail::monic_coefficients(poles_, n_);
    for (int k = 0; k < n_; ++k) gains_[k] = a[static_cast<std::size_t>(k)];
    // The start-up observer: the first two states only, with the same first two gains, i.e. the
    // roots of s^2 + L_0 s + L_1.
    const std::complex<double> disc =
        std::sqrt(std::complex<double>(gains_[0] * gains_[0] - 4.0 * gains_[1], 0.0));
    startup_poles_[0] = 0.5 * (-gains_[0] + disc);
    startup_poles_[1] = 0.5 * (-gains_[0] - disc);
  }

  const ObserverChannelOptions& options() const { return options_; }
  int order() const { return n_ - 1; }
  int dimension() const { return n_; }
  /// The continuous gains L of (O2): L_k = a_(k+1) of the designed characteristic polynomial.
  const Vector& gains() const { return gains_; }
  const std::array<std::complex<double>, kMaxObserverChannelStates>& poles() const {
    return poles_;
  }

  /// The start-up observer's poles: the roots of s^2 + L_0 s + L_1.
  const std::array<std::complex<double>, 2>& startup_poles() const { return startup_poles_; }

  /// (O2): zhat' for the measured rate y and the known input b; with `full` false, the start-up
  /// observer (the first two states, the rest held at zero).
  Vector rate(const Vector& z, double y, double b, bool full = true) const noexcept {
    const double innovation = y - z[0];
    const int n = full ? n_ : 2;
    Vector dz = Vector::Zero();
    for (int k = 0; k < n; ++k) {
      dz[k] = (k + 1 < n ? z[k + 1] : 0.0) + gains_[k] * innovation;
    }
    dz[0] += b;
    return dz;
  }

  /// Phi, M of (O3)-(O4) for the period T > 0 [s]. Allocation-free; a non-finite result (T far
  /// too large for the poles) comes back as period 0.
  ObserverChannelDiscretization discretize(double T) const noexcept {
    return discretize_chain(poles_, n_, T);
  }

  /// The same for the start-up observer (the first two states; Phi keeps the others at zero).
  ObserverChannelDiscretization discretize_startup(double T) const noexcept {
    std::array<std::complex<double>, kMaxObserverChannelStates> p{};
    p[0] = startup_poles_[0];
    p[1] = startup_poles_[1];
    ObserverChannelDiscretization d = discretize_chain(p, 2, T);
    d.phi(2, 2) = d.phi(3, 3) = 0.0;
    return d;
  }

 private:
  static ObserverChannelDiscretization discretize_chain(
      const std::array<std::complex<double>, kMaxObserverChannelStates>& poles, int n_,
      double T) noexcept {
    ObserverChannelDiscretization d;
    if (!(T > 0.0) || !std::isfinite(T)) return d;
    using Dyn = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>;
    // Scaled chain: Phi~_ij = 1/(j-i)! (independent of T); C = e_0^T.
    Dyn phi_s = Dyn::Zero(n_, n_);
    for (int i = 0; i < n_; ++i) {
      double f = 1.0;
      for (int j = i; j < n_; ++j) {
        phi_s(i, j) = 1.0 / f;
        f *= static_cast<double>(j - i + 1);
      }
    }
    std::array<std::complex<double>, kMaxObserverChannelStates> z{};
    for (int k = 0; k < n_; ++k) {
      z[static_cast<std::size_t>(k)] = std::exp(poles[static_cast<std::size_t>(k)] * T);
    }
    const auto q = detail::monic_coefficients(z, n_);  // q(x) = x^n + q_1 x^(n-1) + ... + q_n
    // Ackermann: L~ = q(Phi~) W^-1 e_n, W = [C; C Phi~; ...; C Phi~^(n-1)].
    Dyn W(n_, n_), power = Dyn::Identity(n_, n_), q_phi = Dyn::Zero(n_, n_);
    for (int k = 0; k < n_; ++k) {
      W.row(k) = power.row(0);
      q_phi += q[static_cast<std::size_t>(n_ - 1 - k)] * power;  // q_(n-k) Phi~^k
      power = power * phi_s;
    }
    q_phi += power;  // Phi~^n
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1> e_last =
        Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1>::Zero(n_);
    e_last[n_ - 1] = 1.0;
    const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1> l_scaled =
        q_phi * W.partialPivLu().solve(e_last);
    // Back to z: L = D^-1 L~; M = Phi^-1 L with Phi^-1_ij = (-T)^(j-i)/(j-i)!.
    Vector l = Vector::Zero();
    double tk = 1.0;
    for (int k = 0; k < n_; ++k, tk *= T) l[k] = l_scaled[k] / tk;
    d.phi.setIdentity();
    Eigen::Matrix4d phi_inv = Eigen::Matrix4d::Identity();
    for (int i = 0; i < n_; ++i) {
      double f = 1.0, p = 1.0;
      for (int j = i; j < n_; ++j) {
        d.phi(i, j) = p / f;
        phi_inv(i, j) = ((j - i) % 2 == 0 ? p : -p) / f;
        f *= static_cast<double>(j - i + 1);
        p *= T;
      }
    }
    d.correction = phi_inv * l;
    if (!d.correction.allFinite()) return ObserverChannelDiscretization{};
    d.period = T;
    return d;
  }

 public:
  /// (O3): the corrected estimate from the predicted one and the measured rate y.
  static Vector correct(const Vector& predicted, double y,
                        const ObserverChannelDiscretization& d) noexcept {
    return predicted + d.correction * (y - predicted[0]);
  }

  /// (O4): the prediction one period ahead under the held input b.
  Vector predict(const Vector& corrected, double b,
                 const ObserverChannelDiscretization& d) const noexcept {
    Vector z = d.phi * corrected;
    z[0] += d.period * b;
    for (int k = n_; k < 4; ++k) z[k] = 0.0;
    return z;
  }

 private:
  ObserverChannelOptions options_;
  int n_ = 3;
  std::array<std::complex<double>, kMaxObserverChannelStates> poles_{};
  std::array<std::complex<double>, 2> startup_poles_{};
  Vector gains_ = Vector::Zero();
};

}  // namespace flatquad

// DormandPrinceIntegrator: an adaptive explicit Runge-Kutta 5(4) integrator (Dormand and Prince
// 1980, the RK5(4)7M pair with FSAL; Hairer, Norsett and Wanner, "Solving ODEs I", Sec. II.4-5)
// with the interface of CvodeIntegrator, for the zero-order-hold closed loop.
//
// Why: with a sampled controller the ODE between two samples is the plant under a constant input,
// which is not stiff, but the input jumps at every sample. A multistep method (CVODE) must restart
// there at order 1 with tiny steps and a new Newton matrix; a one-step method loses nothing at a
// restart. On the paper's Simulation 1 at 500 Hz this makes the closed loop 5-10x faster
// (docs/performance.md). For the continuous loop (the controller inside the right-hand side,
// stiff with high gains) CVODE's BDF stays the right choice.
//
// Error control as CVODE's: the weighted RMS norm with weights 1 / (rtol |y_i| + atol) of the
// embedded error estimate must be <= 1. Steps stop exactly at t_out. No allocation after
// construction; a C++ exception from the right-hand side is caught and reported as a failure.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "flatquad/core/error.hpp"
#include "flatquad/simulation/cvode_integrator.hpp"

namespace flatquad {

class DormandPrinceIntegrator {
 public:
  /// `rhs` is called as `int rhs(double t, const double* y, double* ydot)` and returns 0 on
  /// success, > 0 for a recoverable failure (the step is retried 4x smaller, at most 10 times in
  /// a row) and < 0 to stop. Uses relative/absolute_tolerance, max_steps (per advance_to) and
  /// max_step of `options`; use_bdf is ignored.
  template <class Rhs>
  DormandPrinceIntegrator(int dimension, Rhs& rhs, const IntegratorOptions& options = {})
      : dimension_(dimension), options_(options), rhs_context_(&rhs), rhs_call_(&call_rhs<Rhs>) {
    require(dimension >= 1,
            "DormandPrinceIntegrator: dimension must be >= 1, got " + std::to_string(dimension));
    require(options.relative_tolerance > 0.0 && options.absolute_tolerance > 0.0,
            "DormandPrinceIntegrator: tolerances must be positive");
    y_ = Eigen::VectorXd::Zero(dimension);
    y_new_ = y_;
    error_ = y_;
    for (Eigen::VectorXd& k : k_) k = y_;
  }

  int dimension() const { return dimension_; }

  /// (Re)starts the integration at (t0, y0); the next step size is kept from the previous run
  /// (a restart costs one right-hand-side evaluation).
  void reset(double t0, const Eigen::Ref<const Eigen::VectorXd>& y0) {
    // messages built only on failure: a sampled loop resets at every sample
    if (y0.size() != dimension_) {
      throw Error("DormandPrinceIntegrator::reset: expected a state of size " +
                  std::to_string(dimension_) + ", got " + std::to_string(y0.size()));
    }
    if (!y0.allFinite() || !std::isfinite(t0)) {
      throw Error("DormandPrinceIntegrator::reset: non-finite state");
    }
    if (initialized_) ++statistics_.resets;
    y_ = y0;
    time_ = t0;
    initialized_ = true;
    have_derivative_ = false;
  }

  /// Integrates to exactly t_out. On failure the state holds the last accepted point and time()
  /// says where the integration stopped.
  IntegratorStatus advance_to(double t_out) {
    if (!initialized_) {
      message_ = "advance_to called before reset";
      return IntegratorStatus::kOther;
    }
    if (!(t_out >= time_)) {
      message_ =
          "advance_to: t_out = " + std::to_string(t_out) + " before t = " + std::to_string(time_);
      return IntegratorStatus::kOther;
    }
    if (t_out == time_) return IntegratorStatus::kOk;
    if (!have_derivative_) {
      const int flag = evaluate(time_, y_, k_[0]);
      if (flag != 0) {
        message_ = flag < 0 ? rhs_error_ : "right-hand side failed at the initial point";
        return IntegratorStatus::kRhsFailure;
      }
      have_derivative_ = true;
      if (!(step_ > 0.0)) step_ = initial_step(t_out);
    }
    long steps = 0;
    int rhs_failures = 0;
    while (time_ < t_out) {
      if (steps >= options_.max_steps) {
        message_ = "reached max_steps = " + std::to_string(options_.max_steps) +
                   " before t = " + std::to_string(t_out);
        return IntegratorStatus::kTooMuchWork;
      }
      double h = step_;
      if (options_.max_step > 0.0) h = std::min(h, options_.max_step);
      const bool last = time_ + h >= t_out;
      if (last) h = t_out - time_;
      const double h_min = 16.0 * std::numeric_limits<double>::epsilon() *
                           std::max(std::abs(time_), std::abs(t_out));
      if (!(h > h_min)) {
        if (rhs_failures > 0) {  // shrunk by a failing right-hand side, not by the error test
          message_ = "right-hand side failed repeatedly near t = " + std::to_string(time_);
          return IntegratorStatus::kRhsFailure;
        }
        message_ =
            "step size " + std::to_string(h) + " below the minimum at t = " + std::to_string(time_);
        return IntegratorStatus::kErrorTestFailure;
      }
      const int flag = try_step(h);
      ++steps;
      if (flag < 0) {
        message_ = rhs_error_;
        return IntegratorStatus::kRhsFailure;
      }
      if (flag > 0) {  // recoverable right-hand-side failure: retry smaller
        if (++rhs_failures > 10) {
          message_ = "right-hand side failed repeatedly near t = " + std::to_string(time_);
          return IntegratorStatus::kRhsFailure;
        }
        step_ = 0.25 * h;
        continue;
      }
      rhs_failures = 0;
      const double err = error_norm();
      // step size controller of Hairer et al. (II.4.13) with safety 0.9, factor in [0.2, 5]
      const double factor = err > 0.0 ? std::clamp(0.9 * std::pow(err, -0.2), 0.2, 5.0) : 5.0;
      if (!(err <= 1.0)) {
        ++statistics_.error_test_failures;
        step_ = h * std::min(factor, 1.0);
        continue;
      }
      ++statistics_.steps;
      time_ = last ? t_out : time_ + h;
      y_.swap(y_new_);
      k_[0].swap(k_[6]);  // FSAL: f(t + h, y_new) was the seventh stage
      // a step cut short by t_out says nothing about the right size for the next one
      if (!last || factor < 1.0) step_ = h * factor;
    }
    return IntegratorStatus::kOk;
  }

  double time() const { return time_; }
  Eigen::Map<const Eigen::VectorXd> state() const {
    return Eigen::Map<const Eigen::VectorXd>(y_.data(), dimension_);
  }
  /// The last failure in words; empty when none.
  const std::string& message() const { return message_; }
  /// steps (accepted), rhs_evaluations, error_test_failures (rejected steps) and resets;
  /// linear_solver_setups and nonlinear_convergence_failures are always 0.
  IntegratorStatistics statistics() const { return statistics_; }

 private:
  template <class Rhs>
  static int call_rhs(void* context, double t, const double* y, double* ydot) {
    return (*static_cast<Rhs*>(context))(t, y, ydot);
  }

  int evaluate(double t, const Eigen::VectorXd& y, Eigen::VectorXd& ydot) {
    ++statistics_.rhs_evaluations;
    try {
      const int flag = rhs_call_(rhs_context_, t, y.data(), ydot.data());
      if (flag == 0 && !ydot.allFinite()) return 1;
      if (flag < 0) rhs_error_ = "right-hand side stopped at t = " + std::to_string(t);
      return flag;
    } catch (const std::exception& e) {
      rhs_error_ = std::string("right-hand side threw: ") + e.what();
    } catch (...) {
      rhs_error_ = "right-hand side threw an unknown exception";
    }
    return -1;
  }

  /// Stages 2..7 from k_[0] = f(t, y); y_new_ (5th order) and error_ (5th - 4th order).
  int try_step(double h) {
    // Dormand-Prince RK5(4)7M coefficients (Hairer et al., Table II.5.2)
    static constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
    static constexpr double a21 = 1.0 / 5;
    static constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
    static constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
    static constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                            a54 = -212.0 / 729;
    static constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247,
                            a64 = 49.0 / 176, a65 = -5103.0 / 18656;
    static constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192,
                            b5 = -2187.0 / 6784, b6 = 11.0 / 84;
    // e = b - b_hat (b_hat the 4th-order weights)
    static constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920,
                            e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;
    const double t = time_;
    const auto& k = k_;
    int flag = 0;
    y_new_ = y_ + h * a21 * k[0];
    if ((flag = evaluate(t + c2 * h, y_new_, k_[1])) != 0) return flag;
    y_new_ = y_ + h * (a31 * k[0] + a32 * k[1]);
    if ((flag = evaluate(t + c3 * h, y_new_, k_[2])) != 0) return flag;
    y_new_ = y_ + h * (a41 * k[0] + a42 * k[1] + a43 * k[2]);
    if ((flag = evaluate(t + c4 * h, y_new_, k_[3])) != 0) return flag;
    y_new_ = y_ + h * (a51 * k[0] + a52 * k[1] + a53 * k[2] + a54 * k[3]);
    if ((flag = evaluate(t + c5 * h, y_new_, k_[4])) != 0) return flag;
    y_new_ = y_ + h * (a61 * k[0] + a62 * k[1] + a63 * k[2] + a64 * k[3] + a65 * k[4]);
    if ((flag = evaluate(t + h, y_new_, k_[5])) != 0) return flag;
    y_new_ = y_ + h * (b1 * k[0] + b3 * k[2] + b4 * k[3] + b5 * k[4] + b6 * k[5]);
    if ((flag = evaluate(t + h, y_new_, k_[6])) != 0) return flag;
    error_ = h * (e1 * k[0] + e3 * k[2] + e4 * k[3] + e5 * k[4] + e6 * k[5] + e7 * k[6]);
    return 0;
  }

  /// CVODE's weighted RMS norm of the error estimate.
  double error_norm() const {
    double sum = 0.0;
    for (int i = 0; i < dimension_; ++i) {
      const double w =
          options_.relative_tolerance * std::max(std::abs(y_[i]), std::abs(y_new_[i])) +
          options_.absolute_tolerance;
      const double e = error_[i] / w;
      sum += e * e;
    }
    return std::sqrt(sum / dimension_);
  }

  /// Starting step of Hairer et al. (II.4.14), simplified: h = 0.01 ||y|| / ||f|| in the
  /// weighted norm, at most the interval to t_out.
  double initial_step(double t_out) const {
    double ny = 0.0, nf = 0.0;
    for (int i = 0; i < dimension_; ++i) {
      const double w = options_.relative_tolerance * std::abs(y_[i]) + options_.absolute_tolerance;
      ny += (y_[i] / w) * (y_[i] / w);
      nf += (k_[0][i] / w) * (k_[0][i] / w);
    }
    double h = (ny < 1e-10 || nf < 1e-10) ? 1e-6 : 0.01 * std::sqrt(ny / nf);
    h = std::min(h, t_out - time_);
    return h;
  }

  int dimension_;
  IntegratorOptions options_;
  void* rhs_context_;
  int (*rhs_call_)(void*, double, const double*, double*);
  Eigen::VectorXd y_, y_new_, error_;
  std::array<Eigen::VectorXd, 7> k_;
  bool initialized_ = false;
  bool have_derivative_ = false;
  double time_ = 0.0;
  double step_ = 0.0;
  std::string message_;
  std::string rhs_error_;
  IntegratorStatistics statistics_;
};

}  // namespace flatquad

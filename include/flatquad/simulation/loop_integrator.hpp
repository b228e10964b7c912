// LoopIntegrator: the closed loop's ODE solver, CVODE (BDF, Newton, dense) or the explicit
// Dormand-Prince 5(4) pair, chosen at run time behind one interface (reset, advance_to, state,
// time, statistics, message). simulate_closed_loop uses Dormand-Prince for the sampled loop by
// default (SimulationOptions::sampled_integrator; the plant under a held input is not stiff and
// a one-step method restarts for free at every sample) and CVODE for the continuous one.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include "flatquad/simulation/cvode_integrator.hpp"
#include "flatquad/simulation/dormand_prince_integrator.hpp"

namespace flatquad {

class LoopIntegrator {
 public:
  template <class Rhs>
  LoopIntegrator(bool explicit_rk, int dimension, Rhs& rhs, const IntegratorOptions& options) {
    if (explicit_rk) {
      dormand_prince_.emplace(dimension, rhs, options);
    } else {
      cvode_.emplace(dimension, rhs, options);
    }
  }

  bool is_cvode() const { return cvode_.has_value(); }
  void reset(double t0, const Eigen::Ref<const Eigen::VectorXd>& y0) {
    if (cvode_) {
      cvode_->reset(t0, y0);
    } else {
      dormand_prince_->reset(t0, y0);
    }
  }
  IntegratorStatus advance_to(double t_out) {
    return cvode_ ? cvode_->advance_to(t_out) : dormand_prince_->advance_to(t_out);
  }
  double time() const { return cvode_ ? cvode_->time() : dormand_prince_->time(); }
  Eigen::Map<const Eigen::VectorXd> state() const {
    return cvode_ ? cvode_->state() : dormand_prince_->state();
  }
  const std::string& message() const {
    return cvode_ ? cvode_->message() : dormand_prince_->message();
  }
  IntegratorStatistics statistics() const {
    return cvode_ ? cvode_->statistics() : dormand_prince_->statistics();
  }

 private:
  std::optional<CvodeIntegrator> cvode_;
  std::optional<DormandPrinceIntegrator> dormand_prince_;
};

}  // namespace flatquad

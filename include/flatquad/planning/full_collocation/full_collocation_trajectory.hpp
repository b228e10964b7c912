// FullCollocationTrajectory: the solution of the full-state collocation baseline
// (planning/full_collocation/full_collocation_nlp.hpp) as functions of time.
//
// The NLP's unknowns are the states X_k and inputs U_k of model (7)-(11) at n ascending
// Chebyshev-Gauss-Lobatto points t_k. Between them the trajectory is the Chebyshev (barycentric)
// interpolant of degree n - 1 (spline/chebyshev.hpp, (C2)). The flat-output jet is built the way
// the pseudospectral method sees it (docs/full-collocation.md, eq. (FC9)):
//
//   F(t)    = p[x_k, y_k, z_k](t)            positions of the nodes
//   F'(t)   = p[vx_k, vy_k, vz_k](t)         velocity states
//   F''(t)  = p[a_k](t),  a_k = f_v(X_k, U_k) accelerations of model (7)-(9) at the nodes
//   F'''(t) = d/dt p[a_k](t),  F''''(t) = d^2/dt^2 p[a_k](t)  (spectral derivatives, exact for p)
//
// When the defect constraints D X = (T/2) f(X, U) hold exactly, p[v] is the derivative of p[x] and
// p[a] that of p[v] (a polynomial of degree n - 2 through n points is its own interpolant), so
// the jet is the derivative tower of one polynomial up to the solver's tolerance.
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

#include "flatquad/core/error.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/spline/chebyshev.hpp"

namespace flatquad {

class FullCollocationTrajectory {
 public:
  FullCollocationTrajectory() = default;

  /// states: 10 x n (State layout), inputs: 3 x n, accelerations: 3 x n (x'', y'', z'' of model
  /// (7)-(9) at the nodes), all at the n ascending CGL points of [t0, tf].
  FullCollocationTrajectory(const Eigen::MatrixXd& states, const Eigen::MatrixXd& inputs,
                            const Eigen::MatrixXd& accelerations, double t0, double tf) {
    const Eigen::Index n = states.cols();
    require(states.rows() == 10 && inputs.rows() == 3 && accelerations.rows() == 3 &&
                inputs.cols() == n && accelerations.cols() == n,
            "FullCollocationTrajectory: expected 10 x n states, 3 x n inputs and 3 x n "
            "accelerations");
    states_ = ChebyshevInterpolant(states, t0, tf);
    inputs_ = ChebyshevInterpolant(inputs, t0, tf);
    Eigen::MatrixXd position(3, n), velocity(3, n);
    using namespace state_index;
    position << states.row(kX), states.row(kY), states.row(kZ);
    velocity << states.row(kVx), states.row(kVy), states.row(kVz);
    position_ = ChebyshevInterpolant(position, t0, tf);
    velocity_ = ChebyshevInterpolant(velocity, t0, tf);
    acceleration_ = ChebyshevInterpolant(accelerations, t0, tf);
    jerk_ = acceleration_.derivative(1);
    snap_ = jerk_.derivative(1);
  }

  bool empty() const { return states_.num_points() == 0; }
  int num_nodes() const { return states_.num_points(); }
  double t0() const { return states_.t0(); }
  double tf() const { return states_.tf(); }
  double duration() const { return tf() - t0(); }
  double node_time(int k) const { return states_.node_time(k); }

  /// Values at the nodes: 10 x n states, 3 x n inputs, 3 x n accelerations.
  const Eigen::MatrixXd& node_states() const { return states_.node_values(); }
  const Eigen::MatrixXd& node_inputs() const { return inputs_.node_values(); }
  const Eigen::MatrixXd& node_accelerations() const { return acceleration_.node_values(); }

  /// Flat-output jet at t (eq. (FC9)); t is clamped to [t0, tf].
  FlatJet jet(double t) const {
    FlatJet J;
    Eigen::Vector3d column;
    const std::array<const ChebyshevInterpolant*, 5> parts{&position_, &velocity_, &acceleration_,
                                                           &jerk_, &snap_};
    for (int k = 0; k < 5; ++k) {
      parts[static_cast<std::size_t>(k)]->evaluate(t, column);
      J.col(k) = column;
    }
    return J;
  }

  /// Interpolated state X(t) and input U(t).
  State state(double t) const {
    State X;
    states_.evaluate(t, X);
    return X;
  }
  Input input(double t) const {
    Input U;
    inputs_.evaluate(t, U);
    return U;
  }

 private:
  ChebyshevInterpolant states_, inputs_, position_, velocity_, acceleration_, jerk_, snap_;
};

}  // namespace flatquad

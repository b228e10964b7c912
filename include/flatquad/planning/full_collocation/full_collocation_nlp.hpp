// FullCollocationNlp: conventional full-state direct collocation of a PlanningProblem, the
// baseline the paper compares its flat formulation with (Sec. 7.1: "(10 + 3) * 25 = 325"
// variables). docs/full-collocation.md states the NLP; the equation tags (FC1)-(FC10) refer to it.
// The layout of variables and rows, the nodes and the bounds are FullCollocationModel's
// (full_collocation_model.hpp); this class evaluates.
//
// Constraints:
//   sum_j D_kj X_j - (T/2) f(X_k, U_k) = 0    k = 0..n-1, model (7)-(11) as defects    (FC2)
//   X_0 = X(t0), X_(n-1) = X(tf)              fixed variables, (12)-(13)               (FC3)
//   boxes (14)-(18), body rates, u1 in [max(0, u1_min), u1_max], u2, u3 bounds
//                                             variable bounds at every node            (FC4)
//   (u1/M) cos(theta) cos(phi) >= a_lift      g + z'' >= a_lift (thrust up)             (FC5)
//   x'^2 + y'^2 + z'^2 <= v_max^2             when a speed bound is set, interior nodes (FC6)
//   h_o(x_k, y_k, z_k) >= 0                   obstacles (20), interior nodes            (FC7)
//   h_o(P(tau_s)) >= 0,  p_min,a <= P_a(tau_s) <= p_max,a
//                                             refinement sites between nodes: P(tau) =
//                                             sum_k l_k(tau) p_k, the interpolated position (FC10)
// D is the CGL differentiation matrix (spline/chebyshev.hpp, (C3)); d/dt = (2/T) d/dtau. The end
// nodes carry no obstacle or speed rows: their states are fixed and checked at construction.
// l_k are the Lagrange polynomials of the nodes (barycentric form (C2)), so a site row couples the
// positions of every node (dense Jacobian row, dense position-position Hessian block).
//
// Costs (FC8), with Clenshaw-Curtis weights w_k (C4) and a_k = f_v(X_k, U_k) = (x'', y'', z'')_k:
//   min derivative of order q (2, 3, 4):  J = (T/2) sum_k w_k |((2/T) D)^(q-2) a|_k^2
//       = (2/T)^(2q-5) sum_axes a^T Q a,  Q = (D^(q-2))^T W D^(q-2)
//   min effort (118):                     J = (T/2) sum_k w_k (w1 u1_k^2 + w2 u2_k^2 + w3 u3_k^2)
//   min time (117):                       J = T   (needs a free horizon)
//
// Derivatives are exact: the nonlinear node functions (accelerations, lift, obstacles) are
// evaluated on autodiff::Dual2 numbers; the jerk/snap cost couples every pair of nodes through Q:
//   d2J/dy_i dy_j = c [2 Q_ij sum_axes grad a_i grad a_j^T
//                      + delta_ij 2 sum_axes (Q a)_i Hess a_i]
// with y_k = (theta_k, phi_k, u1_k) and c = (2/T)^(2q-5). Structures (Jacobian, lower-triangle
// Hessian) are built once (detail/slots.hpp); callbacks only fill preallocated arrays and never
// allocate or throw.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "flatquad/core/error.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/detail/autodiff/dual2.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/nlp/evaluation_cache.hpp"
#include "flatquad/nlp/problem.hpp"
#include "flatquad/planning/full_collocation/detail/slots.hpp"
#include "flatquad/planning/full_collocation/full_collocation_model.hpp"
#include "flatquad/planning/full_collocation/full_collocation_trajectory.hpp"
#include "flatquad/planning/planning_problem.hpp"

namespace flatquad {

class FullCollocationNlp final : public nlp::Problem, public FullCollocationModel {
 public:
  /// Builds the NLP for `problem` on `num_nodes` CGL points (0: problem.collocation.points),
  /// with refinement `sites` between the nodes and lift and obstacle rows at `rows` (default:
  /// every node). Throws Error when the problem cannot be posed.
  explicit FullCollocationNlp(const PlanningProblem& problem, int num_nodes = 0,
                              std::vector<FullCollocationSite> sites = {},
                              const FullCollocationNodeRows& rows = {})
      : FullCollocationModel(problem, num_nodes, std::move(sites), rows),
        slots_(detail::build_full_collocation_slots(*this)),
        cache_(variable_count()) {
    acc_.assign(static_cast<std::size_t>(n_), {});
    for (auto& q : qa_) q.assign(static_cast<std::size_t>(n_), 0.0);
    x0_ = straight_line_point();
  }

  // ---- initial point ------------------------------------------------------------------------
  /// The starting point handed to solvers (default: straight_line_point()).
  const Eigen::VectorXd& start_point() const { return x0_; }
  /// Starts from straight_line_point() again.
  void set_straight_line_guess() { x0_ = straight_line_point(); }
  void set_start_point(const Eigen::VectorXd& x) {
    require(x.size() == variable_count(), "FullCollocationNlp: expected a start of size " +
                                              std::to_string(variable_count()) + ", got " +
                                              std::to_string(x.size()));
    x0_ = x;
  }

  // ---- nlp::Problem -------------------------------------------------------------------------
  int num_variables() const override { return variable_count(); }
  int num_constraints() const override { return row_count(); }
  void bounds(double* xl, double* xu, double* gl, double* gu) const override {
    write_bounds(xl, xu, gl, gu);
  }
  void initial_point(double* x) const override {
    for (int j = 0; j < variable_count(); ++j) x[j] = x0_[j];
  }
  const nlp::Sparsity& jacobian_sparsity() const override { return slots_.jacobian; }
  const nlp::Sparsity& hessian_sparsity() const override { return slots_.hessian; }

  bool objective(const double* x, bool new_x, double* f) override {
    if (!update(x, new_x)) return false;
    const double T = horizon(x);
    switch (problem_.cost.kind) {
      case CostKind::kMinTime:
        *f = T;
        break;
      case CostKind::kMinEffort: {
        const Eigen::Vector3d& w = problem_.cost.effort_weights;
        double s = 0.0;
        for (int k = 0; k < n_; ++k) {
          double node = 0.0;
          for (int i = 0; i < kInputs; ++i) {
            const double u = x[input_variable(k, i)];
            node += w[i] * u * u;
          }
          s += weights_[k] * node;
        }
        *f = 0.5 * T * s;
        break;
      }
      case CostKind::kMinDerivative:
        *f = cost_factor(T) * quadratic_sum();
        break;
    }
    return std::isfinite(*f);
  }

  bool gradient(const double* x, bool new_x, double* grad) override {
    if (!update(x, new_x)) return false;
    const int nv = variable_count();
    for (int j = 0; j < nv; ++j) grad[j] = 0.0;
    const double T = horizon(x);
    switch (problem_.cost.kind) {
      case CostKind::kMinTime:
        grad[horizon_variable()] = 1.0;
        break;
      case CostKind::kMinEffort: {
        const Eigen::Vector3d& w = problem_.cost.effort_weights;
        double s = 0.0;
        for (int k = 0; k < n_; ++k) {
          for (int i = 0; i < kInputs; ++i) {
            const double u = x[input_variable(k, i)];
            grad[input_variable(k, i)] = T * weights_[k] * w[i] * u;
            s += weights_[k] * w[i] * u * u;
          }
        }
        if (free_horizon_) grad[horizon_variable()] = 0.5 * s;
        break;
      }
      case CostKind::kMinDerivative: {
        const double c = cost_factor(T);
        for (int k = 0; k < n_; ++k) {
          for (int v = 0; v < 3; ++v) {
            double g = 0.0;
            for (int a = 0; a < 3; ++a) g += 2.0 * qa_[a][k] * acc_[k][a].g[v];
            grad[attitude_variable(k, v)] = c * g;
          }
        }
        if (free_horizon_) {
          grad[horizon_variable()] = -cost_exponent_ * c / T * quadratic_sum();
        }
        break;
      }
    }
    for (int j = 0; j < nv; ++j) {
      if (!std::isfinite(grad[j])) return false;
    }
    return true;
  }

  bool constraints(const double* x, bool new_x, double* g) override {
    if (!update(x, new_x)) return false;
    using namespace state_index;
    const double half_T = 0.5 * horizon(x);
    int row = 0;
    for (int k = 0; k < n_; ++k) {
      const std::array<double, kStates> f = dynamics(x, k);
      for (int i = 0; i < kStates; ++i, ++row) {
        double dx = 0.0;
        for (int j = 0; j < n_; ++j) dx += D_(k, j) * x[state_variable(j, i)];
        g[row] = dx - half_T * f[static_cast<std::size_t>(i)];
      }
    }
    for (int k : lift_nodes_) g[row++] = acc_[k][2].v + problem_.vehicle.gravity;
    if (has_speed_) {
      for (int k = 1; k < n_ - 1; ++k, ++row) {
        const double vx = x[state_variable(k, kVx)], vy = x[state_variable(k, kVy)],
                     vz = x[state_variable(k, kVz)];
        g[row] = vx * vx + vy * vy + vz * vz;
      }
    }
    for (const auto& [o, k] : obstacle_rows_) {
      g[row++] = level_set<PowerMethod::kStdPow>(surfaces_[static_cast<std::size_t>(o)],
                                                 x[state_variable(k, kX)], x[state_variable(k, kY)],
                                                 x[state_variable(k, kZ)]);
    }
    for (std::size_t i = 0; i < sites_.size(); ++i, ++row) {
      const Eigen::Vector3d P = site_position(x, i);
      const FullCollocationSite& site = sites_[i];
      g[row] = site.obstacle >= 0
                   ? level_set<PowerMethod::kStdPow>(
                         surfaces_[static_cast<std::size_t>(site.obstacle)], P[0], P[1], P[2])
                   : P[site.axis];
    }
    for (int i = 0; i < row; ++i) {
      if (!std::isfinite(g[i])) return false;
    }
    return true;
  }

  bool jacobian(const double* x, bool new_x, double* values) override {
    if (!update(x, new_x)) return false;
    using namespace state_index;
    const int nnz = slots_.jacobian.nonzeros();
    for (int s = 0; s < nnz; ++s) values[s] = 0.0;
    const double T = horizon(x);
    const double half_T = 0.5 * T;
    const VehicleParameters& v = problem_.vehicle;
    for (int k = 0; k < n_; ++k) {
      const std::array<double, kStates> f = dynamics(x, k);
      for (int i = 0; i < kStates; ++i) {
        const detail::DefectSlots& s = slots_.defect[static_cast<std::size_t>(kStates * k + i)];
        for (int j = 0; j < n_; ++j) values[s.linear[static_cast<std::size_t>(j)]] += D_(k, j);
        if (free_horizon_) values[s.horizon] += -0.5 * f[static_cast<std::size_t>(i)];
      }
      // -(T/2) df_i/dz_k
      auto add = [&](int i, int which, double value) {
        values[slots_.defect[static_cast<std::size_t>(kStates * k + i)]
                   .nonlinear[static_cast<std::size_t>(which)]] += -half_T * value;
      };
      add(kX, 0, 1.0);
      add(kY, 0, 1.0);
      add(kZ, 0, 1.0);
      add(kTheta, 0, 1.0);
      add(kPhi, 0, 1.0);
      add(kThetaDot, 0, v.arm_length / v.inertia_y);
      add(kPhiDot, 0, v.arm_length / v.inertia_x);
      for (int a = 0; a < 3; ++a) {
        const int i = a == 0 ? kVx : (a == 1 ? kVy : kVz);
        for (int w = 0; w < 3; ++w) add(i, w, acc_[k][a].g[static_cast<std::size_t>(w)]);
      }
    }
    for (std::size_t r = 0; r < lift_nodes_.size(); ++r) {
      const int k = lift_nodes_[r];
      for (int w = 0; w < 3; ++w) {
        values[slots_.lift[r][static_cast<std::size_t>(w)]] +=
            acc_[static_cast<std::size_t>(k)][2].g[static_cast<std::size_t>(w)];
      }
    }
    if (has_speed_) {
      for (int k = 1; k < n_ - 1; ++k) {
        const auto& s = slots_.speed[static_cast<std::size_t>(k)];
        values[s[0]] += 2.0 * x[state_variable(k, kVx)];
        values[s[1]] += 2.0 * x[state_variable(k, kVy)];
        values[s[2]] += 2.0 * x[state_variable(k, kVz)];
      }
    }
    for (std::size_t r = 0; r < obstacle_rows_.size(); ++r) {
      const auto [o, k] = obstacle_rows_[r];
      const autodiff::Dual2<3> h = obstacle_dual(x, static_cast<std::size_t>(o), k);
      const auto& s = slots_.obstacle[r];
      for (int w = 0; w < 3; ++w)
        values[s[static_cast<std::size_t>(w)]] += h.g[static_cast<std::size_t>(w)];
    }
    for (std::size_t i = 0; i < sites_.size(); ++i) {
      std::array<double, 3> grad{};
      if (sites_[i].obstacle >= 0) {
        const autodiff::Dual2<3> h = site_obstacle_dual(x, i);
        grad = h.g;
      } else {
        grad[static_cast<std::size_t>(sites_[i].axis)] = 1.0;
      }
      const std::vector<double>& l = site_basis_[i];
      const std::vector<int>& slots = slots_.site_jacobian[i];
      for (int k = 0; k < n_; ++k) {
        for (int a = 0; a < 3; ++a) {
          values[slots[static_cast<std::size_t>(3 * k + a)]] +=
              grad[static_cast<std::size_t>(a)] * l[static_cast<std::size_t>(k)];
        }
      }
    }
    for (int s = 0; s < nnz; ++s) {
      if (!std::isfinite(values[s])) return false;
    }
    return true;
  }

  bool hessian(const double* x, bool new_x, double sigma, const double* lambda,
               double* values) override {
    if (!update(x, new_x)) return false;
    using namespace state_index;
    const int nnz = slots_.hessian.nonzeros();
    for (int s = 0; s < nnz; ++s) values[s] = 0.0;
    const double T = horizon(x);
    const double half_T = 0.5 * T;
    const VehicleParameters& v = problem_.vehicle;

    // Defects: -(T/2) Hess f_i for the three accelerations; T-cross terms -(1/2) df_i/dz.
    for (int k = 0; k < n_; ++k) {
      const auto& att = slots_.attitude[static_cast<std::size_t>(k)];
      const double* lam = lambda + kStates * k;
      for (int a = 0; a < 3; ++a) {
        const int i = a == 0 ? kVx : (a == 1 ? kVy : kVz);
        for (int h = 0; h < 6; ++h) {
          values[att[static_cast<std::size_t>(h)]] +=
              -half_T * lam[i] * acc_[k][a].h[static_cast<std::size_t>(h)];
        }
      }
      if (free_horizon_) {
        const auto& ts = slots_.horizon[static_cast<std::size_t>(k)];
        auto add_t = [&](int component, double value) {
          values[ts[static_cast<std::size_t>(component)]] += value;
        };
        add_t(kVx, -0.5 * lam[kX]);
        add_t(kVy, -0.5 * lam[kY]);
        add_t(kVz, -0.5 * lam[kZ]);
        add_t(kThetaDot, -0.5 * lam[kTheta]);
        add_t(kPhiDot, -0.5 * lam[kPhi]);
        add_t(kStates + 1, -0.5 * lam[kThetaDot] * v.arm_length / v.inertia_y);
        add_t(kStates + 2, -0.5 * lam[kPhiDot] * v.arm_length / v.inertia_x);
        for (int a = 0; a < 3; ++a) {
          const int i = a == 0 ? kVx : (a == 1 ? kVy : kVz);
          add_t(kTheta, -0.5 * lam[i] * acc_[k][a].g[0]);
          add_t(kPhi, -0.5 * lam[i] * acc_[k][a].g[1]);
          add_t(kStates + 0, -0.5 * lam[i] * acc_[k][a].g[2]);
        }
      }
    }
    int row = num_defect_rows();
    for (int k : lift_nodes_) {
      const auto& att = slots_.attitude[static_cast<std::size_t>(k)];
      for (int h = 0; h < 6; ++h) {
        values[att[static_cast<std::size_t>(h)]] +=
            lambda[row] * acc_[static_cast<std::size_t>(k)][2].h[static_cast<std::size_t>(h)];
      }
      ++row;
    }
    if (has_speed_) {
      for (int k = 1; k < n_ - 1; ++k, ++row) {
        const auto& s = slots_.speed_hessian[static_cast<std::size_t>(k)];
        for (int w = 0; w < 3; ++w) values[s[static_cast<std::size_t>(w)]] += 2.0 * lambda[row];
      }
    }
    for (const auto& [o, k] : obstacle_rows_) {
      const autodiff::Dual2<3> h = obstacle_dual(x, static_cast<std::size_t>(o), k);
      const auto& s = slots_.position[static_cast<std::size_t>(k)];
      for (int e = 0; e < 6; ++e) {
        values[s[static_cast<std::size_t>(e)]] += lambda[row] * h.h[static_cast<std::size_t>(e)];
      }
      ++row;
    }
    // Sites: lambda Hess h(P) (x) l l^T over the positions of every pair of nodes.
    for (std::size_t i = 0; i < sites_.size(); ++i, ++row) {
      if (sites_[i].obstacle < 0 || lambda[row] == 0.0) continue;
      const autodiff::Dual2<3> h = site_obstacle_dual(x, i);
      const std::vector<double>& l = site_basis_[i];
      for (int p = 0; p < 3 * n_; ++p) {
        const double lp = lambda[row] * l[static_cast<std::size_t>(p / 3)];
        if (lp == 0.0) continue;
        for (int q = 0; q <= p; ++q) {
          const double w = l[static_cast<std::size_t>(q / 3)];
          if (w == 0.0) continue;
          values[slots_.position_pair[static_cast<std::size_t>(p * 3 * n_ + q)]] +=
              lp * w * h.hessian(p % 3, q % 3);
        }
      }
    }

    // Cost.
    if (sigma != 0.0) {
      switch (problem_.cost.kind) {
        case CostKind::kMinTime:
          break;
        case CostKind::kMinEffort: {
          const Eigen::Vector3d& w = problem_.cost.effort_weights;
          for (int k = 0; k < n_; ++k) {
            values[slots_.attitude[static_cast<std::size_t>(k)][5]] +=
                sigma * T * weights_[k] * w[0];
            values[slots_.torque[static_cast<std::size_t>(k)][0]] += sigma * T * weights_[k] * w[1];
            values[slots_.torque[static_cast<std::size_t>(k)][1]] += sigma * T * weights_[k] * w[2];
            if (free_horizon_) {
              const auto& ts = slots_.horizon[static_cast<std::size_t>(k)];
              for (int i = 0; i < kInputs; ++i) {
                values[ts[static_cast<std::size_t>(kStates + i)]] +=
                    sigma * weights_[k] * w[i] * x[input_variable(k, i)];
              }
            }
          }
          break;
        }
        case CostKind::kMinDerivative:
          add_derivative_cost_hessian(x, sigma, values);
          break;
      }
    }
    for (int s = 0; s < nnz; ++s) {
      if (!std::isfinite(values[s])) return false;
    }
    return true;
  }

  bool inequality_constraints_are_linear() const override { return false; }
  std::string variable_name(int j) const override { return name_of_variable(j); }
  std::string constraint_name(int i) const override { return name_of_row(i); }

 private:
  // The node accelerations (Dual2 over y_k) and Q a at x, recomputed when x is new.
  bool update(const double* x, bool new_x) {
    cache_.at(x, new_x);
    return cache_.values([&] { return compute_values(x); });
  }

  bool compute_values(const double* x) {
    const int nv = variable_count();
    for (int j = 0; j < nv; ++j) {
      if (!std::isfinite(x[j])) return false;
    }
    using D2 = autodiff::Dual2<3>;
    const double inv_mass = 1.0 / problem_.vehicle.mass;
    for (int k = 0; k < n_; ++k) {
      const D2 th = D2::variable(x[attitude_variable(k, 0)], 0);
      const D2 ph = D2::variable(x[attitude_variable(k, 1)], 1);
      const D2 u1 = D2::variable(x[attitude_variable(k, 2)], 2);
      const D2 a = u1 * inv_mass;
      const D2 cph = autodiff::cos(ph);
      auto& acc = acc_[static_cast<std::size_t>(k)];
      acc[0] = a * autodiff::sin(th) * cph;
      acc[1] = -(a * autodiff::sin(ph));
      acc[2] = a * autodiff::cos(th) * cph - problem_.vehicle.gravity;
    }
    if (derivative_cost_) {
      for (int a = 0; a < 3; ++a) {
        for (int i = 0; i < n_; ++i) {
          double s = 0.0;
          for (int j = 0; j < n_; ++j)
            s += Q_(i, j) * acc_[static_cast<std::size_t>(j)][static_cast<std::size_t>(a)].v;
          qa_[static_cast<std::size_t>(a)][static_cast<std::size_t>(i)] = s;
        }
      }
    }
    return true;
  }

  // sum_axes a^T Q a
  double quadratic_sum() const {
    double s = 0.0;
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k < n_; ++k) {
        s += acc_[static_cast<std::size_t>(k)][static_cast<std::size_t>(a)].v *
             qa_[static_cast<std::size_t>(a)][static_cast<std::size_t>(k)];
      }
    }
    return s;
  }
  double cost_factor(double T) const { return std::pow(2.0 / T, cost_exponent_); }

  void add_derivative_cost_hessian(const double* x, double sigma, double* values) const {
    const double T = horizon(x);
    const double c = sigma * cost_factor(T);
    // Node-diagonal blocks: 2 Q_kk grad a grad a^T + 2 (Q a)_k Hess a.
    for (int k = 0; k < n_; ++k) {
      const auto& acc = acc_[static_cast<std::size_t>(k)];
      const auto& att = slots_.attitude[static_cast<std::size_t>(k)];
      int e = 0;
      for (int p = 0; p < 3; ++p) {
        for (int r = 0; r <= p; ++r, ++e) {
          double h = 0.0;
          for (int a = 0; a < 3; ++a) {
            const auto& d = acc[static_cast<std::size_t>(a)];
            h += 2.0 * Q_(k, k) * d.g[static_cast<std::size_t>(p)] *
                     d.g[static_cast<std::size_t>(r)] +
                 2.0 * qa_[static_cast<std::size_t>(a)][static_cast<std::size_t>(k)] *
                     d.h[static_cast<std::size_t>(e)];
          }
          values[att[static_cast<std::size_t>(e)]] += c * h;
        }
      }
    }
    if (problem_.cost.derivative_order > 2) {
      for (int i = 1; i < n_; ++i) {
        const auto& ai = acc_[static_cast<std::size_t>(i)];
        for (int j = 0; j < i; ++j) {
          const auto& aj = acc_[static_cast<std::size_t>(j)];
          const double q = 2.0 * c * Q_(i, j);
          for (int p = 0; p < 3; ++p) {
            for (int r = 0; r < 3; ++r) {
              double h = 0.0;
              for (int a = 0; a < 3; ++a) {
                h += ai[static_cast<std::size_t>(a)].g[static_cast<std::size_t>(p)] *
                     aj[static_cast<std::size_t>(a)].g[static_cast<std::size_t>(r)];
              }
              values[slots_.cross[static_cast<std::size_t>(slots_.cross_index(i, j, p, r))]] +=
                  q * h;
            }
          }
        }
      }
    }
    if (free_horizon_) {
      // J = c(T) S:  d2J/dT2 = e (e + 1) c S / T^2,  d2J/dT dy_k = -(e / T) dJ/dy_k.
      const double e = cost_exponent_;
      values[slots_.horizon_horizon] += e * (e + 1.0) * c / (T * T) * quadratic_sum();
      for (int k = 0; k < n_; ++k) {
        const auto& ts = slots_.horizon[static_cast<std::size_t>(k)];
        for (int v = 0; v < 3; ++v) {
          double g = 0.0;
          for (int a = 0; a < 3; ++a) {
            g += 2.0 * qa_[static_cast<std::size_t>(a)][static_cast<std::size_t>(k)] *
                 acc_[static_cast<std::size_t>(k)][static_cast<std::size_t>(a)]
                     .g[static_cast<std::size_t>(v)];
          }
          const int component =
              v == 0 ? state_index::kTheta : (v == 1 ? state_index::kPhi : kStates);
          values[ts[static_cast<std::size_t>(component)]] += -(e / T) * c * g;
        }
      }
    }
  }

  // f(X_k, U_k) of (7)-(11), using the cached accelerations.
  std::array<double, kStates> dynamics(const double* x, int k) const {
    using namespace state_index;
    const VehicleParameters& v = problem_.vehicle;
    const auto& acc = acc_[static_cast<std::size_t>(k)];
    std::array<double, kStates> f{};
    f[kX] = x[state_variable(k, kVx)];
    f[kVx] = acc[0].v;
    f[kY] = x[state_variable(k, kVy)];
    f[kVy] = acc[1].v;
    f[kZ] = x[state_variable(k, kVz)];
    f[kVz] = acc[2].v;
    f[kTheta] = x[state_variable(k, kThetaDot)];
    f[kThetaDot] = v.arm_length / v.inertia_y * x[input_variable(k, 1)];
    f[kPhi] = x[state_variable(k, kPhiDot)];
    f[kPhiDot] = v.arm_length / v.inertia_x * x[input_variable(k, 2)];
    return f;
  }

  // P(tau_s) = sum_k l_k(tau_s) p_k
  Eigen::Vector3d site_position(const double* x, std::size_t i) const {
    Eigen::Vector3d P = Eigen::Vector3d::Zero();
    const std::vector<double>& l = site_basis_[i];
    for (int k = 0; k < n_; ++k) {
      for (int a = 0; a < 3; ++a)
        P[a] += l[static_cast<std::size_t>(k)] * x[position_variable(k, a)];
    }
    return P;
  }

  autodiff::Dual2<3> site_obstacle_dual(const double* x, std::size_t i) const {
    using D2 = autodiff::Dual2<3>;
    const Eigen::Vector3d P = site_position(x, i);
    return level_set<PowerMethod::kStdPow>(surfaces_[static_cast<std::size_t>(sites_[i].obstacle)],
                                           D2::variable(P[0], 0), D2::variable(P[1], 1),
                                           D2::variable(P[2], 2));
  }

  autodiff::Dual2<3> obstacle_dual(const double* x, std::size_t o, int k) const {
    using D2 = autodiff::Dual2<3>;
    using namespace state_index;
    return level_set<PowerMethod::kStdPow>(surfaces_[o], D2::variable(x[state_variable(k, kX)], 0),
                                           D2::variable(x[state_variable(k, kY)], 1),
                                           D2::variable(x[state_variable(k, kZ)], 2));
  }

  detail::FullCollocationSlots slots_;
  Eigen::VectorXd x0_;
  nlp::EvaluationCache cache_;
  std::vector<std::array<autodiff::Dual2<3>, 3>> acc_;
  std::array<std::vector<double>, 3> qa_;
};

}  // namespace flatquad

// FullCollocationNlp: conventional full-state direct collocation of a PlanningProblem, the
// baseline the paper compares its flat formulation with (Sec. 7.1: "(10 + 3) * 25 = 325"
// variables). docs/full-collocation.md states the NLP; the equation tags (FC1)-(FC10) refer to it.
//
// Unknowns, at n ascending Chebyshev-Gauss-Lobatto points tau_k (eq. (35)) of [t0, t0 + T]:
//
//   z_k = (X_k, U_k) in R^13,  X = (x, x', y, y', z, z', theta, theta', phi, phi'),
//   U = (u1, u2, u3), and the horizon T when it is free; variable j = 13 k + component, T last
//                                                                                         (FC1)
//
// Constraints:
//   sum_j D_kj X_j - (T/2) f(X_k, U_k) = 0    k = 0..n-1, model (7)-(11) as defects    (FC2)
//   X_0 = X(t0), X_(n-1) = X(tf)              fixed variables, (12)-(13)               (FC3)
//   boxes (14)-(18), body rates, u1 in [max(0, u1_min), u1_max], u2, u3 bounds
//                                             variable bounds at every node            (FC4)
//   (u1/M) cos(theta) cos(phi) >= a_lift      g + z'' >= a_lift (thrust up), all nodes  (FC5)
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
// Hessian) are built once; callbacks only fill preallocated arrays and never allocate or throw.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "flatquad/autodiff/dual2.hpp"
#include "flatquad/core/error.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/flatness/flatness_map.hpp"
#include "flatquad/nlp/problem.hpp"
#include "flatquad/planning/full_collocation_trajectory.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/spline/chebyshev.hpp"

namespace flatquad {

namespace detail {

/// Assigns one slot per distinct (row, col) in insertion order; used once, at construction.
class SlotTable {
 public:
  int slot(int row, int col) {
    const auto [it, inserted] =
        index_.try_emplace({row, col}, static_cast<int>(pattern_.rows.size()));
    if (inserted) {
      pattern_.rows.push_back(row);
      pattern_.cols.push_back(col);
    }
    return it->second;
  }
  /// Lower-triangle slot of a symmetric matrix.
  int symmetric_slot(int i, int j) { return i >= j ? slot(i, j) : slot(j, i); }
  nlp::Sparsity release() {
    index_.clear();
    return std::move(pattern_);
  }

 private:
  std::map<std::pair<int, int>, int> index_;
  nlp::Sparsity pattern_;
};

}  // namespace detail

/// A constraint on the interpolated position at normalized time tau, between the nodes (FC10):
/// obstacle `obstacle` (index into PlanningProblem::obstacles) when >= 0, else the position box
/// on axis `axis` (0 x, 1 y, 2 z). Added by refinement where the dense check finds violations.
struct FullCollocationSite {
  int obstacle = -1;
  int axis = -1;
  double tau = 0.0;
  bool operator<(const FullCollocationSite& o) const {
    if (obstacle != o.obstacle) return obstacle < o.obstacle;
    if (axis != o.axis) return axis < o.axis;
    return tau < o.tau;
  }
  bool operator==(const FullCollocationSite& o) const {
    return obstacle == o.obstacle && axis == o.axis && tau == o.tau;
  }
};

class FullCollocationNlp final : public nlp::Problem {
 public:
  static constexpr int kStates = 10;
  static constexpr int kInputs = 3;
  static constexpr int kNodeSize = kStates + kInputs;
  static constexpr int kMaxNodes = 400;

  /// Builds the NLP for `problem` on `num_nodes` CGL points (0: problem.collocation.points),
  /// with refinement `sites` between the nodes (sorted, duplicates dropped). Throws Error when the
  /// problem cannot be posed (see validate_problem()).
  explicit FullCollocationNlp(const PlanningProblem& problem, int num_nodes = 0,
                              std::vector<FullCollocationSite> sites = {})
      : problem_(problem),
        n_(num_nodes > 0 ? num_nodes : problem.collocation.points),
        free_horizon_(problem.horizon.free),
        surfaces_(),
        sites_(std::move(sites)) {
    validate_problem();
    std::sort(sites_.begin(), sites_.end());
    sites_.erase(std::unique(sites_.begin(), sites_.end()), sites_.end());
    for (const FullCollocationSite& site : sites_) {
      const bool obstacle =
          site.obstacle >= 0 && site.obstacle < static_cast<int>(problem_.obstacles.size());
      const bool box = site.obstacle < 0 && site.axis >= 0 && site.axis < 3;
      require((obstacle || box) && std::isfinite(site.tau) && site.tau >= -1.0 && site.tau <= 1.0,
              "full collocation site: expected an obstacle index or an axis, and tau in [-1, 1]");
    }
    tau_ = chebyshev_gauss_lobatto_points(n_);
    D_ = chebyshev_differentiation_matrix(n_);
    weights_ = clenshaw_curtis_weights(n_);
    const Eigen::VectorXd barycentric = chebyshev_barycentric_weights(n_);
    site_basis_.assign(sites_.size(), std::vector<double>(static_cast<std::size_t>(n_), 0.0));
    for (std::size_t i = 0; i < sites_.size(); ++i) {
      // Lagrange basis l_k(tau) in barycentric form (C2); exact 0/1 at a node.
      std::vector<double>& l = site_basis_[i];
      const double t = sites_[i].tau;
      int hit = -1;
      for (int k = 0; k < n_; ++k) {
        if (t == tau_[k]) hit = k;
      }
      if (hit >= 0) {
        l[static_cast<std::size_t>(hit)] = 1.0;
        continue;
      }
      double sum = 0.0;
      for (int k = 0; k < n_; ++k) {
        l[static_cast<std::size_t>(k)] = barycentric[k] / (t - tau_[k]);
        sum += l[static_cast<std::size_t>(k)];
      }
      for (double& v : l) v /= sum;
    }
    for (const Superellipsoid& ob : problem_.obstacles) {
      surfaces_.push_back(constraint_surface(ob, problem_.safety_margin));
    }
    has_speed_ = std::isfinite(problem_.bounds.max_speed);
    derivative_cost_ = problem_.cost.kind == CostKind::kMinDerivative;
    if (derivative_cost_) {
      const int q = problem_.cost.derivative_order;
      Eigen::MatrixXd M = Eigen::MatrixXd::Identity(n_, n_);
      for (int k = 0; k < q - 2; ++k) M = D_ * M;
      Q_ = M.transpose() * weights_.asDiagonal() * M;
      Q_ = 0.5 * (Q_ + Q_.transpose());
      cost_exponent_ = 2 * q - 5;
    }
    check_boundary_states();
    build_structure();
    allocate_workspace();
    set_straight_line_guess();
  }

  // ---- layout -------------------------------------------------------------------------------
  int num_nodes() const { return n_; }
  bool free_horizon() const { return free_horizon_; }
  static int state_variable(int node, int component) { return kNodeSize * node + component; }
  static int input_variable(int node, int component) {
    return kNodeSize * node + kStates + component;
  }
  /// Index of T, or -1 when the horizon is fixed.
  int horizon_variable() const { return free_horizon_ ? kNodeSize * n_ : -1; }
  double horizon(const double* x) const {
    return free_horizon_ ? x[kNodeSize * n_] : problem_.horizon.duration;
  }
  /// Physical time of node k for horizon T.
  double node_time(int k, double T) const { return problem_.t0 + 0.5 * T * (tau_[k] + 1.0); }
  const Eigen::VectorXd& nodes() const { return tau_; }
  const Eigen::MatrixXd& differentiation_matrix() const { return D_; }
  const Eigen::VectorXd& quadrature_weights() const { return weights_; }
  const PlanningProblem& planning_problem() const { return problem_; }

  int num_defect_rows() const { return kStates * n_; }
  int num_lift_rows() const { return n_; }
  int num_speed_rows() const { return has_speed_ ? n_ - 2 : 0; }
  int num_obstacle_rows() const { return static_cast<int>(surfaces_.size()) * (n_ - 2); }
  int num_site_rows() const { return static_cast<int>(sites_.size()); }
  const std::vector<FullCollocationSite>& sites() const { return sites_; }

  // ---- initial point ------------------------------------------------------------------------
  /// The starting point handed to solvers.
  const Eigen::VectorXd& start_point() const { return x0_; }
  void set_start_point(const Eigen::VectorXd& x) {
    require(x.size() == num_variables(), "FullCollocationNlp: expected a start of size " +
                                             std::to_string(num_variables()) + ", got " +
                                             std::to_string(x.size()));
    x0_ = x;
  }

  /// A start realizing the flat-output jet `jet(t)` on horizon T: states and inputs at the nodes
  /// through the exact flatness map (F1)-(F8), end states as fixed by the boundary conditions.
  /// Nodes where the map is undefined (g + z'' <= 0) get a hover state at the jet's position.
  Eigen::VectorXd point_from_jet(const std::function<FlatJet(double)>& jet, double T) const {
    const FlatnessMap map(problem_.vehicle);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(num_variables());
    for (int k = 0; k < n_; ++k) {
      const FlatJet J = jet(node_time(k, T));
      FlatStateInput si = map(J);
      if (si.status != FlatnessStatus::kOk) {
        si.state = State::Zero();
        si.state[state_index::kX] = J(0, 0);
        si.state[state_index::kY] = J(1, 0);
        si.state[state_index::kZ] = J(2, 0);
        si.input = Input(problem_.vehicle.mass * problem_.vehicle.gravity, 0.0, 0.0);
      }
      for (int i = 0; i < kStates; ++i) x[state_variable(k, i)] = si.state[i];
      for (int i = 0; i < kInputs; ++i) x[input_variable(k, i)] = si.input[i];
    }
    for (int i = 0; i < kStates; ++i) {
      x[state_variable(0, i)] = start_state_[i];
      x[state_variable(n_ - 1, i)] = goal_state_[i];
    }
    if (free_horizon_) x[horizon_variable()] = T;
    return x;
  }

  /// The default start: the straight line from start to goal position, followed with the
  /// rest-to-rest profile s(r) = 35 r^4 - 84 r^5 + 70 r^6 - 20 r^7, r = (t - t0)/T, whose velocity,
  /// acceleration and jerk vanish at both ends (so attitudes and body rates start and end at 0, as
  /// the fixed end states of a hover-to-hover problem require), mapped by flatness. Prefer
  /// point_from_jet() with the flat planner's initial guess to start both methods alike.
  void set_straight_line_guess() {
    const double T = initial_horizon();
    const Eigen::Vector3d p0 = problem_.start.position, pf = problem_.goal.position;
    const double t0 = problem_.t0;
    x0_ = point_from_jet(
        [&](double t) {
          const double r = std::min(1.0, std::max(0.0, (t - t0) / T));
          const double r2 = r * r, r3 = r2 * r;
          const std::array<double, 5> s{
              r2 * r2 * (35.0 - 84.0 * r + 70.0 * r2 - 20.0 * r3),
              140.0 * r3 * (1.0 - r) * (1.0 - r) * (1.0 - r) / T,
              420.0 * r2 * (1.0 - r) * (1.0 - r) * (1.0 - 2.0 * r) / (T * T),
              840.0 * r * (1.0 - r) * (1.0 - 5.0 * r + 5.0 * r2) / (T * T * T),
              840.0 * (1.0 - 12.0 * r + 30.0 * r2 - 20.0 * r3) / (T * T * T * T)};
          FlatJet J = FlatJet::Zero();
          J.col(0) = p0 + (pf - p0) * s[0];
          for (int k = 1; k <= 4; ++k) J.col(k) = (pf - p0) * s[static_cast<std::size_t>(k)];
          return J;
        },
        T);
  }

  double initial_horizon() const {
    const HorizonSpec& h = problem_.horizon;
    return h.free ? std::min(h.max, std::max(h.min, h.duration)) : h.duration;
  }

  // ---- solution -----------------------------------------------------------------------------
  /// The trajectory represented by x (interpolants of the node values, eq. (FC9)).
  FullCollocationTrajectory trajectory(const Eigen::VectorXd& x) const {
    require(x.size() == num_variables(), "FullCollocationNlp::trajectory: wrong size");
    Eigen::MatrixXd X(kStates, n_), U(kInputs, n_), A(3, n_);
    for (int k = 0; k < n_; ++k) {
      for (int i = 0; i < kStates; ++i) X(i, k) = x[state_variable(k, i)];
      for (int i = 0; i < kInputs; ++i) U(i, k) = x[input_variable(k, i)];
      const Eigen::Vector3d a = node_acceleration(x.data(), k);
      A.col(k) = a;
    }
    const double T = horizon(x.data());
    return FullCollocationTrajectory(X, U, A, problem_.t0, problem_.t0 + T);
  }

  /// Model (7)-(9) acceleration at node k.
  Eigen::Vector3d node_acceleration(const double* x, int k) const {
    const double u1 = x[input_variable(k, 0)], th = x[state_variable(k, state_index::kTheta)];
    const double ph = x[state_variable(k, state_index::kPhi)];
    const double a = u1 / problem_.vehicle.mass;
    return {a * std::sin(th) * std::cos(ph), -a * std::sin(ph),
            a * std::cos(th) * std::cos(ph) - problem_.vehicle.gravity};
  }

  // ---- nlp::Problem -------------------------------------------------------------------------
  int num_variables() const override { return kNodeSize * n_ + (free_horizon_ ? 1 : 0); }
  int num_constraints() const override {
    return num_defect_rows() + num_lift_rows() + num_speed_rows() + num_obstacle_rows() +
           num_site_rows();
  }

  void bounds(double* xl, double* xu, double* gl, double* gu) const override {
    using namespace state_index;
    const BoundsSpec& b = problem_.bounds;
    for (int k = 0; k < n_; ++k) {
      double* lo = xl + kNodeSize * k;
      double* hi = xu + kNodeSize * k;
      for (int i = 0; i < kNodeSize; ++i) {
        lo[i] = -nlp::kInfinity;
        hi[i] = nlp::kInfinity;
      }
      if (k == 0 || k == n_ - 1) {
        const State& fixed = k == 0 ? start_state_ : goal_state_;
        for (int i = 0; i < kStates; ++i) lo[i] = hi[i] = fixed[i];
      } else {
        lo[kX] = b.position_min[0];
        hi[kX] = b.position_max[0];
        lo[kY] = b.position_min[1];
        hi[kY] = b.position_max[1];
        lo[kZ] = b.position_min[2];
        hi[kZ] = b.position_max[2];
        lo[kTheta] = b.pitch.min;
        hi[kTheta] = b.pitch.max;
        lo[kPhi] = b.roll.min;
        hi[kPhi] = b.roll.max;
        lo[kThetaDot] = b.pitch_rate.min;
        hi[kThetaDot] = b.pitch_rate.max;
        lo[kPhiDot] = b.roll_rate.min;
        hi[kPhiDot] = b.roll_rate.max;
      }
      lo[kStates + 0] = std::max(0.0, b.thrust.min);
      hi[kStates + 0] = b.thrust.max;
      lo[kStates + 1] = b.pitch_torque.min;
      hi[kStates + 1] = b.pitch_torque.max;
      lo[kStates + 2] = b.roll_torque.min;
      hi[kStates + 2] = b.roll_torque.max;
    }
    if (free_horizon_) {
      xl[horizon_variable()] = problem_.horizon.min;
      xu[horizon_variable()] = problem_.horizon.max;
    }
    int row = 0;
    for (; row < num_defect_rows(); ++row) gl[row] = gu[row] = 0.0;
    for (int k = 0; k < n_; ++k, ++row) {
      gl[row] = b.min_lift_acceleration;
      gu[row] = nlp::kInfinity;
    }
    for (int k = 0; k < num_speed_rows(); ++k, ++row) {
      gl[row] = -nlp::kInfinity;
      gu[row] = b.max_speed * b.max_speed;
    }
    for (int k = 0; k < num_obstacle_rows(); ++k, ++row) {
      gl[row] = 0.0;
      gu[row] = nlp::kInfinity;
    }
    for (const FullCollocationSite& site : sites_) {
      if (site.obstacle >= 0) {
        gl[row] = 0.0;
        gu[row] = nlp::kInfinity;
      } else {
        gl[row] = b.position_min[site.axis];
        gu[row] = b.position_max[site.axis];
      }
      ++row;
    }
  }

  void initial_point(double* x) const override {
    for (int j = 0; j < num_variables(); ++j) x[j] = x0_[j];
  }
  const nlp::Sparsity& jacobian_sparsity() const override { return jacobian_; }
  const nlp::Sparsity& hessian_sparsity() const override { return hessian_; }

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
    const int nv = num_variables();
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
    for (int k = 0; k < n_; ++k, ++row) g[row] = acc_[k][2].v + problem_.vehicle.gravity;
    if (has_speed_) {
      for (int k = 1; k < n_ - 1; ++k, ++row) {
        const double vx = x[state_variable(k, kVx)], vy = x[state_variable(k, kVy)],
                     vz = x[state_variable(k, kVz)];
        g[row] = vx * vx + vy * vy + vz * vz;
      }
    }
    for (const ConstraintSurface& s : surfaces_) {
      for (int k = 1; k < n_ - 1; ++k, ++row) {
        g[row] = level_set<PowerMethod::kStdPow>(s, x[state_variable(k, kX)], x[state_variable(k, kY)],
                                     x[state_variable(k, kZ)]);
      }
    }
    for (std::size_t i = 0; i < sites_.size(); ++i, ++row) {
      const Eigen::Vector3d P = site_position(x, i);
      const FullCollocationSite& site = sites_[i];
      g[row] = site.obstacle >= 0
                   ? level_set<PowerMethod::kStdPow>(surfaces_[static_cast<std::size_t>(site.obstacle)], P[0],
                                         P[1], P[2])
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
    const int nnz = jacobian_.nonzeros();
    for (int s = 0; s < nnz; ++s) values[s] = 0.0;
    const double T = horizon(x);
    const double half_T = 0.5 * T;
    const VehicleParameters& v = problem_.vehicle;
    for (int k = 0; k < n_; ++k) {
      const std::array<double, kStates> f = dynamics(x, k);
      for (int i = 0; i < kStates; ++i) {
        const DefectSlots& s = defect_slots_[static_cast<std::size_t>(kStates * k + i)];
        for (int j = 0; j < n_; ++j) values[s.linear[static_cast<std::size_t>(j)]] += D_(k, j);
        if (free_horizon_) values[s.horizon] += -0.5 * f[static_cast<std::size_t>(i)];
      }
      // -(T/2) df_i/dz_k
      auto add = [&](int i, int which, double value) {
        values[defect_slots_[static_cast<std::size_t>(kStates * k + i)]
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
    for (int k = 0; k < n_; ++k) {
      for (int w = 0; w < 3; ++w) {
        values[lift_slots_[static_cast<std::size_t>(k)][static_cast<std::size_t>(w)]] +=
            acc_[k][2].g[static_cast<std::size_t>(w)];
      }
    }
    if (has_speed_) {
      for (int k = 1; k < n_ - 1; ++k) {
        const auto& s = speed_slots_[static_cast<std::size_t>(k)];
        values[s[0]] += 2.0 * x[state_variable(k, kVx)];
        values[s[1]] += 2.0 * x[state_variable(k, kVy)];
        values[s[2]] += 2.0 * x[state_variable(k, kVz)];
      }
    }
    for (std::size_t o = 0; o < surfaces_.size(); ++o) {
      for (int k = 1; k < n_ - 1; ++k) {
        const autodiff::Dual2<3> h = obstacle_dual(x, o, k);
        const auto& s = obstacle_slots_[o][static_cast<std::size_t>(k)];
        for (int w = 0; w < 3; ++w)
          values[s[static_cast<std::size_t>(w)]] += h.g[static_cast<std::size_t>(w)];
      }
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
      const std::vector<int>& slots = site_jacobian_slots_[i];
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
    const int nnz = hessian_.nonzeros();
    for (int s = 0; s < nnz; ++s) values[s] = 0.0;
    const double T = horizon(x);
    const double half_T = 0.5 * T;
    const VehicleParameters& v = problem_.vehicle;

    // Defects: -(T/2) Hess f_i for the three accelerations; T-cross terms -(1/2) df_i/dz.
    for (int k = 0; k < n_; ++k) {
      const auto& att = attitude_slots_[static_cast<std::size_t>(k)];
      const double* lam = lambda + kStates * k;
      for (int a = 0; a < 3; ++a) {
        const int i = a == 0 ? kVx : (a == 1 ? kVy : kVz);
        for (int h = 0; h < 6; ++h) {
          values[att[static_cast<std::size_t>(h)]] +=
              -half_T * lam[i] * acc_[k][a].h[static_cast<std::size_t>(h)];
        }
      }
      if (free_horizon_) {
        const auto& ts = horizon_slots_[static_cast<std::size_t>(k)];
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
    for (int k = 0; k < n_; ++k, ++row) {
      const auto& att = attitude_slots_[static_cast<std::size_t>(k)];
      for (int h = 0; h < 6; ++h) {
        values[att[static_cast<std::size_t>(h)]] +=
            lambda[row] * acc_[k][2].h[static_cast<std::size_t>(h)];
      }
    }
    if (has_speed_) {
      for (int k = 1; k < n_ - 1; ++k, ++row) {
        const auto& s = speed_hessian_slots_[static_cast<std::size_t>(k)];
        for (int w = 0; w < 3; ++w) values[s[static_cast<std::size_t>(w)]] += 2.0 * lambda[row];
      }
    }
    for (std::size_t o = 0; o < surfaces_.size(); ++o) {
      for (int k = 1; k < n_ - 1; ++k, ++row) {
        const autodiff::Dual2<3> h = obstacle_dual(x, o, k);
        const auto& s = position_slots_[static_cast<std::size_t>(k)];
        for (int e = 0; e < 6; ++e) {
          values[s[static_cast<std::size_t>(e)]] += lambda[row] * h.h[static_cast<std::size_t>(e)];
        }
      }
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
          values[position_pair_slots_[static_cast<std::size_t>(p * 3 * n_ + q)]] +=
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
            values[attitude_slots_[static_cast<std::size_t>(k)][5]] +=
                sigma * T * weights_[k] * w[0];
            values[torque_slots_[static_cast<std::size_t>(k)][0]] += sigma * T * weights_[k] * w[1];
            values[torque_slots_[static_cast<std::size_t>(k)][1]] += sigma * T * weights_[k] * w[2];
            if (free_horizon_) {
              const auto& ts = horizon_slots_[static_cast<std::size_t>(k)];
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

  std::string variable_name(int j) const override {
    if (free_horizon_ && j == horizon_variable()) return "horizon T";
    const int k = j / kNodeSize, c = j % kNodeSize;
    return component_name(c) + " at node " + std::to_string(k);
  }

  std::string constraint_name(int i) const override {
    if (i < num_defect_rows()) {
      return "defect of d/dt " + component_name(i % kStates) + " at node " +
             std::to_string(i / kStates);
    }
    i -= num_defect_rows();
    if (i < num_lift_rows()) return "lift g + z'' >= a_min at node " + std::to_string(i);
    i -= num_lift_rows();
    if (i < num_speed_rows()) return "speed at node " + std::to_string(i + 1);
    i -= num_speed_rows();
    if (i >= num_obstacle_rows()) {
      const FullCollocationSite& site = sites_[static_cast<std::size_t>(i - num_obstacle_rows())];
      const std::string where = " at tau = " + std::to_string(site.tau) + " (between nodes)";
      if (site.axis >= 0 && site.obstacle < 0) {
        return std::string("position ") + "xyz"[site.axis] + where;
      }
      const Superellipsoid& ob = problem_.obstacles[static_cast<std::size_t>(site.obstacle)];
      return (ob.name.empty() ? "obstacle " + std::to_string(site.obstacle + 1) : ob.name) + where;
    }
    const int o = i / (n_ - 2), k = i % (n_ - 2) + 1;
    const Superellipsoid& ob = problem_.obstacles[static_cast<std::size_t>(o)];
    const std::string name = ob.name.empty() ? "obstacle " + std::to_string(o + 1) : ob.name;
    return name + " at node " + std::to_string(k);
  }

 private:
  struct DefectSlots {
    std::vector<int> linear;         // n slots: columns X_(j, i), j = 0..n-1
    std::array<int, 3> nonlinear{};  // columns of df_i/dz_k (see build_structure)
    int horizon = -1;
  };

  static std::string component_name(int c) {
    static const char* names[kNodeSize] = {"x",      "x'",  "y",    "y'", "z",  "z'", "theta",
                                           "theta'", "phi", "phi'", "u1", "u2", "u3"};
    return names[c];
  }

  // y_k = (theta_k, phi_k, u1_k): the variables the accelerations depend on, in increasing
  // global index order (so local lower triangles are global lower triangles).
  static int attitude_variable(int k, int v) {
    return v == 0 ? state_variable(k, state_index::kTheta)
                  : (v == 1 ? state_variable(k, state_index::kPhi) : input_variable(k, 0));
  }

  void validate_problem() const {
    problem_.vehicle.validate();
    // D is dense: the defects alone have 10 n^2 Jacobian entries, the jerk cost (3n)^2 / 2
    // Hessian entries; 400 nodes is about 2 million of each.
    require(n_ >= 5 && n_ <= kMaxNodes,
            "full collocation: expected between 5 and " + std::to_string(kMaxNodes) +
                " collocation points (the differentiation matrix is dense), got " +
                std::to_string(n_));
    require(problem_.collocation.nodes == NodeDistribution::kChebyshevGaussLobatto,
            "full collocation: the pseudospectral differentiation matrix needs "
            "chebyshev_gauss_lobatto nodes (uniform nodes make polynomial interpolation "
            "ill-conditioned, Runge's phenomenon)");
    const CostSpec& c = problem_.cost;
    if (c.kind == CostKind::kMinDerivative) {
      require(c.derivative_order >= 2 && c.derivative_order <= 4,
              "full collocation: expected a cost derivative order of 2, 3 or 4, got " +
                  std::to_string(c.derivative_order));
      require(n_ >= c.derivative_order + 2,
              "full collocation: too few points for the cost's derivative order");
    }
    if (c.kind == CostKind::kMinTime) {
      require(problem_.horizon.free, "full collocation: min_time needs a free horizon");
    }
    if (c.kind == CostKind::kMinEffort) {
      require(c.effort_weights.allFinite() && (c.effort_weights.array() >= 0.0).all(),
              "full collocation: effort weights must be finite and non-negative");
    }
    const HorizonSpec& h = problem_.horizon;
    if (h.free) {
      require(std::isfinite(h.min) && std::isfinite(h.max) && h.min > 0.0 && h.min <= h.max,
              "full collocation: expected 0 < horizon.min <= horizon.max, got [" +
                  std::to_string(h.min) + ", " + std::to_string(h.max) + "]");
    } else {
      require(std::isfinite(h.duration) && h.duration > 0.0,
              "full collocation: expected a positive horizon, got " + std::to_string(h.duration));
    }
    require(std::isfinite(problem_.t0), "full collocation: t0 must be finite");
  }

  static State boundary_state(const BoundaryState& b) {
    using namespace state_index;
    State X;
    X[kX] = b.position[0];
    X[kVx] = b.velocity[0];
    X[kY] = b.position[1];
    X[kVy] = b.velocity[1];
    X[kZ] = b.position[2];
    X[kVz] = b.velocity[2];
    X[kTheta] = b.pitch;
    X[kThetaDot] = b.pitch_rate;
    X[kPhi] = b.roll;
    X[kPhiDot] = b.roll_rate;
    return X;
  }

  // The end states are fixed, so the rows (FC4), (FC6), (FC7) that would only involve them are
  // checked here instead of being posed.
  void check_boundary_states() {
    start_state_ = boundary_state(problem_.start);
    goal_state_ = boundary_state(problem_.goal);
    const BoundsSpec& b = problem_.bounds;
    auto check = [&](const State& X, const char* which) {
      using namespace state_index;
      require(X.allFinite(),
              std::string("full collocation: the ") + which + " state is not finite");
      for (int a = 0; a < 3; ++a) {
        const double p = X[2 * a];
        require(p >= b.position_min[a] && p <= b.position_max[a],
                std::string("full collocation: the ") + which + " position is outside the box");
      }
      auto inside = [](double value, const Interval& i) {
        return value >= i.min && value <= i.max;
      };
      require(inside(X[kTheta], b.pitch) && inside(X[kPhi], b.roll) &&
                  inside(X[kThetaDot], b.pitch_rate) && inside(X[kPhiDot], b.roll_rate),
              std::string("full collocation: the ") + which +
                  " attitude or body rate is outside its bounds");
      const double speed2 = X[kVx] * X[kVx] + X[kVy] * X[kVy] + X[kVz] * X[kVz];
      require(!has_speed_bound() || speed2 <= b.max_speed * b.max_speed,
              std::string("full collocation: the ") + which + " speed exceeds max_speed");
      for (std::size_t o = 0; o < surfaces_.size(); ++o) {
        require(level_set<PowerMethod::kStdPow>(surfaces_[o], X[kX], X[kY], X[kZ]) >= 0.0,
                std::string("full collocation: the ") + which + " position is inside obstacle " +
                    std::to_string(o + 1) + " (with its safety margin)");
      }
    };
    check(start_state_, "start");
    check(goal_state_, "goal");
  }
  bool has_speed_bound() const { return std::isfinite(problem_.bounds.max_speed); }

  void build_structure() {
    using namespace state_index;
    detail::SlotTable J, H;
    const int T_index = horizon_variable();
    defect_slots_.assign(static_cast<std::size_t>(num_defect_rows()), DefectSlots{});
    // Columns of df_i/dz_k in the order used by jacobian(): accelerations over y_k, the others
    // over their single variable.
    for (int k = 0; k < n_; ++k) {
      for (int i = 0; i < kStates; ++i) {
        const int row = kStates * k + i;
        DefectSlots& s = defect_slots_[static_cast<std::size_t>(row)];
        s.linear.resize(static_cast<std::size_t>(n_));
        for (int j = 0; j < n_; ++j)
          s.linear[static_cast<std::size_t>(j)] = J.slot(row, state_variable(j, i));
        switch (i) {
          case kX:
            s.nonlinear[0] = J.slot(row, state_variable(k, kVx));
            break;
          case kY:
            s.nonlinear[0] = J.slot(row, state_variable(k, kVy));
            break;
          case kZ:
            s.nonlinear[0] = J.slot(row, state_variable(k, kVz));
            break;
          case kTheta:
            s.nonlinear[0] = J.slot(row, state_variable(k, kThetaDot));
            break;
          case kPhi:
            s.nonlinear[0] = J.slot(row, state_variable(k, kPhiDot));
            break;
          case kThetaDot:
            s.nonlinear[0] = J.slot(row, input_variable(k, 1));
            break;
          case kPhiDot:
            s.nonlinear[0] = J.slot(row, input_variable(k, 2));
            break;
          default:  // kVx, kVy, kVz: (theta, phi, u1); x'' and y'' do not all depend on theta,
                    // but a structural zero costs nothing and keeps the code uniform.
            for (int v = 0; v < 3; ++v) {
              s.nonlinear[static_cast<std::size_t>(v)] = J.slot(row, attitude_variable(k, v));
            }
        }
        if (free_horizon_) s.horizon = J.slot(row, T_index);
      }
    }
    int row = num_defect_rows();
    lift_slots_.assign(static_cast<std::size_t>(n_), {});
    for (int k = 0; k < n_; ++k, ++row) {
      for (int v = 0; v < 3; ++v) {
        lift_slots_[static_cast<std::size_t>(k)][static_cast<std::size_t>(v)] =
            J.slot(row, attitude_variable(k, v));
      }
    }
    speed_slots_.assign(static_cast<std::size_t>(n_), {});
    if (has_speed_) {
      for (int k = 1; k < n_ - 1; ++k, ++row) {
        auto& s = speed_slots_[static_cast<std::size_t>(k)];
        s[0] = J.slot(row, state_variable(k, kVx));
        s[1] = J.slot(row, state_variable(k, kVy));
        s[2] = J.slot(row, state_variable(k, kVz));
      }
    }
    obstacle_slots_.assign(surfaces_.size(),
                           std::vector<std::array<int, 3>>(static_cast<std::size_t>(n_)));
    for (std::size_t o = 0; o < surfaces_.size(); ++o) {
      for (int k = 1; k < n_ - 1; ++k, ++row) {
        auto& s = obstacle_slots_[o][static_cast<std::size_t>(k)];
        s[0] = J.slot(row, state_variable(k, kX));
        s[1] = J.slot(row, state_variable(k, kY));
        s[2] = J.slot(row, state_variable(k, kZ));
      }
    }
    site_jacobian_slots_.assign(sites_.size(), {});
    for (std::size_t i = 0; i < sites_.size(); ++i, ++row) {
      std::vector<int>& slots = site_jacobian_slots_[i];
      for (int k = 0; k < n_; ++k) {
        for (int a = 0; a < 3; ++a) slots.push_back(J.slot(row, position_variable(k, a)));
      }
    }
    jacobian_ = J.release();

    // Hessian (lower triangle). Dual2 lower-triangle order: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2).
    const std::array<std::pair<int, int>, 6> tri{{{0, 0}, {1, 0}, {1, 1}, {2, 0}, {2, 1}, {2, 2}}};
    attitude_slots_.assign(static_cast<std::size_t>(n_), {});
    position_slots_.assign(static_cast<std::size_t>(n_), {});
    speed_hessian_slots_.assign(static_cast<std::size_t>(n_), {});
    torque_slots_.assign(static_cast<std::size_t>(n_), {});
    horizon_slots_.assign(static_cast<std::size_t>(n_), {});
    const std::array<int, 3> position_components{kX, kY, kZ};
    for (int k = 0; k < n_; ++k) {
      for (std::size_t e = 0; e < 6; ++e) {
        attitude_slots_[static_cast<std::size_t>(k)][e] = H.symmetric_slot(
            attitude_variable(k, tri[e].first), attitude_variable(k, tri[e].second));
      }
      if (k > 0 && k < n_ - 1 && !surfaces_.empty()) {
        for (std::size_t e = 0; e < 6; ++e) {
          position_slots_[static_cast<std::size_t>(k)][e] = H.symmetric_slot(
              state_variable(k, position_components[static_cast<std::size_t>(tri[e].first)]),
              state_variable(k, position_components[static_cast<std::size_t>(tri[e].second)]));
        }
      }
      if (k > 0 && k < n_ - 1 && has_speed_) {
        auto& s = speed_hessian_slots_[static_cast<std::size_t>(k)];
        s[0] = H.symmetric_slot(state_variable(k, kVx), state_variable(k, kVx));
        s[1] = H.symmetric_slot(state_variable(k, kVy), state_variable(k, kVy));
        s[2] = H.symmetric_slot(state_variable(k, kVz), state_variable(k, kVz));
      }
      if (problem_.cost.kind == CostKind::kMinEffort) {
        torque_slots_[static_cast<std::size_t>(k)][0] =
            H.symmetric_slot(input_variable(k, 1), input_variable(k, 1));
        torque_slots_[static_cast<std::size_t>(k)][1] =
            H.symmetric_slot(input_variable(k, 2), input_variable(k, 2));
      }
      if (free_horizon_) {
        auto& ts = horizon_slots_[static_cast<std::size_t>(k)];
        ts.fill(-1);
        for (int c : {kVx, kVy, kVz, kTheta, kThetaDot, kPhi, kPhiDot}) {
          ts[static_cast<std::size_t>(c)] = H.symmetric_slot(T_index, state_variable(k, c));
        }
        for (int i = 0; i < kInputs; ++i) {
          ts[static_cast<std::size_t>(kStates + i)] =
              H.symmetric_slot(T_index, input_variable(k, i));
        }
      }
    }
    if (derivative_cost_) {
      if (problem_.cost.derivative_order > 2) {
        cross_slots_.assign(static_cast<std::size_t>(n_ * n_ * 9), -1);
        for (int i = 1; i < n_; ++i) {
          for (int j = 0; j < i; ++j) {
            for (int a = 0; a < 3; ++a) {
              for (int b = 0; b < 3; ++b) {
                cross_slots_[static_cast<std::size_t>(cross_index(i, j, a, b))] =
                    H.symmetric_slot(attitude_variable(i, a), attitude_variable(j, b));
              }
            }
          }
        }
      }
      if (free_horizon_) horizon_horizon_slot_ = H.symmetric_slot(T_index, T_index);
    }
    bool obstacle_sites = false;
    for (const FullCollocationSite& site : sites_) obstacle_sites |= site.obstacle >= 0;
    position_pair_slots_.clear();
    if (obstacle_sites) {
      // p = 3 k + a indexes the positions; positions of later nodes have larger global indices,
      // and within a node x < y < z, so p >= q gives the lower triangle.
      position_pair_slots_.assign(static_cast<std::size_t>(9 * n_ * n_), -1);
      for (int p = 0; p < 3 * n_; ++p) {
        for (int q = 0; q <= p; ++q) {
          position_pair_slots_[static_cast<std::size_t>(p * 3 * n_ + q)] =
              H.symmetric_slot(position_variable(p / 3, p % 3), position_variable(q / 3, q % 3));
        }
      }
    }
    hessian_ = H.release();
  }
  int cross_index(int i, int j, int a, int b) const { return ((i * n_ + j) * 3 + a) * 3 + b; }

  void allocate_workspace() {
    acc_.assign(static_cast<std::size_t>(n_), {});
    for (auto& q : qa_) q.assign(static_cast<std::size_t>(n_), 0.0);
    x0_ = Eigen::VectorXd::Zero(num_variables());
  }

  // Recomputes the node accelerations (Dual2 over y_k) and Q a when x is new.
  bool update(const double* x, bool new_x) {
    const int nv = num_variables();
    if (!new_x && cache_valid_) return true;
    cache_valid_ = false;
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
    cache_valid_ = true;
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
      const auto& att = attitude_slots_[static_cast<std::size_t>(k)];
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
              values[cross_slots_[static_cast<std::size_t>(cross_index(i, j, p, r))]] += q * h;
            }
          }
        }
      }
    }
    if (free_horizon_) {
      // J = c(T) S:  d2J/dT2 = e (e + 1) c S / T^2,  d2J/dT dy_k = -(e / T) dJ/dy_k.
      const double e = cost_exponent_;
      values[horizon_horizon_slot_] += e * (e + 1.0) * c / (T * T) * quadratic_sum();
      for (int k = 0; k < n_; ++k) {
        const auto& ts = horizon_slots_[static_cast<std::size_t>(k)];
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

  static int position_variable(int k, int a) {
    return state_variable(k,
                          a == 0 ? state_index::kX : (a == 1 ? state_index::kY : state_index::kZ));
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
                               D2::variable(P[0], 0), D2::variable(P[1], 1), D2::variable(P[2], 2));
  }

  autodiff::Dual2<3> obstacle_dual(const double* x, std::size_t o, int k) const {
    using D2 = autodiff::Dual2<3>;
    using namespace state_index;
    return level_set<PowerMethod::kStdPow>(surfaces_[o], D2::variable(x[state_variable(k, kX)], 0),
                               D2::variable(x[state_variable(k, kY)], 1),
                               D2::variable(x[state_variable(k, kZ)], 2));
  }

  PlanningProblem problem_;
  int n_;
  bool free_horizon_;
  std::vector<ConstraintSurface> surfaces_;
  std::vector<FullCollocationSite> sites_;
  std::vector<std::vector<double>> site_basis_;  // l_k(tau_s) per site
  bool has_speed_ = false;
  bool derivative_cost_ = false;
  int cost_exponent_ = 1;
  Eigen::VectorXd tau_, weights_;
  Eigen::MatrixXd D_, Q_;
  State start_state_, goal_state_;

  nlp::Sparsity jacobian_, hessian_;
  std::vector<DefectSlots> defect_slots_;
  std::vector<std::array<int, 3>> lift_slots_, speed_slots_, speed_hessian_slots_;
  std::vector<std::vector<std::array<int, 3>>> obstacle_slots_;
  std::vector<std::array<int, 6>> attitude_slots_, position_slots_;
  std::vector<std::array<int, 2>> torque_slots_;
  std::vector<std::array<int, kNodeSize>> horizon_slots_;
  std::vector<int> cross_slots_;
  std::vector<std::vector<int>> site_jacobian_slots_;  // 3 n per site: (node, axis)
  std::vector<int> position_pair_slots_;               // (3n)^2, lower triangle used
  int horizon_horizon_slot_ = -1;

  Eigen::VectorXd x0_;
  std::vector<std::array<autodiff::Dual2<3>, 3>> acc_;
  std::array<std::vector<double>, 3> qa_;
  bool cache_valid_ = false;
};

}  // namespace flatquad

// FullCollocationModel: the immutable part of the full-state collocation NLP
// (full_collocation_nlp.hpp, docs/full-collocation.md): the problem, the CGL nodes and their
// differentiation and quadrature matrices, the layout of variables and rows, the fixed end
// states, the bounds, and the maps between node values and trajectories.
//
// Variables, at n ascending Chebyshev-Gauss-Lobatto points tau_k (eq. (35)) of [t0, t0 + T]:
//   z_k = (X_k, U_k) in R^13, X = (x, x', y, y', z, z', theta, theta', phi, phi'), U = (u1, u2,
//   u3), and the horizon T when it is free; variable j = 13 k + component, T last          (FC1)
// Rows, in this order: the defects (FC2), 10 per node; the lift rows (FC5) at `lift_nodes()`;
// the speed rows (FC6) at the interior nodes; the obstacle rows (FC7) at `obstacle_rows()`; the
// refinement sites (FC10). Lift and obstacle rows sit at every (interior) node unless screening
// keeps fewer (FullCollocationNodeRows).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "flatquad/core/error.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/flatness/flatness_map.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/nlp/problem.hpp"
#include "flatquad/planning/full_collocation/detail/checks.hpp"
#include "flatquad/planning/full_collocation/full_collocation_trajectory.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/spline/chebyshev.hpp"

namespace flatquad {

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

/// Which nodes carry the lift rows (FC5) and the obstacle rows (FC7): all of them (lift: every
/// node; obstacles: every interior node) unless screening (PlannerOptions) keeps fewer.
struct FullCollocationNodeRows {
  bool all = true;
  std::vector<int> lift;                   ///< when !all: node indices
  std::vector<std::vector<int>> obstacle;  ///< when !all: per obstacle, interior node indices
};

class FullCollocationModel {
 public:
  static constexpr int kStates = 10;
  static constexpr int kInputs = 3;
  static constexpr int kNodeSize = kStates + kInputs;
  static constexpr int kMaxNodes = 400;

  /// The model of `problem` on `num_nodes` CGL points (0: problem.collocation.points), with
  /// refinement `sites` between the nodes (sorted, duplicates dropped). Throws Error when the
  /// problem cannot be posed (detail::check_full_collocation_problem()).
  explicit FullCollocationModel(const PlanningProblem& problem, int num_nodes = 0,
                                std::vector<FullCollocationSite> sites = {},
                                const FullCollocationNodeRows& rows = {})
      : problem_(problem),
        n_(num_nodes > 0 ? num_nodes : problem.collocation.points),
        free_horizon_(problem.horizon.free),
        sites_(std::move(sites)) {
    detail::check_full_collocation_problem(problem_, n_, kMaxNodes);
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
    set_node_rows(rows);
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
    start_state_ = detail::fixed_end_state(problem_.start);
    goal_state_ = detail::fixed_end_state(problem_.goal);
    detail::check_end_state(problem_, surfaces_, start_state_, "start");
    detail::check_end_state(problem_, surfaces_, goal_state_, "goal");
  }

  // ---- layout -------------------------------------------------------------------------------
  int num_nodes() const { return n_; }
  bool free_horizon() const { return free_horizon_; }
  static int state_variable(int node, int component) { return kNodeSize * node + component; }
  static int input_variable(int node, int component) {
    return kNodeSize * node + kStates + component;
  }
  /// y_k = (theta_k, phi_k, u1_k): the variables the accelerations depend on, in increasing
  /// global index order (so local lower triangles are global lower triangles).
  static int attitude_variable(int k, int v) {
    return v == 0 ? state_variable(k, state_index::kTheta)
                  : (v == 1 ? state_variable(k, state_index::kPhi) : input_variable(k, 0));
  }
  static int position_variable(int k, int a) {
    return state_variable(k,
                          a == 0 ? state_index::kX : (a == 1 ? state_index::kY : state_index::kZ));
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

  int variable_count() const { return kNodeSize * n_ + (free_horizon_ ? 1 : 0); }
  int num_defect_rows() const { return kStates * n_; }
  int num_lift_rows() const { return static_cast<int>(lift_nodes_.size()); }
  int num_speed_rows() const { return has_speed_ ? n_ - 2 : 0; }
  int num_obstacle_rows() const { return static_cast<int>(obstacle_rows_.size()); }
  int num_site_rows() const { return static_cast<int>(sites_.size()); }
  int row_count() const {
    return num_defect_rows() + num_lift_rows() + num_speed_rows() + num_obstacle_rows() +
           num_site_rows();
  }
  const std::vector<FullCollocationSite>& sites() const { return sites_; }
  int num_obstacles() const { return static_cast<int>(surfaces_.size()); }
  bool has_speed_bound() const { return has_speed_; }
  /// The nodes of the lift rows, in row order.
  const std::vector<int>& lift_nodes() const { return lift_nodes_; }
  /// (obstacle, node) of the obstacle rows, in row order (by obstacle, then node).
  const std::vector<std::pair<int, int>>& obstacle_rows() const { return obstacle_rows_; }

  double initial_horizon() const {
    const HorizonSpec& h = problem_.horizon;
    return h.free ? std::min(h.max, std::max(h.min, h.duration)) : h.duration;
  }

  // ---- node values and trajectories ---------------------------------------------------------
  /// A point realizing the flat-output jet `jet(t)` on horizon T: states and inputs at the nodes
  /// through the exact flatness map (F1)-(F8), end states as fixed by the boundary conditions.
  /// Nodes where the map is undefined (g + z'' <= 0) get a hover state at the jet's position.
  Eigen::VectorXd point_from_jet(const std::function<FlatJet(double)>& jet, double T) const {
    const FlatnessMap map(problem_.vehicle);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(variable_count());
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

  /// The straight line from start to goal position, followed with the rest-to-rest profile
  /// s(r) = 35 r^4 - 84 r^5 + 70 r^6 - 20 r^7, r = (t - t0)/T, whose velocity, acceleration and
  /// jerk vanish at both ends (so attitudes and body rates start and end at 0, as the fixed end
  /// states of a hover-to-hover problem require), mapped by flatness. The planner starts from
  /// its own guesses (the flat planner's, mapped by point_from_jet()) instead.
  Eigen::VectorXd straight_line_point() const {
    const double T = initial_horizon();
    const Eigen::Vector3d p0 = problem_.start.position, pf = problem_.goal.position;
    const double t0 = problem_.t0;
    return point_from_jet(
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

  /// The trajectory represented by x (interpolants of the node values, eq. (FC9)).
  FullCollocationTrajectory trajectory(const Eigen::VectorXd& x) const {
    require(x.size() == variable_count(), "FullCollocationNlp::trajectory: wrong size");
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

  // ---- bounds and names ---------------------------------------------------------------------
  /// Variable bounds (FC3)-(FC4) and row bounds, in the order of the rows.
  void write_bounds(double* xl, double* xu, double* gl, double* gu) const {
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
    for (int k = 0; k < num_lift_rows(); ++k, ++row) {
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

  std::string name_of_variable(int j) const {
    if (free_horizon_ && j == horizon_variable()) return "horizon T";
    const int k = j / kNodeSize, c = j % kNodeSize;
    return component_name(c) + " at node " + std::to_string(k);
  }

  std::string name_of_row(int i) const {
    if (i < num_defect_rows()) {
      return "defect of d/dt " + component_name(i % kStates) + " at node " +
             std::to_string(i / kStates);
    }
    i -= num_defect_rows();
    if (i < num_lift_rows()) {
      return "lift g + z'' >= a_min at node " +
             std::to_string(lift_nodes_[static_cast<std::size_t>(i)]);
    }
    i -= num_lift_rows();
    if (i < num_speed_rows()) return "speed at node " + std::to_string(i + 1);
    i -= num_speed_rows();
    if (i >= num_obstacle_rows()) {
      const FullCollocationSite& site = sites_[static_cast<std::size_t>(i - num_obstacle_rows())];
      const std::string where = " at tau = " + std::to_string(site.tau) + " (between nodes)";
      if (site.axis >= 0 && site.obstacle < 0) {
        return std::string("position ") + "xyz"[site.axis] + where;
      }
      return obstacle_name(site.obstacle) + where;
    }
    const auto [o, k] = obstacle_rows_[static_cast<std::size_t>(i)];
    return obstacle_name(o) + " at node " + std::to_string(k);
  }

 protected:
  static std::string component_name(int c) {
    static const char* names[kNodeSize] = {"x",      "x'",  "y",    "y'", "z",  "z'", "theta",
                                           "theta'", "phi", "phi'", "u1", "u2", "u3"};
    return names[c];
  }
  std::string obstacle_name(int o) const {
    const Superellipsoid& ob = problem_.obstacles[static_cast<std::size_t>(o)];
    return ob.name.empty() ? "obstacle " + std::to_string(o + 1) : ob.name;
  }

  void set_node_rows(const FullCollocationNodeRows& rows) {
    if (rows.all) {
      for (int k = 0; k < n_; ++k) lift_nodes_.push_back(k);
      for (std::size_t o = 0; o < surfaces_.size(); ++o) {
        for (int k = 1; k < n_ - 1; ++k) obstacle_rows_.push_back({static_cast<int>(o), k});
      }
      return;
    }
    require(rows.obstacle.size() == surfaces_.size(),
            "full collocation node rows: expected one node list per obstacle");
    lift_nodes_ = rows.lift;
    std::sort(lift_nodes_.begin(), lift_nodes_.end());
    lift_nodes_.erase(std::unique(lift_nodes_.begin(), lift_nodes_.end()), lift_nodes_.end());
    for (int k : lift_nodes_) {
      require(k >= 0 && k < n_, "full collocation node rows: a lift node out of range");
    }
    for (std::size_t o = 0; o < surfaces_.size(); ++o) {
      std::vector<int> nodes = rows.obstacle[o];
      std::sort(nodes.begin(), nodes.end());
      nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
      for (int k : nodes) {
        require(k >= 1 && k < n_ - 1,
                "full collocation node rows: an obstacle row at an end node or out of range");
        obstacle_rows_.push_back({static_cast<int>(o), k});
      }
    }
  }

  PlanningProblem problem_;
  int n_;
  bool free_horizon_;
  std::vector<ConstraintSurface> surfaces_;
  std::vector<FullCollocationSite> sites_;
  std::vector<std::vector<double>> site_basis_;  // l_k(tau_s) per site
  std::vector<int> lift_nodes_;
  std::vector<std::pair<int, int>> obstacle_rows_;
  bool has_speed_ = false;
  bool derivative_cost_ = false;
  int cost_exponent_ = 1;
  Eigen::VectorXd tau_, weights_;
  Eigen::MatrixXd D_, Q_;
  State start_state_, goal_state_;
};

}  // namespace flatquad

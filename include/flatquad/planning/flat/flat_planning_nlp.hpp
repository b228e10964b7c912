// FlatPlanningNlp: the flat planning problem of paper Sec. 3-4 as an nlp::Problem
// (docs/planner.md eqs. (P1)-(P8)).
//
// Control points: alpha = [alpha_x (Nc), alpha_y (Nc), alpha_z (Nc)] of the three flat outputs
// (33). The splines live on tau in [-1, 1]; physical derivatives are c^k d^k/dtau^k with
// c = 2 / T (34), so a free horizon T is one more variable of every per-instant function.
//
// NLP variables x = [y, T]: y are the free control points; T is present when the horizon is free.
// With a fixed horizon the boundary conditions (B1)-(B6) are, by default, eliminated
// (detail/control_point_map.hpp: alpha = G y + g0, no equality rows, (P2)); otherwise y = alpha
// and (B1)-(B6) are equality rows (constant Jacobian when T is fixed).
//
// Every constraint row and effort term is a point function of a few jet entries at one instant
// (detail/terms.hpp), differentiated exactly on autodiff numbers and mapped to x through the
// spline's local support (detail/jet_supports.hpp). The minimum-derivative cost is the exact
// quadratic form (P4) (detail/derivative_cost.hpp).
//
// Callbacks never allocate and never throw; the jets at all instants and all term derivatives
// are cached per x (nlp/evaluation_cache.hpp). The Hessian's structure is built on first use
// (hessian_sparsity(), which Ipopt asks for before any callback); until then derivatives are
// first order only (autodiff::Dual1), so first-order solvers (NLopt) pay for neither.
// Not thread-safe: one instance per thread.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "flatquad/core/error.hpp"
#include "flatquad/nlp/evaluation_cache.hpp"
#include "flatquad/nlp/problem.hpp"
#include "flatquad/nlp/slot_table.hpp"
#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/planning/detail/gauss_legendre.hpp"
#include "flatquad/planning/detail/point_functions.hpp"
#include "flatquad/planning/flat/detail/control_point_map.hpp"
#include "flatquad/planning/flat/detail/derivative_cost.hpp"
#include "flatquad/planning/flat/detail/jet_supports.hpp"
#include "flatquad/planning/flat/detail/terms.hpp"
#include "flatquad/planning/flat/flat_nlp_options.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/spline/knot_vector.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"

namespace flatquad {

class FlatPlanningNlp final : public nlp::Problem {
 public:
  /// Builds the NLP of `problem` with inequality rows at `sites` (families of
  /// constraint_families(problem)). Throws Error on an inconsistent problem.
  FlatPlanningNlp(const PlanningProblem& problem, std::vector<ConstraintSite> sites,
                  const FlatNlpOptions& options = {})
      : problem_(problem),
        options_(options),
        families_(constraint_families(problem)),
        knots_(KnotVector::clamped_uniform(problem.spline.intervals, problem.spline.order,
                                           problem.spline.smoothness)),
        sites_(std::move(sites)) {
    problem_.vehicle.validate();
    nc_ = knots_.num_control_points();
    free_horizon_ = problem.horizon.free;
    fixed_duration_ = problem.horizon.duration;
    validate();
    if (options_.obstacle_form == ObstacleForm::kLogarithmic) {
      for (ConstraintFamily& f : families_) {
        if (f.kind == ConstraintFamilyKind::kObstacle) f.function.logarithmic = true;
      }
    }
    map_ = detail::control_point_map(
        problem_, knots_, fixed_duration_,
        options_.eliminate_boundary_conditions && !free_horizon_ && nc_ >= 8);
    n_free_ = map_.num_free;
    n_ = n_free_ + (free_horizon_ ? 1 : 0);
    supports_ = detail::JetSupports(knots_, n_);
    hessian_ = nlp::SlotTable(n_, n_, true);
    build_rows();
    build_objective();
    build_sparsity();
    x0_ = Eigen::VectorXd::Zero(n_);
    if (free_horizon_) x0_[n_ - 1] = fixed_duration_;
    cache_ = nlp::EvaluationCache(n_);
  }

  // ---- layout -------------------------------------------------------------------------------
  const PlanningProblem& problem() const { return problem_; }
  const KnotVector& knots() const { return knots_; }
  const std::vector<ConstraintFamily>& families() const { return families_; }
  /// The inequality sites, sorted and without duplicates (row order after the boundary rows).
  const std::vector<ConstraintSite>& sites() const { return sites_; }
  int num_control_points() const { return nc_; }
  bool free_horizon() const { return free_horizon_; }
  /// True when (B1)-(B6) are eliminated (no equality rows).
  bool boundary_conditions_eliminated() const { return map_.eliminated; }
  int num_free_control_points() const { return n_free_; }
  int num_boundary_rows() const { return num_boundary_rows_; }
  /// Row index of inequality site k (sites()[k]).
  int row_of_site(int k) const { return num_boundary_rows_ + k; }

  double horizon(const Eigen::VectorXd& x) const {
    return free_horizon_ ? x[n_ - 1] : fixed_duration_;
  }

  /// x for the control points alpha (3 axes) and horizon `duration` (used when free). With
  /// eliminated boundary conditions only the free control points are taken from alpha.
  Eigen::VectorXd pack(const std::array<Eigen::VectorXd, 3>& alpha, double duration) const {
    Eigen::VectorXd x(n_);
    for (int a = 0; a < 3; ++a) {
      require(alpha[static_cast<std::size_t>(a)].size() == nc_,
              "pack: expected " + std::to_string(nc_) + " control points per axis, got " +
                  std::to_string(alpha[static_cast<std::size_t>(a)].size()));
    }
    for (int p = 0; p < 3 * nc_; ++p) {
      const int v = map_.free_index[static_cast<std::size_t>(p)];
      if (v >= 0) x[v] = alpha[static_cast<std::size_t>(p / nc_)][p % nc_];
    }
    if (free_horizon_) x[n_ - 1] = duration;
    return x;
  }

  /// Control points of x: alpha = G y + g0.
  std::array<Eigen::VectorXd, 3> control_points(const Eigen::VectorXd& x) const {
    require(x.size() == n_, "control_points: expected x of size " + std::to_string(n_) + ", got " +
                                std::to_string(x.size()));
    std::array<Eigen::VectorXd, 3> alpha;
    for (int a = 0; a < 3; ++a) alpha[static_cast<std::size_t>(a)].resize(nc_);
    for (int p = 0; p < 3 * nc_; ++p) {
      const detail::ControlPointDependency& d = map_.dependency[static_cast<std::size_t>(p)];
      double s = d.offset;
      for (std::size_t k = 0; k < d.vars.size(); ++k) s += d.coefs[k] * x[d.vars[k]];
      alpha[static_cast<std::size_t>(p / nc_)][p % nc_] = s;
    }
    return alpha;
  }

  /// The flat trajectory of x (same knots and control points: reloads exactly).
  FlatTrajectory trajectory(const Eigen::VectorXd& x) const {
    return FlatTrajectory(knots_, control_points(x), problem_.t0, problem_.t0 + horizon(x));
  }

  void set_initial_point(const Eigen::VectorXd& x) {
    require(x.size() == n_, "initial point: expected size " + std::to_string(n_) + ", got " +
                                std::to_string(x.size()));
    x0_ = x;
  }

  // ---- nlp::Problem -------------------------------------------------------------------------
  int num_variables() const override { return n_; }
  int num_constraints() const override { return static_cast<int>(rows_.size()); }

  void bounds(double* xl, double* xu, double* gl, double* gu) const override {
    const bool box = problem_.bounds.position_mode == PositionBoundMode::kControlPoints;
    for (int p = 0; p < 3 * nc_; ++p) {
      const int v = map_.free_index[static_cast<std::size_t>(p)];
      if (v < 0) continue;
      const int a = p / nc_;
      xl[v] = box ? problem_.bounds.position_min[a] : -nlp::kInfinity;
      xu[v] = box ? problem_.bounds.position_max[a] : nlp::kInfinity;
    }
    if (free_horizon_) {
      xl[n_ - 1] = problem_.horizon.min;
      xu[n_ - 1] = problem_.horizon.max;
    }
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      gl[i] = rows_[i].lower;
      gu[i] = rows_[i].upper;
    }
  }

  void initial_point(double* x) const override {
    for (int j = 0; j < n_; ++j) x[j] = x0_[j];
  }

  const nlp::Sparsity& jacobian_sparsity() const override { return jacobian_; }
  /// Built on first use: first-order solvers (NLopt) never pay for the Hessian's structure.
  const nlp::Sparsity& hessian_sparsity() const override {
    build_hessian_structure();
    return hessian_.pattern();
  }

  bool objective(const double* x, bool new_x, double* f) override {
    if (!update(x, new_x, false)) return false;
    *f = objective_value_;
    return true;
  }

  bool gradient(const double* x, bool new_x, double* grad) override {
    if (!update(x, new_x, true)) return false;
    for (int j = 0; j < n_; ++j) grad[j] = 0.0;
    const double T = duration_of(x);
    switch (problem_.cost.kind) {
      case CostKind::kMinTime:
        grad[n_ - 1] = 1.0;
        break;
      case CostKind::kMinDerivative: {
        // J = s(T) (y^T Q y + 2 b^T y + c0)
        const double s = cost_scale(T, 0);
        for (int v = 0; v < n_free_; ++v) grad[v] = 2.0 * s * qy_[static_cast<std::size_t>(v)];
        if (free_horizon_) grad[n_ - 1] = cost_scale(T, 1) * quadratic_value_;
        break;
      }
      case CostKind::kMinEffort:
        for (const detail::Term& t : effort_) terms_.add_gradient(t, n_ - 1, grad);
        break;
    }
    for (int j = 0; j < n_; ++j) {
      if (!std::isfinite(grad[j])) return false;
    }
    return true;
  }

  bool constraints(const double* x, bool new_x, double* g) override {
    if (!update(x, new_x, false)) return false;
    for (std::size_t i = 0; i < rows_.size(); ++i) g[i] = rows_[i].value;
    return true;
  }

  bool jacobian(const double* x, bool new_x, double* values) override {
    if (!update(x, new_x, true)) return false;
    double* out = values;
    for (const detail::Term& t : rows_) out += terms_.write_jacobian_row(t, out);
    return true;
  }

  bool hessian(const double* x, bool new_x, double sigma, const double* lambda,
               double* values) override {
    build_hessian_structure();
    if (!update(x, new_x, true, true)) return false;
    const int nnz = hessian_.size();
    for (int k = 0; k < nnz; ++k) values[k] = 0.0;
    const double T = duration_of(x);
    if (sigma != 0.0) {
      if (problem_.cost.kind == CostKind::kMinDerivative) {
        const double s = cost_scale(T, 0);
        for (const detail::QuadraticEntry& q : cost_.quadratic) {
          values[q.position] += sigma * 2.0 * s * q.q;
        }
        if (free_horizon_) {
          const double s1 = cost_scale(T, 1), s2 = cost_scale(T, 2);
          for (int v = 0; v < n_free_; ++v) {
            values[horizon_cross_positions_[static_cast<std::size_t>(v)]] +=
                sigma * 2.0 * s1 * qy_[static_cast<std::size_t>(v)];
          }
          values[horizon_diagonal_position_] += sigma * s2 * quadratic_value_;
        }
      } else if (problem_.cost.kind == CostKind::kMinEffort) {
        for (std::size_t e = 0; e < effort_.size(); ++e) {
          terms_.add_hessian(effort_[e], e, sigma, values);
        }
      }
    }
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      if (lambda[i] != 0.0) terms_.add_hessian(rows_[i], effort_.size() + i, lambda[i], values);
    }
    for (int k = 0; k < nnz; ++k) {
      if (!std::isfinite(values[k])) return false;
    }
    return true;
  }

  bool equality_constraints_are_linear() const override { return !free_horizon_; }
  bool inequality_constraints_are_linear() const override {
    if (free_horizon_) return false;
    for (const detail::Term& t : rows_) {
      if (t.lower != t.upper && !t.entries.linear) return false;
    }
    return true;
  }

  std::string variable_name(int j) const override {
    if (free_horizon_ && j == n_ - 1) return "T (horizon)";
    static const char* const kAxis[3] = {"x", "y", "z"};
    const int p = map_.alpha_of_free[static_cast<std::size_t>(j)];
    return std::string("alpha_") + kAxis[p / nc_] + "[" + std::to_string(p % nc_) + "]";
  }
  std::string constraint_name(int i) const override {
    if (i < num_boundary_rows_) return boundary_names_[static_cast<std::size_t>(i)];
    const ConstraintSite& s = sites_[static_cast<std::size_t>(i - num_boundary_rows_)];
    return families_[static_cast<std::size_t>(s.family)].name +
           " at t = " + std::to_string(problem_.t0 + 0.5 * (s.tau + 1.0) * fixed_duration_) +
           " s (tau = " + std::to_string(s.tau) + ")";
  }

 private:
  // ---- construction -------------------------------------------------------------------------
  void validate() const {
    require(std::isfinite(fixed_duration_) && fixed_duration_ > 0.0,
            "horizon: expected a positive duration, got " + std::to_string(fixed_duration_));
    if (free_horizon_) {
      require(problem_.horizon.min > 0.0 && problem_.horizon.min <= problem_.horizon.max &&
                  std::isfinite(problem_.horizon.max),
              "horizon: expected 0 < min <= max < inf, got min = " +
                  std::to_string(problem_.horizon.min) +
                  ", max = " + std::to_string(problem_.horizon.max));
    }
    const CostSpec& cost = problem_.cost;
    require(cost.kind != CostKind::kMinTime || free_horizon_,
            "cost min_time: expected a free horizon {min, max, initial}, got a fixed one");
    if (cost.kind == CostKind::kMinDerivative) {
      require(cost.derivative_order >= 1 && cost.derivative_order <= 4,
              "cost derivative order: expected 1..4 (2 acceleration, 3 jerk, 4 snap), got " +
                  std::to_string(cost.derivative_order));
    }
    if (cost.kind == CostKind::kMinEffort) {
      require(cost.effort_quadrature_points >= 1 && cost.effort_quadrature_points <= 200,
              "effort quadrature points: expected 1..200, got " +
                  std::to_string(cost.effort_quadrature_points));
    }
    for (const ConstraintSite& s : sites_) {
      require(s.family >= 0 && s.family < static_cast<int>(families_.size()) &&
                  std::isfinite(s.tau) && s.tau >= -1.0 && s.tau <= 1.0,
              "constraint site: expected a family index and tau in [-1, 1]");
    }
  }

  detail::Term make_term(const PointFunction& f, double tau) {
    detail::Term t;
    t.function = f;
    t.entries = entries_of(f);
    t.instant = supports_.instant_of(tau, map_);
    bool has_derivative = false;
    for (int i = 0; i < t.entries.count; ++i) {
      if (t.entries.entries[static_cast<std::size_t>(i)].order > 0) has_derivative = true;
    }
    t.uses_horizon = free_horizon_ && has_derivative;
    return t;
  }

  void build_rows() {
    if (!map_.eliminated) {
      for (const BoundaryCondition& bc : boundary_conditions(problem_)) {
        detail::Term t = make_term(bc.function, bc.tau);
        if (t.entries.count == 0) continue;
        t.lower = t.upper = bc.value;
        rows_.push_back(t);
        boundary_names_.push_back(bc.name);
      }
    }
    num_boundary_rows_ = static_cast<int>(rows_.size());
    std::sort(sites_.begin(), sites_.end());
    sites_.erase(std::unique(sites_.begin(), sites_.end()), sites_.end());
    for (const ConstraintSite& s : sites_) {
      const ConstraintFamily& fam = families_[static_cast<std::size_t>(s.family)];
      detail::Term t = make_term(fam.function, s.tau);
      t.lower = fam.lower;
      t.upper = fam.upper;
      if (fam.kind == ConstraintFamilyKind::kObstacle &&
          problem_.obstacles[static_cast<std::size_t>(fam.index)].moving()) {
        // a moving obstacle: its centre at the row's time (geometry/obstacle_motion.hpp)
        const Superellipsoid& ob = problem_.obstacles[static_cast<std::size_t>(fam.index)];
        const double fraction = 0.5 * (s.tau + 1.0);
        if (free_horizon_) {
          t.moving_obstacle = &ob;
          t.moving_t0 = problem_.t0;
          t.time_fraction = fraction;
          t.uses_horizon = true;
        } else {
          t.function.surface.center +=
              ob.center_at(problem_.t0 + fraction * fixed_duration_) - ob.center;
        }
      }
      rows_.push_back(t);
    }
  }

  void build_objective() {
    const CostSpec& cost = problem_.cost;
    if (cost.kind == CostKind::kMinEffort) {
      const QuadratureRule rule =
          composite_gauss_legendre(knots_.breakpoints(), cost.effort_quadrature_points);
      const PointFunction f = PointFunction::effort(cost.effort_weights);
      for (std::size_t q = 0; q < rule.nodes.size(); ++q) {
        detail::Term t = make_term(f, rule.nodes[q]);
        t.weight = rule.weights[q];
        t.time_weighted = true;
        t.uses_horizon = free_horizon_;
        effort_.push_back(t);
      }
    } else if (cost.kind == CostKind::kMinDerivative) {
      cost_ = detail::derivative_cost_form(knots_, map_, cost.derivative_order);
    }
  }

  void build_sparsity() {
    for (detail::Term& t : effort_) terms_.add(t, supports_);
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      detail::Term& t = rows_[i];
      terms_.add(t, supports_);
      for (int v = 0; v < t.var_count; ++v) {
        jacobian_.rows.push_back(static_cast<int>(i));
        jacobian_.cols.push_back(terms_.var(t, v));
      }
      if (t.uses_horizon) {
        jacobian_.rows.push_back(static_cast<int>(i));
        jacobian_.cols.push_back(n_ - 1);
      }
    }
    terms_.finish();
    supports_.finish();
    qy_.assign(static_cast<std::size_t>(n_free_), 0.0);
  }

  // The Hessian's structure, on first use (hessian_sparsity(), hessian()): the cost's pairs,
  // then every effort term's and row's, in that order. Const because hessian_sparsity() is;
  // only mutable members change, once.
  void build_hessian_structure() const {
    if (hessian_built_) return;
    if (problem_.cost.kind == CostKind::kMinDerivative) {
      for (detail::QuadraticEntry& q : cost_.quadratic) q.position = hessian_.slot(q.v, q.w);
      if (free_horizon_) {
        for (int v = 0; v < n_free_; ++v)
          horizon_cross_positions_.push_back(hessian_.slot(n_ - 1, v));
        horizon_diagonal_position_ = hessian_.slot(n_ - 1, n_ - 1);
      }
    }
    terms_.reserve_hessian_terms(effort_.size() + rows_.size());
    for (const detail::Term& t : effort_) terms_.register_hessian_pairs(t, n_ - 1, hessian_);
    for (const detail::Term& t : rows_) terms_.register_hessian_pairs(t, n_ - 1, hessian_);
    hessian_.forget_lookup();
    hessian_built_ = true;
  }

  // ---- evaluation ---------------------------------------------------------------------------
  double duration_of(const double* x) const { return free_horizon_ ? x[n_ - 1] : fixed_duration_; }
  double cost_scale(double T, int m) const {
    return detail::derivative_cost_scale(problem_.cost.derivative_order, T, m);
  }

  /// Brings the cache to x: jets and values always, derivatives when asked (first order only,
  /// on Dual1, until a solver has asked for the Hessian's structure; second order on Dual2
  /// after that or when `second`).
  bool update(const double* x, bool new_x, bool derivatives, bool second = false) {
    cache_.at(x, new_x);
    if (!cache_.values([&] { return compute_values(x); })) return false;
    if (!derivatives) return true;
    second = second || hessian_built_;
    return cache_.derivatives(second ? 2 : 1,
                              [&](int order) { return compute_derivatives(x, order == 2); });
  }

  bool compute_values(const double* x) {
    for (int j = 0; j < n_; ++j) {
      if (!std::isfinite(x[j])) return false;
    }
    const double T = duration_of(x);
    if (!(T > 0.0)) return false;
    supports_.evaluate(x);
    for (detail::Term& t : rows_) {
      t.value = terms_.value(t, supports_, T, problem_.vehicle);
      if (!std::isfinite(t.value)) return false;
    }
    objective_value_ = 0.0;
    switch (problem_.cost.kind) {
      case CostKind::kMinTime:
        objective_value_ = T;
        break;
      case CostKind::kMinDerivative: {
        // qy = Q y + b, quadratic = y^T Q y + 2 b^T y + c0
        for (int v = 0; v < n_free_; ++v)
          qy_[static_cast<std::size_t>(v)] = cost_.linear[static_cast<std::size_t>(v)];
        for (const detail::QuadraticEntry& q : cost_.quadratic) {
          qy_[static_cast<std::size_t>(q.v)] += q.q * x[q.w];
          if (q.v != q.w) qy_[static_cast<std::size_t>(q.w)] += q.q * x[q.v];
        }
        double value = cost_.constant;
        for (int v = 0; v < n_free_; ++v) {
          value +=
              x[v] * (qy_[static_cast<std::size_t>(v)] + cost_.linear[static_cast<std::size_t>(v)]);
        }
        quadratic_value_ = value;
        objective_value_ = cost_scale(T, 0) * value;
        break;
      }
      case CostKind::kMinEffort:
        for (detail::Term& t : effort_) {
          t.value = terms_.value(t, supports_, T, problem_.vehicle);
          objective_value_ += t.value;
        }
        break;
    }
    return std::isfinite(objective_value_);
  }

  bool compute_derivatives(const double* x, bool second) {
    const double T = duration_of(x);
    for (const detail::Term& t : rows_) {
      if (!terms_.differentiate(t, supports_, T, second, problem_.vehicle)) return false;
    }
    for (const detail::Term& t : effort_) {
      if (!terms_.differentiate(t, supports_, T, second, problem_.vehicle)) return false;
    }
    return true;
  }

  // ---- data ---------------------------------------------------------------------------------
  PlanningProblem problem_;
  FlatNlpOptions options_;
  std::vector<ConstraintFamily> families_;
  KnotVector knots_;
  std::vector<ConstraintSite> sites_;
  int nc_ = 0, n_ = 0, n_free_ = 0;
  bool free_horizon_ = false;
  double fixed_duration_ = 1.0;

  detail::ControlPointMap map_;   ///< alpha = G y + g0
  detail::JetSupports supports_;  ///< tau-jets at every instant
  std::vector<detail::Term> rows_;
  std::vector<std::string> boundary_names_;
  int num_boundary_rows_ = 0;
  std::vector<detail::Term> effort_;
  // Mutable: the Hessian's pairs and positions are registered on first use (hessian_sparsity()).
  mutable detail::TermTable terms_;
  mutable detail::DerivativeCostForm cost_;  ///< kMinDerivative (positions assigned lazily)
  mutable std::vector<int> horizon_cross_positions_;
  mutable int horizon_diagonal_position_ = 0;

  nlp::Sparsity jacobian_;
  mutable nlp::SlotTable hessian_{0, 0, true};  ///< built by build_hessian_structure()
  mutable bool hessian_built_ = false;

  Eigen::VectorXd x0_;
  nlp::EvaluationCache cache_;
  std::vector<double> qy_;  ///< Q y + b
  double quadratic_value_ = 0.0;
  double objective_value_ = 0.0;
};

}  // namespace flatquad

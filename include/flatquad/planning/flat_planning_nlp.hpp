// FlatPlanningNlp: the flat planning problem of paper Sec. 3-4 as an nlp::Problem
// (docs/planner.md eqs. (P1)-(P8)).
//
// Control points: alpha = [alpha_x (Nc), alpha_y (Nc), alpha_z (Nc)] of the three flat outputs
// (33). The splines live on tau in [-1, 1]; physical derivatives are c^k d^k/dtau^k with
// c = 2 / T (34), so a free horizon T is one more variable of every per-instant function.
//
// NLP variables x = [y, T]: y are the free control points; T is present when the horizon is free.
// With a fixed horizon the boundary conditions (B1)-(B6) are linear in alpha and, by default,
// eliminated: the first and last few control points of each axis become affine functions of the
// free ones (alpha = G y + g0, G sparse), so no equality rows remain (P2). Otherwise y = alpha and
// (B1)-(B6) are equality rows (constant Jacobian when T is fixed).
//
// Every constraint row and effort term is a point function (point_functions.hpp) of a few jet
// entries at one instant. It is evaluated on autodiff::Dual2 numbers in the tau-jet entries
// (+ T), and value, gradient and Hessian are mapped to x through the precomputed coefficient
// rows of those entries (local support: about r nonzeros per entry) into sparsity positions fixed
// at construction. The minimum-derivative cost is the exact quadratic form (P4).
//
// Callbacks never allocate and never throw; the jets at all instants and all term derivatives
// are cached per x (new_x). The Hessian's structure is built on first use (hessian_sparsity(),
// which Ipopt asks for before any callback); until then derivatives are first order only
// (autodiff::Dual1), so first-order solvers (NLopt) pay for neither.
// Not thread-safe: one instance per thread.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "flatquad/autodiff/dual1.hpp"
#include "flatquad/autodiff/dual2.hpp"
#include "flatquad/core/error.hpp"
#include "flatquad/nlp/problem.hpp"
#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"
#include "flatquad/planning/gauss_legendre.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/planning/point_functions.hpp"
#include "flatquad/spline/bspline.hpp"
#include "flatquad/spline/knot_vector.hpp"

namespace flatquad {

/// One inequality row of the NLP: family `family` (index into constraint_families()) at tau.
struct ConstraintSite {
  int family = 0;
  double tau = 0.0;
  bool operator<(const ConstraintSite& o) const {
    return family != o.family ? family < o.family : tau < o.tau;
  }
  bool operator==(const ConstraintSite& o) const { return family == o.family && tau == o.tau; }
};

/// Every family at every tau (the paper's formulation: all constraints at all collocation
/// points), except position families imposed on the control points.
inline std::vector<ConstraintSite> all_sites(const std::vector<ConstraintFamily>& families,
                                             const std::vector<double>& taus) {
  std::vector<ConstraintSite> sites;
  sites.reserve(families.size() * taus.size());
  for (std::size_t f = 0; f < families.size(); ++f) {
    if (families[f].on_control_points) continue;
    for (double tau : taus) sites.push_back({static_cast<int>(f), tau});
  }
  return sites;
}

/// How the obstacle constraint (20) is written in the NLP (the feasible set is the same).
enum class ObstacleForm {
  kLevelSet,     ///< h = sum |(p_i - c_i)/a_i|^e_i - level >= 0, the paper's (20)
  kLogarithmic,  ///< log(sum) - log(level) >= 0 (P7): well scaled far from and near the surface
};

/// Structural options of the NLP (the same optimum either way).
struct FlatNlpOptions {
  ObstacleForm obstacle_form = ObstacleForm::kLogarithmic;
  /// Eliminate the boundary conditions (B1)-(B6) when the horizon is fixed and every axis has
  /// at least 8 control points; otherwise they are equality rows.
  bool eliminate_boundary_conditions = true;
};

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
    r_ = knots_.order();
    free_horizon_ = problem.horizon.free;
    fixed_duration_ = problem.horizon.duration;
    require(std::isfinite(fixed_duration_) && fixed_duration_ > 0.0,
            "horizon: expected a positive duration, got " + std::to_string(fixed_duration_));
    if (free_horizon_) {
      require(problem.horizon.min > 0.0 && problem.horizon.min <= problem.horizon.max &&
                  std::isfinite(problem.horizon.max),
              "horizon: expected 0 < min <= max < inf, got min = " +
                  std::to_string(problem.horizon.min) +
                  ", max = " + std::to_string(problem.horizon.max));
    }
    const CostSpec& cost = problem.cost;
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
    if (options_.obstacle_form == ObstacleForm::kLogarithmic) {
      for (ConstraintFamily& f : families_) {
        if (f.kind == ConstraintFamilyKind::kObstacle) f.function.logarithmic = true;
      }
    }
    build_parametrization();
    build_rows();
    build_objective();
    build_sparsity();
    x0_ = Eigen::VectorXd::Zero(n_);
    if (free_horizon_) x0_[n_ - 1] = fixed_duration_;
    cache_x_.assign(static_cast<std::size_t>(n_), std::numeric_limits<double>::quiet_NaN());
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
  bool boundary_conditions_eliminated() const { return eliminated_; }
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
      const int v = free_index_[static_cast<std::size_t>(p)];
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
      const Dependency& d = dependency_[static_cast<std::size_t>(p)];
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
      const int v = free_index_[static_cast<std::size_t>(p)];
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
    return hessian_;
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
        const double s = derivative_cost_scale(T, 0);
        for (int v = 0; v < n_free_; ++v) grad[v] = 2.0 * s * qy_[static_cast<std::size_t>(v)];
        if (free_horizon_) grad[n_ - 1] = derivative_cost_scale(T, 1) * quadratic_value_;
        break;
      }
      case CostKind::kMinEffort:
        for (const Term& t : effort_) add_gradient(t, grad);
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
    for (const Term& t : rows_) out += write_jacobian_row(t, out);
    return true;
  }

  bool hessian(const double* x, bool new_x, double sigma, const double* lambda,
               double* values) override {
    build_hessian_structure();
    if (!update(x, new_x, true, true)) return false;
    const int nnz = hessian_.nonzeros();
    for (int k = 0; k < nnz; ++k) values[k] = 0.0;
    const double T = duration_of(x);
    if (sigma != 0.0) {
      if (problem_.cost.kind == CostKind::kMinDerivative) {
        const double s = derivative_cost_scale(T, 0);
        for (const QuadraticEntry& q : quadratic_) values[q.position] += sigma * 2.0 * s * q.q;
        if (free_horizon_) {
          const double s1 = derivative_cost_scale(T, 1), s2 = derivative_cost_scale(T, 2);
          for (int v = 0; v < n_free_; ++v) {
            values[horizon_cross_positions_[static_cast<std::size_t>(v)]] +=
                sigma * 2.0 * s1 * qy_[static_cast<std::size_t>(v)];
          }
          values[horizon_diagonal_position_] += sigma * s2 * quadratic_value_;
        }
      } else if (problem_.cost.kind == CostKind::kMinEffort) {
        for (std::size_t e = 0; e < effort_.size(); ++e) add_hessian(effort_[e], e, sigma, values);
      }
    }
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      if (lambda[i] != 0.0) add_hessian(rows_[i], effort_.size() + i, lambda[i], values);
    }
    for (int k = 0; k < nnz; ++k) {
      if (!std::isfinite(values[k])) return false;
    }
    return true;
  }

  bool equality_constraints_are_linear() const override { return !free_horizon_; }
  bool inequality_constraints_are_linear() const override {
    if (free_horizon_) return false;
    for (const Term& t : rows_) {
      if (t.lower != t.upper && !t.entries.linear) return false;
    }
    return true;
  }

  std::string variable_name(int j) const override {
    if (free_horizon_ && j == n_ - 1) return "T (horizon)";
    static const char* const kAxis[3] = {"x", "y", "z"};
    const int p = alpha_of_free_[static_cast<std::size_t>(j)];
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
  static constexpr int kOrders = 5;  // jet orders 0..4

  /// alpha_p = offset + sum_k coefs[k] * y[vars[k]].
  struct Dependency {
    std::vector<int> vars;
    std::vector<double> coefs;
    double offset = 0.0;
  };

  /// The tau-jets of one axis at one instant: s_k = offset[k] + sum_v coef[k][v] y[var v].
  struct AxisSupport {
    int var_begin = 0, var_count = 0;  ///< into support_vars_
    int coef_begin = 0;                ///< into support_coefs_, kOrders * var_count, by order
    std::array<double, kOrders> offset{};
  };

  /// A point function at an instant: a constraint row or an effort quadrature term.
  struct Term {
    PointFunction function;
    EntryList entries;
    int instant = 0;
    double lower = 0.0, upper = 0.0;     ///< rows
    double weight = 1.0;                 ///< effort terms: Gauss-Legendre weight
    bool time_weighted = false;          ///< multiply by T / 2 (an integral over t)
    bool uses_horizon = false;           ///< T is one of the Dual2 variables
    int var_begin = 0, var_count = 0;    ///< local variables (sorted y indices), into term_vars_
    int coef_begin = 0;                  ///< C (var_count x entries), into term_coefs_
    int deriv_begin = 0;                 ///< into derivs_: gradient (nv) then Hessian
    int nv = 0;                          ///< Dual2 variables: entries (+ 1 for T)
    double value = 0.0;                  ///< cached value
  };

  struct QuadraticEntry {
    int v = 0, w = 0;  ///< v >= w, indices into y
    double q = 0.0;
    int position = 0;  ///< Hessian value index
  };

  // ---- construction -------------------------------------------------------------------------

  // alpha = G y + g0: identity, or with (B1)-(B6) solved for one pivot control point each.
  void build_parametrization() {
    const int na = 3 * nc_;
    dependency_.assign(static_cast<std::size_t>(na), Dependency{});
    free_index_.assign(static_cast<std::size_t>(na), -1);
    const std::vector<BoundaryCondition> bcs = boundary_conditions(problem_);
    std::vector<int> pivots;
    eliminated_ = false;
    if (options_.eliminate_boundary_conditions && !free_horizon_ && nc_ >= 8) {
      // pivot of each row: the control point of its leading entry's axis and order, counted
      // from the end it constrains (the clamped basis makes that coefficient nonzero)
      bool ok = true;
      std::vector<bool> taken(static_cast<std::size_t>(na), false);
      for (const BoundaryCondition& bc : bcs) {
        if (bc.function.linear_terms == 0 || bc.function.linear_coefficients[0] == 0.0) {
          ok = false;
          break;
        }
        const JetEntry& e = bc.function.linear_entries[0];
        const int j = bc.tau < 0.0 ? e.order : nc_ - 1 - e.order;
        const int p = e.axis * nc_ + j;
        if (taken[static_cast<std::size_t>(p)]) {
          ok = false;
          break;
        }
        taken[static_cast<std::size_t>(p)] = true;
        pivots.push_back(p);
      }
      if (ok) {
        const int m = static_cast<int>(bcs.size());
        Eigen::MatrixXd C = Eigen::MatrixXd::Zero(m, na);
        Eigen::VectorXd d(m);
        const double c = 2.0 / fixed_duration_;
        std::array<double, kOrders * kMaxSplineOrder> b{};
        for (int i = 0; i < m; ++i) {
          const BoundaryCondition& bc = bcs[static_cast<std::size_t>(i)];
          const int first = basis_derivatives(knots_, bc.tau, kOrders - 1, b.data());
          for (int k = 0; k < bc.function.linear_terms; ++k) {
            const JetEntry& e = bc.function.linear_entries[static_cast<std::size_t>(k)];
            const double coef =
                bc.function.linear_coefficients[static_cast<std::size_t>(k)] * std::pow(c, e.order);
            for (int j = 0; j < r_; ++j) {
              C(i, e.axis * nc_ + first + j) +=
                  coef * b[static_cast<std::size_t>(e.order * r_ + j)];
            }
          }
          d[i] = bc.value;
        }
        Eigen::MatrixXd CP(m, m);
        for (int i = 0; i < m; ++i) CP.col(i) = C.col(pivots[static_cast<std::size_t>(i)]);
        Eigen::FullPivLU<Eigen::MatrixXd> lu(CP);
        if (lu.rank() == m) {
          eliminated_ = true;
          n_free_ = 0;
          for (int p = 0; p < na; ++p) {
            if (!taken[static_cast<std::size_t>(p)]) {
              free_index_[static_cast<std::size_t>(p)] = n_free_++;
              alpha_of_free_.push_back(p);
            }
          }
          // alpha_P = CP^-1 (d - C_F y)
          Eigen::MatrixXd CF(m, n_free_);
          for (int p = 0; p < na; ++p) {
            const int v = free_index_[static_cast<std::size_t>(p)];
            if (v >= 0) CF.col(v) = C.col(p);
          }
          const Eigen::MatrixXd GP = -lu.solve(CF);
          const Eigen::VectorXd g0 = lu.solve(d);
          const double scale = std::max(1.0, GP.cwiseAbs().maxCoeff());
          for (int i = 0; i < m; ++i) {
            Dependency& dep =
                dependency_[static_cast<std::size_t>(pivots[static_cast<std::size_t>(i)])];
            dep.offset = g0[i];
            for (int v = 0; v < n_free_; ++v) {
              if (std::abs(GP(i, v)) > 1e-14 * scale) {
                dep.vars.push_back(v);
                dep.coefs.push_back(GP(i, v));
              }
            }
          }
        }
      }
    }
    if (!eliminated_) {
      n_free_ = na;
      alpha_of_free_.clear();
      for (int p = 0; p < na; ++p) {
        free_index_[static_cast<std::size_t>(p)] = p;
        alpha_of_free_.push_back(p);
      }
    }
    for (int p = 0; p < na; ++p) {
      const int v = free_index_[static_cast<std::size_t>(p)];
      if (v >= 0) {
        dependency_[static_cast<std::size_t>(p)] = Dependency{{v}, {1.0}, 0.0};
      }
    }
    n_ = n_free_ + (free_horizon_ ? 1 : 0);
  }

  int instant_of(double tau) {
    const auto it = instant_index_.find(tau);
    if (it != instant_index_.end()) return it->second;
    const int index = static_cast<int>(instant_index_.size());
    instant_index_.emplace(tau, index);
    std::array<double, kOrders * kMaxSplineOrder> b{};
    const int first = basis_derivatives(knots_, tau, kOrders - 1, b.data());
    // dense scratch indexed by variable (construction only): the same sums, in the same order,
    // as a map keyed by variable, without a node allocation per entry
    if (support_scratch_.size() != static_cast<std::size_t>(n_)) {
      support_scratch_.assign(static_cast<std::size_t>(n_), {});
      support_touched_.assign(static_cast<std::size_t>(n_), 0);
    }
    std::vector<int>& used = support_used_;
    for (int a = 0; a < 3; ++a) {
      // support: union of the dependencies of the r control points in the span
      used.clear();
      AxisSupport s;
      for (int j = 0; j < r_; ++j) {
        const Dependency& d = dependency_[static_cast<std::size_t>(a * nc_ + first + j)];
        for (std::size_t q = 0; q < d.vars.size(); ++q) {
          const auto v = static_cast<std::size_t>(d.vars[q]);
          if (!support_touched_[v]) {
            support_touched_[v] = 1;
            support_scratch_[v] = {};
            used.push_back(d.vars[q]);
          }
        }
        for (int k = 0; k < kOrders; ++k) {
          const double bk = b[static_cast<std::size_t>(k * r_ + j)];
          s.offset[static_cast<std::size_t>(k)] += bk * d.offset;
          for (std::size_t q = 0; q < d.vars.size(); ++q) {
            support_scratch_[static_cast<std::size_t>(d.vars[q])][static_cast<std::size_t>(k)] +=
                bk * d.coefs[q];
          }
        }
      }
      std::sort(used.begin(), used.end());
      s.var_begin = static_cast<int>(support_vars_.size());
      s.var_count = static_cast<int>(used.size());
      s.coef_begin = static_cast<int>(support_coefs_.size());
      for (int v : used) support_vars_.push_back(v);
      for (int k = 0; k < kOrders; ++k) {
        for (int v : used) {
          support_coefs_.push_back(
              support_scratch_[static_cast<std::size_t>(v)][static_cast<std::size_t>(k)]);
        }
      }
      for (int v : used) support_touched_[static_cast<std::size_t>(v)] = 0;
      supports_.push_back(s);
    }
    return index;
  }

  const AxisSupport& support(int instant, int axis) const {
    return supports_[static_cast<std::size_t>(instant * 3 + axis)];
  }

  Term make_term(const PointFunction& f, int instant) {
    Term t;
    t.function = f;
    t.entries = entries_of(f);
    t.instant = instant;
    bool has_derivative = false;
    for (int i = 0; i < t.entries.count; ++i) {
      if (t.entries.entries[static_cast<std::size_t>(i)].order > 0) has_derivative = true;
    }
    t.uses_horizon = free_horizon_ && has_derivative;
    return t;
  }

  void build_rows() {
    if (!eliminated_) {
      for (const BoundaryCondition& bc : boundary_conditions(problem_)) {
        Term t = make_term(bc.function, instant_of(bc.tau));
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
      Term t = make_term(fam.function, instant_of(s.tau));
      t.lower = fam.lower;
      t.upper = fam.upper;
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
        Term t = make_term(f, instant_of(rule.nodes[q]));
        t.weight = rule.weights[q];
        t.time_weighted = true;
        t.uses_horizon = free_horizon_;
        effort_.push_back(t);
      }
      return;
    }
    if (cost.kind != CostKind::kMinDerivative) return;
    // Q_k = int_{-1}^{1} B^(k) B^(k)T dtau (per axis): the integrand has degree 2 (r - 1 - k) on
    // each knot interval, so r - k Gauss-Legendre points per interval are exact (P4).
    const int k = cost.derivative_order;
    const QuadratureRule rule = composite_gauss_legendre(knots_.breakpoints(), std::max(1, r_ - k));
    Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(nc_, nc_);
    std::array<double, kOrders * kMaxSplineOrder> b{};
    for (std::size_t q = 0; q < rule.nodes.size(); ++q) {
      const int first = basis_derivatives(knots_, rule.nodes[q], k, b.data());
      for (int j = 0; j < r_; ++j) {
        for (int l = 0; l < r_; ++l) {
          Q(first + j, first + l) += rule.weights[q] * b[static_cast<std::size_t>(k * r_ + j)] *
                                     b[static_cast<std::size_t>(k * r_ + l)];
        }
      }
    }
    // In y: alpha = G y + g0 gives y^T (G^T Q G) y + 2 (G^T Q g0)^T y + g0^T Q g0.
    std::map<std::pair<int, int>, double> qy;
    qb_.assign(static_cast<std::size_t>(n_free_), 0.0);
    qc_ = 0.0;
    for (int a = 0; a < 3; ++a) {
      for (int j = 0; j < nc_; ++j) {
        const Dependency& dj = dependency_[static_cast<std::size_t>(a * nc_ + j)];
        for (int l = std::max(0, j - r_ + 1); l <= std::min(nc_ - 1, j + r_ - 1); ++l) {
          const double q = Q(j, l);
          if (q == 0.0) continue;
          const Dependency& dl = dependency_[static_cast<std::size_t>(a * nc_ + l)];
          qc_ += dj.offset * q * dl.offset;
          for (std::size_t u = 0; u < dj.vars.size(); ++u) {
            qb_[static_cast<std::size_t>(dj.vars[u])] += dj.coefs[u] * q * dl.offset;
            for (std::size_t w = 0; w < dl.vars.size(); ++w) {
              const int V = dj.vars[u], W = dl.vars[w];
              if (V >= W) qy[{V, W}] += dj.coefs[u] * q * dl.coefs[w];
            }
          }
        }
      }
    }
    for (const auto& [key, q] : qy) {
      if (q != 0.0) quadratic_.push_back(QuadraticEntry{key.first, key.second, q, 0});
    }
  }

  int hessian_position(int row, int col) const {
    if (row < col) std::swap(row, col);
    // a dense lower-triangle index for the usual small n, a hash map beyond
    constexpr int kDenseIndexLimit = 2048;
    int* slot = nullptr;
    if (n_ <= kDenseIndexLimit) {
      if (hessian_dense_index_.empty()) {
        hessian_dense_index_.assign(static_cast<std::size_t>(n_) * (n_ + 1) / 2, -1);
      }
      slot = &hessian_dense_index_[static_cast<std::size_t>(row) * (row + 1) / 2 +
                                   static_cast<std::size_t>(col)];
      if (*slot >= 0) return *slot;
    } else {
      const std::int64_t key = static_cast<std::int64_t>(row) * n_ + col;
      const auto it = hessian_index_.find(key);
      if (it != hessian_index_.end()) return it->second;
    }
    const int index = hessian_.nonzeros();
    hessian_.rows.push_back(row);
    hessian_.cols.push_back(col);
    if (slot != nullptr) {
      *slot = index;
    } else {
      hessian_index_.emplace(static_cast<std::int64_t>(row) * n_ + col, index);
    }
    return index;
  }

  // Local variables, coefficient matrix and Hessian pairs of a term.
  void register_term(Term& t, int* deriv_size) {
    const int K = t.entries.count;
    std::vector<int> vars;
    for (int i = 0; i < K; ++i) {
      const AxisSupport& s =
          support(t.instant, t.entries.entries[static_cast<std::size_t>(i)].axis);
      for (int q = 0; q < s.var_count; ++q)
        vars.push_back(support_vars_[static_cast<std::size_t>(s.var_begin + q)]);
    }
    std::sort(vars.begin(), vars.end());
    vars.erase(std::unique(vars.begin(), vars.end()), vars.end());
    // C(v, i) = coefficient of y[vars[v]] in tau-jet entry i; variables whose row is zero (an
    // order that does not reach them) are dropped to keep the Jacobian sparse
    std::vector<double> full(vars.size() * static_cast<std::size_t>(K), 0.0);
    for (int i = 0; i < K; ++i) {
      const JetEntry& e = t.entries.entries[static_cast<std::size_t>(i)];
      const AxisSupport& s = support(t.instant, e.axis);
      for (int q = 0; q < s.var_count; ++q) {
        const int var = support_vars_[static_cast<std::size_t>(s.var_begin + q)];
        const auto v = static_cast<std::size_t>(std::lower_bound(vars.begin(), vars.end(), var) -
                                                vars.begin());
        full[v * static_cast<std::size_t>(K) + static_cast<std::size_t>(i)] =
            support_coefs_[static_cast<std::size_t>(s.coef_begin + e.order * s.var_count + q)];
      }
    }
    t.var_begin = static_cast<int>(term_vars_.size());
    t.coef_begin = static_cast<int>(term_coefs_.size());
    std::vector<int> kept;
    for (std::size_t v = 0; v < vars.size(); ++v) {
      bool any = false;
      for (int i = 0; i < K; ++i)
        any = any || full[v * static_cast<std::size_t>(K) + static_cast<std::size_t>(i)] != 0.0;
      if (!any) continue;
      kept.push_back(vars[v]);
      term_vars_.push_back(vars[v]);
      for (int i = 0; i < K; ++i)
        term_coefs_.push_back(full[v * static_cast<std::size_t>(K) + static_cast<std::size_t>(i)]);
    }
    vars = kept;
    const int L = static_cast<int>(vars.size());
    t.var_count = L;
    t.nv = K + (t.uses_horizon ? 1 : 0);
    t.deriv_begin = *deriv_size;
    *deriv_size += t.nv + t.nv * (t.nv + 1) / 2;
    max_local_ = std::max(max_local_, L * K);
  }

  // Structural Hessian pairs (v >= w) of a term, in the order of its local variables.
  void register_hessian_pairs(const Term& t) const {
    const int K = t.entries.count, L = t.var_count;
    const int* vars = term_vars_.data() + t.var_begin;
    const double* C = term_coefs_.data() + t.coef_begin;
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
            pair_positions_.push_back(hessian_position(vars[v], vars[w]));
          }
        }
      }
    }
    if (t.uses_horizon) {
      for (int v = 0; v < L; ++v) {
        pairs_.push_back({-1, v});
        pair_positions_.push_back(hessian_position(n_ - 1, vars[v]));
      }
      pairs_.push_back({-1, -1});
      pair_positions_.push_back(hessian_position(n_ - 1, n_ - 1));
    }
    pair_range_.push_back({pair_begin, static_cast<int>(pairs_.size()) - pair_begin});
  }

  // The Hessian's structure, on first use (hessian_sparsity(), hessian()): the cost's pairs,
  // then every effort term's and row's, in that order. Const because hessian_sparsity() is;
  // only mutable members change, once.
  void build_hessian_structure() const {
    if (hessian_built_) return;
    if (problem_.cost.kind == CostKind::kMinDerivative) {
      for (QuadraticEntry& q : quadratic_) q.position = hessian_position(q.v, q.w);
      if (free_horizon_) {
        for (int v = 0; v < n_free_; ++v)
          horizon_cross_positions_.push_back(hessian_position(n_ - 1, v));
        horizon_diagonal_position_ = hessian_position(n_ - 1, n_ - 1);
      }
    }
    pair_range_.reserve(effort_.size() + rows_.size());
    for (const Term& t : effort_) register_hessian_pairs(t);
    for (const Term& t : rows_) register_hessian_pairs(t);
    hessian_index_.clear();
    hessian_dense_index_.clear();
    hessian_dense_index_.shrink_to_fit();
    hessian_built_ = true;
  }

  void build_sparsity() {
    int deriv_size = 0;
    for (Term& t : effort_) register_term(t, &deriv_size);
    for (std::size_t i = 0; i < rows_.size(); ++i) {
      Term& t = rows_[i];
      register_term(t, &deriv_size);
      for (int v = 0; v < t.var_count; ++v) {
        jacobian_.rows.push_back(static_cast<int>(i));
        jacobian_.cols.push_back(term_vars_[static_cast<std::size_t>(t.var_begin + v)]);
      }
      if (t.uses_horizon) {
        jacobian_.rows.push_back(static_cast<int>(i));
        jacobian_.cols.push_back(n_ - 1);
      }
    }
    derivs_.assign(static_cast<std::size_t>(deriv_size), 0.0);
    jets_.assign(supports_.size() * kOrders, 0.0);
    qy_.assign(static_cast<std::size_t>(n_free_), 0.0);
    scratch_.assign(static_cast<std::size_t>(std::max(1, max_local_)), 0.0);
    support_scratch_ = {};
    support_touched_ = {};
    support_used_ = {};
  }

  // ---- evaluation ---------------------------------------------------------------------------
  double duration_of(const double* x) const { return free_horizon_ ? x[n_ - 1] : fixed_duration_; }

  /// d^m/dT^m of s(T) = (T/2) (2/T)^(2k) = 2^(2k-1) T^(1-2k), the scale of (P4).
  double derivative_cost_scale(double T, int m) const {
    const int k = problem_.cost.derivative_order;
    const double p = 1.0 - 2.0 * k;
    double s = std::pow(2.0, 2.0 * k - 1.0) * std::pow(T, p);
    if (m >= 1) s *= p / T;
    if (m >= 2) s *= (p - 1.0) / T;
    return s;
  }

  double tau_jet(int instant, int axis, int order) const {
    return jets_[static_cast<std::size_t>((instant * 3 + axis) * kOrders + order)];
  }

  // D = Dual2<NV> (gradient and Hessian) or Dual1<NV> (gradient only).
  template <class D>
  bool differentiate(const Term& t, double T) {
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
      e[static_cast<std::size_t>(i)] = D::variable(tau_jet(t.instant, en.axis, en.order), i) *
                                       cp[static_cast<std::size_t>(en.order)];
    }
    D f = evaluate_point_function(t.function, e.data(), problem_.vehicle);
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
  bool differentiate(const Term& t, double T, bool second) {
    return second ? differentiate<autodiff::Dual2<NV>>(t, T)
                  : differentiate<autodiff::Dual1<NV>>(t, T);
  }

  bool differentiate_term(const Term& t, double T, bool second) {
    switch (t.nv) {
      case 1:
        return differentiate<1>(t, T, second);
      case 2:
        return differentiate<2>(t, T, second);
      case 3:
        return differentiate<3>(t, T, second);
      case 4:
        return differentiate<4>(t, T, second);
      case 5:
        return differentiate<5>(t, T, second);
      case 6:
        return differentiate<6>(t, T, second);
      case 7:
        return differentiate<7>(t, T, second);
      case 8:
        return differentiate<8>(t, T, second);
      case 9:
        return differentiate<9>(t, T, second);
      case 10:
        return differentiate<10>(t, T, second);
      default:
        return false;
    }
  }

  double value_of_term(const Term& t, double T) const {
    std::array<double, kMaxPointEntries> e{};
    const double c = 2.0 / T;
    for (int i = 0; i < t.entries.count; ++i) {
      const JetEntry& en = t.entries.entries[static_cast<std::size_t>(i)];
      double ck = 1.0;
      for (int k = 0; k < en.order; ++k) ck *= c;
      e[static_cast<std::size_t>(i)] = tau_jet(t.instant, en.axis, en.order) * ck;
    }
    double f = evaluate_point_function(t.function, e.data(), problem_.vehicle);
    if (t.time_weighted) f *= 0.5 * t.weight * T;
    return f;
  }

  /// Recomputes the cache at x: jets and values always, derivatives when asked (first order
  /// only, on Dual1, until a solver has asked for the Hessian's structure; second order on
  /// Dual2 after that or when `second`).
  bool update(const double* x, bool new_x, bool derivatives, bool second = false) {
    bool same = have_values_ && !new_x;
    if (same) {
      // trust new_x == false, but never serve a cache that was filled at another point
      for (int j = 0; j < n_ && same; ++j) same = cache_x_[static_cast<std::size_t>(j)] == x[j];
    }
    if (!same) {
      have_derivatives_ = false;
      for (int j = 0; j < n_; ++j) cache_x_[static_cast<std::size_t>(j)] = x[j];
      values_ok_ = compute_values(x);
      have_values_ = true;
    }
    if (!values_ok_) return false;
    second = second || hessian_built_;
    if (derivatives && (!have_derivatives_ || (second && !have_second_derivatives_))) {
      derivatives_ok_ = compute_derivatives(x, second);
      have_derivatives_ = true;
      have_second_derivatives_ = second;
    }
    return !derivatives || derivatives_ok_;
  }

  bool compute_values(const double* x) {
    for (int j = 0; j < n_; ++j) {
      if (!std::isfinite(x[j])) return false;
    }
    const double T = duration_of(x);
    if (!(T > 0.0)) return false;
    for (std::size_t s = 0; s < supports_.size(); ++s) {
      const AxisSupport& sup = supports_[s];
      const int* vars = support_vars_.data() + sup.var_begin;
      for (int k = 0; k < kOrders; ++k) {
        const double* coef = support_coefs_.data() + sup.coef_begin + k * sup.var_count;
        double v = sup.offset[static_cast<std::size_t>(k)];
        for (int q = 0; q < sup.var_count; ++q) v += coef[q] * x[vars[q]];
        jets_[s * kOrders + static_cast<std::size_t>(k)] = v;
      }
    }
    for (Term& t : rows_) {
      t.value = value_of_term(t, T);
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
          qy_[static_cast<std::size_t>(v)] = qb_[static_cast<std::size_t>(v)];
        for (const QuadraticEntry& q : quadratic_) {
          qy_[static_cast<std::size_t>(q.v)] += q.q * x[q.w];
          if (q.v != q.w) qy_[static_cast<std::size_t>(q.w)] += q.q * x[q.v];
        }
        double value = qc_;
        for (int v = 0; v < n_free_; ++v) {
          value += x[v] * (qy_[static_cast<std::size_t>(v)] + qb_[static_cast<std::size_t>(v)]);
        }
        quadratic_value_ = value;
        objective_value_ = derivative_cost_scale(T, 0) * value;
        break;
      }
      case CostKind::kMinEffort:
        for (Term& t : effort_) {
          t.value = value_of_term(t, T);
          objective_value_ += t.value;
        }
        break;
    }
    return std::isfinite(objective_value_);
  }

  bool compute_derivatives(const double* x, bool second) {
    const double T = duration_of(x);
    for (const Term& t : rows_) {
      if (!differentiate_term(t, T, second)) return false;
    }
    for (const Term& t : effort_) {
      if (!differentiate_term(t, T, second)) return false;
    }
    return true;
  }

  int write_jacobian_row(const Term& t, double* out) const {
    const double* grad = derivs_.data() + t.deriv_begin;
    const double* C = term_coefs_.data() + t.coef_begin;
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

  void add_gradient(const Term& t, double* g) const {
    const double* grad = derivs_.data() + t.deriv_begin;
    const double* C = term_coefs_.data() + t.coef_begin;
    const int* vars = term_vars_.data() + t.var_begin;
    const int K = t.entries.count;
    for (int v = 0; v < t.var_count; ++v) {
      double s = 0.0;
      for (int i = 0; i < K; ++i) s += grad[i] * C[v * K + i];
      g[vars[v]] += s;
    }
    if (t.uses_horizon) g[n_ - 1] += grad[K];
  }

  void add_hessian(const Term& t, std::size_t term, double weight, double* values) {
    const double* h = derivs_.data() + t.deriv_begin + t.nv;
    const auto H = [h](int i, int j) {
      return h[i >= j ? i * (i + 1) / 2 + j : j * (j + 1) / 2 + i];
    };
    const double* C = term_coefs_.data() + t.coef_begin;
    const int K = t.entries.count, L = t.var_count;
    // M = C H_ee (L x K). C is sparse: an entry (axis, order) depends on the variables of its
    // axis only, so about two thirds of C are zeros, skipped here and below (same sums, in the
    // same order, without their zero terms).
    double* M = scratch_.data();
    if (!t.entries.linear) {
      for (int v = 0; v < L; ++v) {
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

  // ---- data ---------------------------------------------------------------------------------
  PlanningProblem problem_;
  FlatNlpOptions options_;
  std::vector<ConstraintFamily> families_;
  KnotVector knots_;
  std::vector<ConstraintSite> sites_;
  int nc_ = 0, r_ = 0, n_ = 0, n_free_ = 0;
  bool free_horizon_ = false;
  bool eliminated_ = false;
  double fixed_duration_ = 1.0;

  std::vector<Dependency> dependency_;  ///< per control point (3 Nc)
  std::vector<int> free_index_;         ///< y index of each control point, -1 if eliminated
  std::vector<int> alpha_of_free_;      ///< control point of each y

  std::map<double, int> instant_index_;
  std::vector<AxisSupport> supports_;  ///< instant * 3 + axis
  std::vector<std::array<double, kOrders>> support_scratch_;  ///< construction only
  std::vector<char> support_touched_;                         ///< construction only
  std::vector<int> support_used_;                             ///< construction only
  std::vector<int> support_vars_;
  std::vector<double> support_coefs_;

  std::vector<Term> rows_;
  std::vector<std::string> boundary_names_;
  int num_boundary_rows_ = 0;
  std::vector<Term> effort_;
  std::vector<int> term_vars_;
  std::vector<double> term_coefs_;
  mutable std::vector<std::pair<int, int>> pairs_;  ///< (v, w) local; -1 stands for T
  mutable std::vector<int> pair_positions_;
  int max_local_ = 0;

  mutable std::vector<QuadraticEntry> quadratic_;  ///< lower triangle of G^T Q G (positions lazy)
  std::vector<double> qb_;                 ///< G^T Q g0
  double qc_ = 0.0;                        ///< g0^T Q g0
  mutable std::vector<int> horizon_cross_positions_;
  mutable int horizon_diagonal_position_ = 0;

  nlp::Sparsity jacobian_;
  // The Hessian's structure, built on first use by build_hessian_structure() (const).
  mutable nlp::Sparsity hessian_;
  mutable bool hessian_built_ = false;
  mutable std::unordered_map<std::int64_t, int> hessian_index_;  ///< while building only
  mutable std::vector<int> hessian_dense_index_;                 ///< while building only
  mutable std::vector<std::pair<int, int>> pair_range_;  ///< per effort term, then row

  Eigen::VectorXd x0_;

  // cache (keyed on x)
  std::vector<double> cache_x_;
  bool have_values_ = false, have_derivatives_ = false;
  bool have_second_derivatives_ = false;  ///< the cached derivatives include the Hessians
  bool values_ok_ = false, derivatives_ok_ = false;
  std::vector<double> jets_;     ///< tau-jets, (instant * 3 + axis) * 5 + order
  std::vector<double> derivs_;   ///< per term: gradient then Hessian (lower, row-major)
  std::vector<double> qy_;       ///< Q y + b
  std::vector<double> scratch_;  ///< M = C H of add_hessian
  double quadratic_value_ = 0.0;
  double objective_value_ = 0.0;
};

}  // namespace flatquad

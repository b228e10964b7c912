// Replanner: receding-horizon replanning for an autopilot (docs/replanning.md).
//
//   Replanner r(problem, options);
//   ReplanResult first = r.initialize();                 // the plan at problem.t0
//   ReplanResult next = r.update(t, jet, obstacles);     // from t to the goal
//   FlatJet ref = r.reference().jet<4>(now);             // what the controller tracks
//
// update(t, jet, obstacles) plans from the splice time t to the goal, at the problem's fixed
// arrival time t0 + horizon, or over a receding window of ReplannerOptions::window seconds that
// ends on the current reference (its jet to snap) until the goal comes within the window. The
// new plan starts with `jet` (the current reference's jet at t, position to snap:
// PlanningProblem::start_jet), so the spliced reference is C^4 at every splice. It is warm-started
// from the current reference mapped onto the new time span (a least-squares fit of the new
// spline to its positions, exact when the reference is one polynomial piece of the same order)
// and from the rows of the last accepted plan at their times (PlannerOptions::initial_rows, by
// obstacle name for the obstacle rows; obstacle rows only where the warm start still comes within
// keep_rows_distance of the obstacle's margin, so idle rows do not pile up from replan to
// replan), plus the rows the new problem's dense check flags on the warm start (predict_rows:
// an obstacle that moved or appeared costs one solve instead of two). `obstacles` are the
// obstacles as known at t, moving with their predicted motions (geometry/obstacle_motion.hpp).
//
// A plan that is not verified (solver failure, dense check failed, invalid problem) is rejected:
// the last accepted plan stays the reference and the result says why. Deterministic: the same
// calls give the same plans bit for bit. Allocates in initialize() and update() (the planner
// does); reference() evaluation does not. Times: each result carries the solver's time, the
// setup time and the wall time of the whole update.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/QR>

#include "flatquad/core/error.hpp"
#include "flatquad/geometry/distance.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/planning/plan_result.hpp"
#include "flatquad/planning/planner.hpp"
#include "flatquad/planning/planner_options.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/planning/verification.hpp"
#include "flatquad/spline/bspline.hpp"
#include "flatquad/spline/collocation.hpp"
#include "flatquad/spline/knot_vector.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"
#include "flatquad/trajectory/piecewise_polynomial_jet.hpp"
#include "flatquad/trajectory/spliced_trajectory.hpp"

namespace flatquad {

struct ReplannerOptions {
  /// The planner's options for every plan (the first one and the replans).
  PlannerOptions planner = PlannerOptions::every_row();
  /// Receding window [s]: each replan spans at most this long and ends on the current
  /// reference; infinity plans to the goal at the fixed arrival time every time.
  double window = kUnbounded;
  /// No replan when less than this is left before the goal [s] (the plan is kept, reported).
  double min_horizon = 0.25;
  /// Warm start from the current reference and the last plan's rows (false: cold starts from
  /// the straight line, for comparison).
  bool warm_start = true;
  /// With warm_start: impose rows, from the first solve, wherever the new problem's dense check
  /// (the known obstacles at their predicted positions) fails on the current reference: the
  /// check keep_valid_plan has just run, or (keep_valid_plan off) one run on the mapped warm
  /// start. An obstacle that moved or appeared then often costs one solve instead of two.
  /// Changes how fast, never what is verified.
  bool predict_rows = true;
  /// Predicted obstacle rows: the peaks and every this many points of each violated run of the
  /// dense grid (0: verify.points_per_interval / 10, as refinement_stride does for the other
  /// families). Fewer rows than the refinement imposes after a solve (every violated point):
  /// enough for a first solve to find its way around, and the solver's time grows with the
  /// rows; the dense check after the solve adds any row still missing.
  int predicted_obstacle_stride = 0;
  /// With warm_start: the last plan's obstacle rows are kept only where the warm start comes
  /// within this distance [m] of the obstacle's margin-inflated surface at the row's time (the
  /// obstacle where it is now predicted); farther rows are idle and would pile up from replan
  /// to replan. Infinity keeps every row. Rows left out come back through the dense check if
  /// they were needed (one more solve).
  double keep_rows_distance = 0.02;
  /// Keep the current reference when it still passes the dense check of the new problem (the
  /// known obstacles at their predicted positions) over [t, end]: no solve, and a world that
  /// has not changed flies the first plan bit for bit. false: solve at every update.
  bool keep_valid_plan = true;
  /// When a replan is rejected, plan once more in the same update with this solver ("ipopt",
  /// "nlopt"; empty: no second try), warm-started alike. A fast first-order solver (NLopt SLSQP)
  /// can fail from a warm start that crosses an obstacle that just appeared; Ipopt then finds
  /// the way around. The result's times include both tries.
  std::string fallback_solver;
  /// Called before each plan with its number (0: initialize()) and what will be planned; for
  /// diagnostics and fault injection in tests.
  std::function<void(int, PlanningProblem&, PlannerOptions&)> customize;
};

struct ReplanResult {
  int index = 0;           ///< 0 for initialize(), then 1, 2, ... per update()
  double time = 0.0;       ///< the splice time t [s]
  double horizon = 0.0;    ///< the planned span [s]
  bool attempted = false;  ///< false: nothing planned (too close to the goal)
  bool accepted = false;   ///< the plan became the reference
  bool kept = false;
  bool fallback = false;  ///< the first try was rejected and fallback_solver planned again ///<
                          ///< keep_valid_plan: the current reference still verified, no solve
  PlanStatus status = PlanStatus::kInvalidProblem;
  std::string message;  ///< the planner's message, or why nothing was planned
  int iterations = 0;   ///< solver iterations, all solves
  int solves = 0;
  int rows = 0;            ///< inequality rows of the last solve's NLP
  int predicted_rows = 0;  ///< rows imposed from the first solve by predict_rows
  double cost = 0.0;       ///< the plan's objective
  /// The planned path's smallest Euclidean clearance to the known obstacles at their predicted
  /// positions [m] (infinity without obstacles).
  double planned_clearance = kUnbounded;
  int known_obstacles = 0;
  double solve_seconds = 0.0;  ///< inside the solver
  double setup_seconds = 0.0;  ///< building the NLPs
  double wall_seconds = 0.0;   ///< the whole update (mapping, planning, checks)
};

class Replanner {
 public:
  /// `problem` is the flight: start, goal and arrival time t0 + horizon.duration (a fixed
  /// horizon), the vehicle, bounds and solver; its obstacles are those known at t0.
  Replanner(PlanningProblem problem, ReplannerOptions options = {})
      : base_(std::move(problem)), options_(std::move(options)) {
    require(base_.method == PlanningMethod::kFlat, "replanner: expected method flat");
    require(!base_.horizon.free, "replanner: expected a fixed horizon (the arrival time)");
    require(options_.window > 0.0, "replanner window: expected a positive duration [s]");
    require(options_.min_horizon > 0.0, "replanner min_horizon: expected a positive duration [s]");
    require(options_.predicted_obstacle_stride >= 0,
            "replanner predicted_obstacle_stride: expected >= 0 (0: auto)");
    require(options_.keep_rows_distance >= 0.0,
            "replanner keep_rows_distance: expected a non-negative distance [m]");
    arrival_ = base_.t0 + base_.horizon.duration;
  }

  const PlanningProblem& problem() const { return base_; }
  double arrival_time() const { return arrival_; }
  bool has_plan() const { return !reference_.empty(); }
  /// The spliced reference of every accepted plan (empty before an accepted initialize()).
  const SplicedTrajectory& reference() const { return reference_; }
  /// The last accepted plan's result.
  const PlanResult& last_plan() const { return last_plan_; }

  /// The first plan: the whole flight, from the start at t0 to the goal at the arrival time.
  ReplanResult initialize() {
    const auto begin = std::chrono::steady_clock::now();
    PlanningProblem p = base_;
    p.obstacles = base_.obstacles;
    ReplanResult r;
    r.index = 0;
    r.time = base_.t0;
    PlannerOptions o = options_.planner;
    run(p, o, r, begin, /*first=*/true);
    return r;
  }

  /// Plans from t with the reference's jet `jet` there (position to snap) around `obstacles`.
  ReplanResult update(double t, const FlatJet& jet, const std::vector<Superellipsoid>& obstacles) {
    const auto begin = std::chrono::steady_clock::now();
    ReplanResult r;
    r.index = ++updates_;
    r.time = t;
    r.known_obstacles = static_cast<int>(obstacles.size());
    if (!has_plan()) {
      r.message = "no accepted plan to replan from (initialize() first)";
      return finish(r, begin);
    }
    if (!(std::isfinite(t) && jet.allFinite())) {
      r.message = "replan: expected a finite time and jet";
      return finish(r, begin);
    }
    const double end = std::min(arrival_, t + options_.window);
    if (!(end - t >= options_.min_horizon)) {
      r.message = "kept the plan: " + std::to_string(arrival_ - t) +
                  " s left before the goal (min_horizon " + std::to_string(options_.min_horizon) +
                  " s)";
      return finish(r, begin);
    }
    PlanningProblem p = base_;
    p.t0 = t;
    p.horizon.duration = end - t;
    p.start_jet = jet;
    p.start.position = jet.col(0);
    p.start.velocity = jet.col(1);
    if (end < arrival_) {
      const FlatJet goal = reference_.jet<4>(end);
      p.goal_jet = goal;
      p.goal.position = goal.col(0);
      p.goal.velocity = goal.col(1);
    }
    p.obstacles = obstacles;
    const std::vector<double> grid = dense_grid_of(p);
    const std::vector<ConstraintFamily> families = constraint_families(p);
    std::optional<DenseCheck> reference_check;
    if (options_.keep_valid_plan) {
      reference_check = check_reference(p, families, grid);
      if (reference_check->report.passed) {
        r.kept = true;
        r.status = PlanStatus::kVerified;
        r.horizon = p.horizon.duration;
        r.message = "kept the current plan: it still passes the dense check";
        return finish(r, begin);
      }
    }
    PlannerOptions o = options_.planner;
    if (options_.warm_start) {
      o.initial_trajectory = mapped_reference(p);
      o.initial_rows = mapped_rows(p, families, *o.initial_trajectory);
      if (options_.predict_rows) {
        if (!reference_check) {
          reference_check = check_dense_grid(p, families, *o.initial_trajectory, grid,
                                             p.verify.tolerance, /*report_clearance=*/false);
        }
        const std::size_t mapped = o.initial_rows.size();
        add_predicted_rows(p, families, *reference_check, grid, &o.initial_rows);
        r.predicted_rows = static_cast<int>(o.initial_rows.size() - mapped);
      }
    }
    run(p, o, r, begin, false);
    return r;
  }

  /// The same with the current reference's own jet at t.
  ReplanResult update(double t, const std::vector<Superellipsoid>& obstacles) {
    return update(t, has_plan() ? reference_.jet<4>(t) : FlatJet::Zero(), obstacles);
  }

 private:
  static ReplanResult& finish(ReplanResult& r, std::chrono::steady_clock::time_point begin) {
    r.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    return r;
  }

  void run(PlanningProblem& p, PlannerOptions& o, ReplanResult& r,
           std::chrono::steady_clock::time_point begin, bool first) {
    if (options_.customize) options_.customize(r.index, p, o);
    r.attempted = true;
    r.horizon = p.horizon.duration;
    r.known_obstacles = static_cast<int>(p.obstacles.size());
    PlanResult result = plan(p, o);
    if (result.status != PlanStatus::kVerified && !first && !options_.fallback_solver.empty() &&
        options_.fallback_solver != p.solver.name) {
      const double solve = result.solve_seconds, setup = result.setup_seconds;
      const int iterations = result.total_iterations, solves = result.solves;
      p.solver.name = options_.fallback_solver;
      result = plan(p, o);
      result.solve_seconds += solve;
      result.setup_seconds += setup;
      result.total_iterations += iterations;
      result.solves += solves;
      r.fallback = true;
    }
    r.status = result.status;
    r.message = result.message;
    r.iterations = result.total_iterations;
    r.solves = result.solves;
    r.rows = static_cast<int>(result.row_sites.size());
    r.cost = result.objective;
    r.planned_clearance = result.verification.min_obstacle_clearance;
    r.solve_seconds = result.solve_seconds;
    r.setup_seconds = result.setup_seconds;
    r.accepted = result.status == PlanStatus::kVerified && result.has_trajectory() &&
                 result.trajectory.is_bspline();
    if (r.accepted) {
      if (first) {
        reference_ = SplicedTrajectory(result.trajectory.bspline());
        pieces_.clear();
      } else {
        reference_.splice(result.trajectory.bspline(), p.t0);
      }
      pieces_.emplace_back(result.trajectory.bspline());
      planned_ = p;
      planned_families_ = constraint_families(p);
      last_plan_ = std::move(result);
    } else if (r.message.empty()) {
      r.message = to_string(r.status);
    }
    finish(r, begin);
  }

  // p's dense grid (its collocation grid on [t0, t0 + T], normalized times).
  static std::vector<double> dense_grid_of(const PlanningProblem& p) {
    const Eigen::VectorXd taus = collocation_points(p.collocation.points, p.collocation.nodes);
    return dense_grid(std::vector<double>(taus.data(), taus.data() + taus.size()),
                      p.verify.points_per_interval);
  }

  // The dense check of p on the current reference on p's dense grid, each segment evaluated by
  // its polynomial pieces (as the planner's own check evaluates a plan).
  DenseCheck check_reference(const PlanningProblem& p,
                             const std::vector<ConstraintFamily>& families,
                             const std::vector<double>& grid) const {
    const double t0 = p.t0, T = p.horizon.duration;
    const auto to_time = [t0, T](double tau) { return t0 + 0.5 * (tau + 1.0) * T; };
    const auto jet_at = [&](double tau, const std::array<int, 3>& order) {
      const double t = to_time(tau);
      const PiecewisePolynomialJet& piece = pieces_[reference_.segment_index_at(t)];
      return piece.jet_at_tau(piece.to_tau(t), order);
    };
    return check_dense_grid_on(p, families, jet_at, to_time, grid, p.verify.tolerance);
  }

  // Rows where `check` (p's dense check of the reference or the warm start on `grid`) is
  // violated: every peak, and every stride-th point of each violated run (obstacles:
  // predicted_obstacle_stride; the others: the refinement's stride).
  void add_predicted_rows(const PlanningProblem& p, const std::vector<ConstraintFamily>& families,
                          const DenseCheck& check, const std::vector<double>& grid,
                          std::vector<PlanRowSite>* rows) const {
    const PlannerOptions& o = options_.planner;
    const double t0 = p.t0, T = p.horizon.duration;
    for (std::size_t f = 0; f < families.size() && f < check.violated.size(); ++f) {
      if (families[f].on_control_points) continue;
      const bool obstacle = families[f].kind == ConstraintFamilyKind::kObstacle;
      const int automatic = std::max(1, p.verify.points_per_interval / 10);
      const int stride =
          obstacle ? (options_.predicted_obstacle_stride > 0 ? options_.predicted_obstacle_stride
                                                             : automatic)
                   : (o.refinement_stride > 0 ? o.refinement_stride : automatic);
      for (double tau : check.violation_peaks[f]) {
        rows->push_back({static_cast<int>(f), t0 + 0.5 * (tau + 1.0) * T});
      }
      for_each_stride_point(check.violated[f], grid, stride, [&](double tau) {
        rows->push_back({static_cast<int>(f), t0 + 0.5 * (tau + 1.0) * T});
      });
    }
  }

  // The current reference on [p.t0, p.t0 + T] as a spline of the problem's knots: least squares
  // on 4 samples per control point (both ends included).
  FlatTrajectory mapped_reference(const PlanningProblem& p) const {
    const KnotVector knots =
        KnotVector::clamped_uniform(p.spline.intervals, p.spline.order, p.spline.smoothness);
    const int nc = knots.num_control_points(), r = knots.order();
    const int m = std::max(4 * nc, 24);
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(m, nc);
    Eigen::MatrixXd Y(m, 3);
    std::vector<double> b(static_cast<std::size_t>(r));
    for (int i = 0; i < m; ++i) {
      const double tau = -1.0 + 2.0 * i / (m - 1);
      const int first = basis_derivatives(knots, tau, 0, b.data());
      for (int j = 0; j < r; ++j) B(i, first + j) = b[static_cast<std::size_t>(j)];
      Y.row(i) =
          reference_.jet<0>(p.t0 + 0.5 * (tau + 1.0) * p.horizon.duration).col(0).transpose();
    }
    const Eigen::MatrixXd alpha = B.colPivHouseholderQr().solve(Y);
    std::array<Eigen::VectorXd, 3> cp;
    for (int a = 0; a < 3; ++a) cp[static_cast<std::size_t>(a)] = alpha.col(a);
    return FlatTrajectory(knots, cp, p.t0, p.t0 + p.horizon.duration);
  }

  // The last accepted plan's rows inside the new span, with their families renumbered for the
  // new problem (obstacles by name; the other families keep their order after the obstacles).
  std::vector<PlanRowSite> mapped_rows(const PlanningProblem& p,
                                       const std::vector<ConstraintFamily>& new_families,
                                       const FlatTrajectory& guess) const {
    std::vector<PlanRowSite> rows;
    const std::vector<ConstraintFamily>& old_families = planned_families_;
    std::map<std::string, int> obstacle_family;
    for (std::size_t f = 0; f < new_families.size(); ++f) {
      if (new_families[f].kind == ConstraintFamilyKind::kObstacle) {
        obstacle_family[new_families[f].name] = static_cast<int>(f);
      }
    }
    const int old_obstacles = static_cast<int>(planned_.obstacles.size());
    const int new_obstacles = static_cast<int>(p.obstacles.size());
    const double end = p.t0 + p.horizon.duration;
    for (const PlanRowSite& row : last_plan_.row_sites) {
      if (row.family < 0 || static_cast<std::size_t>(row.family) >= old_families.size()) continue;
      if (!(row.time > p.t0 && row.time < end)) continue;
      int family = -1;
      if (row.family < old_obstacles) {
        const auto it =
            obstacle_family.find(old_families[static_cast<std::size_t>(row.family)].name);
        if (it != obstacle_family.end()) family = it->second;
      } else {
        family = row.family - old_obstacles + new_obstacles;
      }
      if (family >= 0 && static_cast<std::size_t>(family) < new_families.size() &&
          new_families[static_cast<std::size_t>(family)].kind ==
              old_families[static_cast<std::size_t>(row.family)].kind) {
        const ConstraintFamily& fam = new_families[static_cast<std::size_t>(family)];
        if (fam.kind == ConstraintFamilyKind::kObstacle &&
            options_.keep_rows_distance < kUnbounded && fam.index >= 0 &&
            static_cast<std::size_t>(fam.index) < p.obstacles.size()) {
          const Superellipsoid ob = p.obstacles[static_cast<std::size_t>(fam.index)].at(row.time);
          const double d = signed_distance(constraint_surface(ob, p.safety_margin),
                                           guess.jet<0>(row.time).col(0));
          if (!(d <= options_.keep_rows_distance)) continue;
        }
        rows.push_back({family, row.time});
      }
    }
    return rows;
  }

  PlanningProblem base_;
  ReplannerOptions options_;
  double arrival_ = 0.0;
  int updates_ = 0;
  SplicedTrajectory reference_;
  std::vector<PiecewisePolynomialJet> pieces_;      ///< reference_'s segments as polynomial pieces
  PlanningProblem planned_;                         ///< the problem of the last accepted plan
  std::vector<ConstraintFamily> planned_families_;  ///< constraint_families(planned_)
  PlanResult last_plan_;
};

}  // namespace flatquad

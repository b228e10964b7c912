// plan(): the planner's entry point (docs/planner.md). Builds the NLP of a PlanningProblem,
// solves it with the backend named by problem.solver.name, verifies the result on the dense
// grid, refines the collocation where it is violated and re-solves warm-started, runs the
// multi-start detours, and returns the best verified plan.
//
// Never throws: an invalid problem comes back as PlanStatus::kInvalidProblem with the reason. A
// solver failure never yields a trajectory that looks valid: has_trajectory is false (the last
// iterate stays in `trajectory` and solve.x for diagnosis only).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flatquad/core/compilation.hpp"
#include "flatquad/core/error.hpp"
#include "flatquad/nlp/problem.hpp"
#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/planning/flat_planning_nlp.hpp"
#include "flatquad/planning/full_collocation_planner.hpp"
#include "flatquad/planning/initial_guess.hpp"
#include "flatquad/planning/plan_result.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/planning/verification.hpp"
#include "flatquad/solvers/solve.hpp"
#include "flatquad/spline/collocation.hpp"

namespace flatquad {

/// Where refinement adds constraint rows after a failed dense check.
enum class RefinementPoints {
  kViolatedGridPoints,  ///< points along each violated stretch of the dense grid (fast to converge)
  kPeaks,               ///< only the local maxima of the violation (fewer rows, more rounds)
};

/// Options of the planner beyond the problem itself: how fast, never what is verified. Every
/// plan is checked on the dense grid whatever these say.
struct PlannerOptions {
  FlatNlpOptions nlp;
  /// Obstacle rows only at collocation points where the current trajectory (the initial guess,
  /// then each solution) comes within this distance [m] of the obstacle's margin-inflated
  /// bounding box; infinity keeps every row, as the paper does. Rows left out are added back
  /// wherever the dense check finds a violation, so a verified plan meets every constraint
  /// either way; screening only makes the NLP smaller.
  double obstacle_screening_distance = 1.0;
  /// Lift rows (g + z'' >= min) only at collocation points where the current trajectory has
  /// g + z'' < min + g/2 (false: at every point). Verified and refined like screening.
  bool screen_lift = true;
  RefinementPoints refinement = RefinementPoints::kViolatedGridPoints;
  /// kViolatedGridPoints: keep every stride-th point of each run of violated grid points (and
  /// every peak); 0 picks points_per_interval / 10. Obstacles use obstacle_refinement_stride.
  int refinement_stride = 0;
  int obstacle_refinement_stride = 1;
  /// Warm-start refinement re-solves with the multipliers too (Ipopt warm_start_init_point).
  /// Off by default: on the paper's scenario a primal-only warm start (x, default barrier
  /// initialization) needs 17 iterations where the primal-dual one needs 72.
  bool warm_start_multipliers = false;
  /// Compute the clearance to the nominal obstacle surfaces in the report (exact distances).
  bool report_clearance = true;
  /// Warm start from a previous plan (replanning): its control points, and its horizon when the
  /// horizon is free, replace the first start's guess. Used when its spline (N, r, s) equals the
  /// problem's, ignored otherwise.
  std::optional<FlatTrajectory> initial_trajectory;
  /// With initial_trajectory: the rows of the previous plan's final NLP (its
  /// PlanResult::row_sites, collocation and refinement rows). The first solve imposes them too,
  /// so a replan in a world that has not changed much is verified by its first solve instead of
  /// refining again. Rows whose family index or time does not fit the problem are ignored.
  /// Changes how fast, never what is verified.
  std::vector<PlanRowSite> initial_rows;
  /// Called with one line per solve when set (progress, diagnostics).
  std::function<void(const std::string&)> log;
};

/// Throws Error when the problem is inconsistent (what was expected, what came).
inline void validate_planning_problem(const PlanningProblem& p) {
  p.vehicle.validate();
  require(std::isfinite(p.t0), "t0: expected a finite start time");
  require(p.spline.order >= 5 && p.spline.order <= kMaxSplineOrder,
          "spline order: expected an integer in [5, " + std::to_string(kMaxSplineOrder) +
              "] (snap must exist), got " + std::to_string(p.spline.order));
  require(p.spline.smoothness >= 0 && p.spline.smoothness < p.spline.order,
          "spline smoothness: expected an integer in [0, order - 1], got " +
              std::to_string(p.spline.smoothness));
  require(p.spline.intervals >= 1 && p.spline.intervals <= 10000,
          "spline intervals: expected an integer in [1, 10000], got " +
              std::to_string(p.spline.intervals));
  require(p.collocation.points >= 2 && p.collocation.points <= 100000,
          "collocation points: expected an integer in [2, 100000], got " +
              std::to_string(p.collocation.points));
  require(p.verify.points_per_interval >= 1 && p.verify.points_per_interval <= 100000,
          "verify points_per_interval: expected an integer in [1, 100000], got " +
              std::to_string(p.verify.points_per_interval));
  require(p.verify.max_refinements >= 0, "verify max_refinements: expected >= 0");
  require(std::isfinite(p.verify.tolerance) && p.verify.tolerance >= 0.0,
          "verify tolerance: expected a finite number >= 0");
  require(p.horizon.duration > 0.0 && std::isfinite(p.horizon.duration),
          "horizon: expected a positive duration, got " + std::to_string(p.horizon.duration));
  if (p.horizon.free) {
    require(p.horizon.min > 0.0 && p.horizon.min <= p.horizon.duration &&
                p.horizon.duration <= p.horizon.max && std::isfinite(p.horizon.max),
            "horizon: expected 0 < min <= initial <= max < inf");
  }
  for (int a = 0; a < 3; ++a) {
    require(!(p.bounds.position_min[a] > p.bounds.position_max[a]),
            "bounds position: expected min <= max on every axis");
    for (const BoundaryState* s : {&p.start, &p.goal}) {
      require(
          s->position[a] >= p.bounds.position_min[a] && s->position[a] <= p.bounds.position_max[a],
          std::string(s == &p.start ? "start" : "goal") +
              " position: expected inside the position bounds");
    }
  }
  for (std::size_t i = 0; i < p.obstacles.size(); ++i) {
    const Superellipsoid& ob = p.obstacles[i];
    require(ob.center.allFinite() && (ob.semi_axes.array() > 0.0).all() &&
                ob.semi_axes.allFinite() && (ob.exponents.array() >= 2.0).all() &&
                ob.exponents.allFinite(),
            "obstacle " + std::to_string(i + 1) +
                ": expected a finite centre, positive semi-axes and exponents >= 2");
    const ConstraintSurface s = constraint_surface(ob, p.safety_margin);
    for (const BoundaryState* b : {&p.start, &p.goal}) {
      require(level_set<PowerMethod::kStdPow>(s, b->position[0], b->position[1], b->position[2]) > 0.0,
              std::string(b == &p.start ? "start" : "goal") + " position: inside obstacle " +
                  (ob.name.empty() ? std::to_string(i + 1) : ob.name) + " (margin included)");
    }
  }
  require(std::isfinite(p.safety_margin.value) && p.safety_margin.value >= 0.0,
          "safety_margin value: expected a finite number >= 0");
  require(p.cost.kind != CostKind::kMinTime || p.horizon.free,
          "cost min_time: expected a free horizon {min, max, initial}");
  require(p.bounds.min_lift_acceleration > 0.0 && std::isfinite(p.bounds.min_lift_acceleration),
          "bounds min_lift_acceleration: expected a positive number (thrust must point up)");
}

namespace detail {

// One refinement loop from one start.
struct StartOutcome {
  bool converged = false;
  bool verified = false;
  nlp::SolveResult solve;
  DenseCheck check;
  std::unique_ptr<FlatPlanningNlp> nlp;
  std::unique_ptr<FlatPlanningNlp>
      previous_nlp;  ///< the NLP `solve` belongs to after a failed re-solve
  int solves = 0;
  int iterations = 0;
  int refinements = 0;
  double setup_seconds = 0.0;
  double solve_seconds = 0.0;
  std::string note;  ///< what happened beyond the last solve's words
};

inline double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Constraint sites at the collocation points, screened against `reference` when asked.
inline std::vector<ConstraintSite> initial_sites(const PlanningProblem& problem,
                                                 const std::vector<ConstraintFamily>& families,
                                                 const std::vector<double>& taus,
                                                 const FlatTrajectory& reference,
                                                 const PlannerOptions& options) {
  std::vector<ConstraintSite> sites;
  const PiecewisePolynomialJet poly(reference);
  std::vector<FlatJet> jets;
  jets.reserve(taus.size());
  for (double tau : taus) jets.push_back(poly.jet_at_tau(tau));
  for (std::size_t f = 0; f < families.size(); ++f) {
    const ConstraintFamily& fam = families[f];
    if (fam.on_control_points) continue;
    for (std::size_t k = 0; k < taus.size(); ++k) {
      if (fam.kind == ConstraintFamilyKind::kObstacle &&
          options.obstacle_screening_distance < kUnbounded) {
        const ConstraintSurface& s = fam.function.surface;
        bool near = true;
        for (int a = 0; a < 3 && near; ++a) {
          const double half = axis_coordinate(s, a, s.level);
          near =
              std::abs(jets[k](a, 0) - s.center[a]) <= half + options.obstacle_screening_distance;
        }
        if (!near) continue;
      }
      if (fam.kind == ConstraintFamilyKind::kLift && options.screen_lift) {
        const double w = jets[k](2, 2) + problem.vehicle.gravity;
        if (w > fam.lower + 0.5 * problem.vehicle.gravity) continue;
      }
      sites.push_back({static_cast<int>(f), taus[k]});
    }
  }
  return sites;
}

inline nlp::WarmStart warm_start_for(const FlatPlanningNlp& from, const nlp::SolveResult& result,
                                     const FlatPlanningNlp& to) {
  nlp::WarmStart w;
  w.x = result.x;
  if (result.multipliers.size() != from.num_constraints() ||
      result.lower_bound_multipliers.size() != from.num_variables()) {
    return w;
  }
  const int m = to.num_constraints();
  w.constraint_multipliers = Eigen::VectorXd::Zero(m);
  for (int i = 0; i < to.num_boundary_rows() && i < from.num_boundary_rows(); ++i) {
    w.constraint_multipliers[i] = result.multipliers[i];
  }
  std::map<ConstraintSite, int> old_rows;
  for (std::size_t k = 0; k < from.sites().size(); ++k) {
    old_rows[from.sites()[k]] = from.row_of_site(static_cast<int>(k));
  }
  for (std::size_t k = 0; k < to.sites().size(); ++k) {
    const auto it = old_rows.find(to.sites()[k]);
    if (it != old_rows.end()) {
      w.constraint_multipliers[to.row_of_site(static_cast<int>(k))] =
          result.multipliers[it->second];
    }
  }
  w.lower_bound_multipliers = result.lower_bound_multipliers;
  w.upper_bound_multipliers = result.upper_bound_multipliers;
  return w;
}

inline std::string format_violation(const ConstraintViolation& v) {
  char buffer[256];
  if (v.depth > 0.0) {
    std::snprintf(buffer, sizeof buffer, "%s violated by %.3g (%.3f m deep) at t = %.3f s",
                  v.constraint.c_str(), v.violation, v.depth, v.time);
  } else {
    std::snprintf(buffer, sizeof buffer, "%s violated by %.3g at t = %.3f s", v.constraint.c_str(),
                  v.violation, v.time);
  }
  return buffer;
}

inline StartOutcome run_start(const PlanningProblem& problem,
                              const std::vector<ConstraintFamily>& families,
                              const std::vector<double>& taus, const std::vector<double>& grid,
                              const GuessPath& path, const PlannerOptions& options,
                              const std::string& label, const FlatTrajectory* initial = nullptr) {
  StartOutcome out;
  auto t_setup = std::chrono::steady_clock::now();
  const KnotVector knots = KnotVector::clamped_uniform(
      problem.spline.intervals, problem.spline.order, problem.spline.smoothness);
  double T0 = problem.horizon.duration;
  std::array<Eigen::VectorXd, 3> alpha0;
  if (initial != nullptr) {
    // a previous plan with the same spline: its control points (and horizon) as they are
    for (int a = 0; a < 3; ++a) alpha0[static_cast<std::size_t>(a)] = initial->control_points(a);
    if (problem.horizon.free) {
      T0 = std::clamp(initial->duration(), problem.horizon.min, problem.horizon.max);
    }
  } else {
    alpha0 = fit_control_points(problem, knots, path, T0);
  }
  const FlatTrajectory guess(knots, alpha0, problem.t0, problem.t0 + T0);
  std::vector<ConstraintSite> sites = initial_sites(problem, families, taus, guess, options);
  if (initial != nullptr) {
    // the previous plan's rows (replanning), at the same normalized times
    const double T_previous = initial->duration();
    for (const PlanRowSite& row : options.initial_rows) {
      const double tau = 2.0 * (row.time - initial->t0()) / T_previous - 1.0;
      if (row.family >= 0 && static_cast<std::size_t>(row.family) < families.size() &&
          !families[static_cast<std::size_t>(row.family)].on_control_points &&
          std::isfinite(tau) && tau >= -1.0 && tau <= 1.0) {
        sites.push_back({row.family, tau});
      }
    }
  }
  out.nlp = std::make_unique<FlatPlanningNlp>(problem, sites, options.nlp);
  out.nlp->set_initial_point(out.nlp->pack(alpha0, T0));
  out.setup_seconds += seconds_since(t_setup);

  nlp::WarmStart warm;
  bool have_warm = false;
  for (int round = 0;; ++round) {
    nlp::SolveResult result = solve(*out.nlp, problem.solver, have_warm ? &warm : nullptr);
    ++out.solves;
    out.iterations += result.iterations;
    out.solve_seconds += result.seconds;
    if (options.log) {
      options.log(label + " solve " + std::to_string(out.solves) + ": " + result.message + ", " +
                  std::to_string(result.iterations) + " iterations, " +
                  std::to_string(out.nlp->num_variables()) + " variables, " +
                  std::to_string(out.nlp->num_constraints()) + " constraints");
    }
    if (!nlp::succeeded(result.status)) {
      if (out.converged) {
        out.note = "refinement re-solve failed (" + result.message + ")";
        out.nlp = std::move(out.previous_nlp);  // the NLP the kept solution belongs to
        if (options.report_clearance) {
          add_obstacle_clearance(problem, out.nlp->trajectory(out.solve.x), grid,
                                 &out.check.report);
        }
      } else {
        out.solve = result;
      }
      return out;
    }
    t_setup = std::chrono::steady_clock::now();
    out.converged = true;
    out.solve = result;
    const FlatTrajectory trajectory = out.nlp->trajectory(result.x);
    out.check =
        check_dense_grid(problem, families, trajectory, grid, problem.verify.tolerance, false);
    out.verified = out.check.report.passed;
    if (out.verified || !problem.verify.refine || round >= problem.verify.max_refinements) {
      // the clearance (exact distances) only for the plan that is returned, on the path the
      // check evaluated (the same positions bit for bit)
      if (options.report_clearance) {
        add_obstacle_clearance(problem, PiecewisePolynomialJet(trajectory), grid,
                               out.check.positions, &out.check.report);
      }
      out.setup_seconds += seconds_since(t_setup);
      if (!out.verified && problem.verify.refine) {
        out.note = "not verified after " + std::to_string(round) + " refinements";
      }
      return out;
    }
    // refine: add rows at the violation peaks, and (when screening) rows the trajectory now
    // comes near
    std::vector<ConstraintSite> next = out.nlp->sites();
    const std::vector<ConstraintSite> screened =
        initial_sites(problem, families, taus, trajectory, options);
    next.insert(next.end(), screened.begin(), screened.end());
    for (std::size_t f = 0; f < families.size(); ++f) {
      for (double tau : out.check.violation_peaks[f]) next.push_back({static_cast<int>(f), tau});
      if (options.refinement == RefinementPoints::kViolatedGridPoints) {
        // obstacles: every violated point (their violations slide along flat faces otherwise);
        // smooth bounds: a thinned stretch
        const bool obstacle = families[f].kind == ConstraintFamilyKind::kObstacle;
        const int stride = obstacle ? options.obstacle_refinement_stride
                                    : (options.refinement_stride > 0
                                           ? options.refinement_stride
                                           : std::max(1, problem.verify.points_per_interval / 10));
        // every stride-th point of each run of consecutive violated grid points
        int previous = -2, in_run = 0;
        for (double tau : out.check.violated[f]) {
          const int g =
              static_cast<int>(std::lower_bound(grid.begin(), grid.end(), tau) - grid.begin());
          in_run = (g == previous + 1) ? in_run + 1 : 0;
          previous = g;
          if (in_run % stride == 0) next.push_back({static_cast<int>(f), tau});
        }
      }
    }
    auto refined = std::make_unique<FlatPlanningNlp>(problem, next, options.nlp);
    warm = warm_start_for(*out.nlp, result, *refined);
    if (!options.warm_start_multipliers) {
      warm.constraint_multipliers.resize(0);
      warm.lower_bound_multipliers.resize(0);
      warm.upper_bound_multipliers.resize(0);
    }
    have_warm = true;
    refined->set_initial_point(result.x);
    out.previous_nlp = std::move(out.nlp);
    out.nlp = std::move(refined);
    ++out.refinements;
    out.setup_seconds += seconds_since(t_setup);
  }
}

}  // namespace detail

/// Plans `problem` (docs/planner.md). See PlanResult for what comes back.
FLATQUAD_HEAVY_INLINE PlanResult plan(const PlanningProblem& problem,
                                      const PlannerOptions& options = {});

#if FLATQUAD_DEFINE_HEAVY
FLATQUAD_HEAVY_INLINE PlanResult plan(const PlanningProblem& problem, const PlannerOptions& options) {
  PlanResult result;
  const auto t_start = std::chrono::steady_clock::now();
  result.method = problem.method == PlanningMethod::kFlat ? "flat" : "full_collocation";
  try {
    validate_planning_problem(problem);
  } catch (const Error& e) {
    result.status = PlanStatus::kInvalidProblem;
    result.message = e.what();
    return result;
  }
  if (problem.method == PlanningMethod::kFullCollocation) {
    // the full-state collocation baseline (docs/full-collocation.md)
    return plan_full_collocation(problem, options.log);
  }
  try {
    const std::vector<ConstraintFamily> families = constraint_families(problem);
    const Eigen::VectorXd tau_points =
        collocation_points(problem.collocation.points, problem.collocation.nodes);
    const std::vector<double> taus(tau_points.data(), tau_points.data() + tau_points.size());
    const std::vector<double> grid = dense_grid(taus, problem.verify.points_per_interval);

    // starts: the default guess, then the detours
    std::vector<std::pair<std::string, GuessPath>> starts;
    const FlatTrajectory* initial = nullptr;
    if (options.initial_trajectory.has_value()) {
      const KnotVector& kv = options.initial_trajectory->knots();
      if (kv.intervals() == problem.spline.intervals && kv.order() == problem.spline.order &&
          kv.smoothness() == problem.spline.smoothness) {
        initial = &*options.initial_trajectory;
      } else if (options.log) {
        options.log("initial trajectory ignored: its spline differs from the problem's");
      }
    }
    if (initial != nullptr) {
      starts.emplace_back("previous plan", straight_line_path(problem));
    } else if (problem.initial_guess.kind == InitialGuessKind::kWaypoints) {
      starts.emplace_back("waypoints", polyline_path(problem, problem.initial_guess.waypoints));
    } else {
      starts.emplace_back("straight line", straight_line_path(problem));
    }
    const auto detours = detour_waypoint_sets(problem, problem.initial_guess.multi_start);
    for (std::size_t i = 0; i < detours.size(); ++i) {
      starts.emplace_back("detour " + std::to_string(i + 1), polyline_path(problem, detours[i]));
    }
    result.setup_seconds = detail::seconds_since(t_start);

    std::vector<detail::StartOutcome> outcomes;
    for (std::size_t k = 0; k < starts.size(); ++k) {
      outcomes.push_back(detail::run_start(problem, families, taus, grid, starts[k].second, options,
                                           starts[k].first, k == 0 ? initial : nullptr));
      const detail::StartOutcome& o = outcomes.back();
      result.solves += o.solves;
      result.total_iterations += o.iterations;
      result.setup_seconds += o.setup_seconds;
      result.solve_seconds += o.solve_seconds;
    }
    // best: verified with the lowest objective, else converged with the smallest violation,
    // else the first failure
    const detail::StartOutcome* best = nullptr;
    auto rank = [](const detail::StartOutcome& o) {
      return o.verified ? 0 : (o.converged ? 1 : 2);
    };
    for (const detail::StartOutcome& o : outcomes) {
      if (best == nullptr || rank(o) < rank(*best)) {
        best = &o;
      } else if (rank(o) == rank(*best)) {
        if (rank(o) == 0 && o.solve.objective < best->solve.objective) best = &o;
        if (rank(o) == 1 && o.check.report.worst.violation < best->check.report.worst.violation) {
          best = &o;
        }
      }
    }
    const detail::StartOutcome& b = *best;
    result.solve = b.solve;
    result.num_variables = b.nlp->num_variables();
    result.num_constraints = b.nlp->num_constraints();
    result.objective = b.solve.objective;
    result.horizon = b.solve.x.size() == b.nlp->num_variables() ? b.nlp->horizon(b.solve.x)
                                                                : problem.horizon.duration;
    {
      std::vector<double> all_tau = taus;
      for (const ConstraintSite& s : b.nlp->sites()) all_tau.push_back(s.tau);
      std::sort(all_tau.begin(), all_tau.end());
      all_tau.erase(std::unique(all_tau.begin(), all_tau.end()), all_tau.end());
      for (double tau : all_tau) {
        result.collocation_times.push_back(problem.t0 + 0.5 * (tau + 1.0) * result.horizon);
      }
    }
    for (const ConstraintSite& s : b.nlp->sites()) {
      result.row_sites.push_back({s.family, problem.t0 + 0.5 * (s.tau + 1.0) * result.horizon});
    }
    if (b.solve.x.size() == b.nlp->num_variables())
      result.trajectory = b.nlp->trajectory(b.solve.x);
    const std::string starts_note =
        starts.size() > 1 ? " (best of " + std::to_string(starts.size()) + " starts)" : "";
    if (!b.converged && b.solve.status == nlp::SolveStatus::kInvalidProblem) {
      result.status = PlanStatus::kInvalidProblem;  // e.g. an unknown solver name
      result.has_trajectory = false;
      result.message = b.solve.message;
    } else if (!b.converged) {
      result.status = PlanStatus::kSolverFailed;
      result.has_trajectory = false;
      result.message = "solver failed: " + b.solve.message + starts_note;
    } else {
      result.verification = b.check.report;
      const std::string refinements =
          b.refinements > 0 ? ", " + std::to_string(b.refinements) + " refinement(s)" : "";
      if (b.verified) {
        result.status = PlanStatus::kVerified;
        result.has_trajectory = true;
        result.message = "verified on " + std::to_string(b.check.report.grid_points) +
                         " dense-grid points" + refinements + "; " + b.solve.message + starts_note;
      } else {
        const bool warn = problem.verify.on_violation == OnViolation::kWarn;
        result.status = warn ? PlanStatus::kUnverified : PlanStatus::kVerificationFailed;
        result.has_trajectory = warn;
        result.message =
            std::string(warn ? "UNVERIFIED (on_violation: warn): " : "dense-grid check failed: ") +
            detail::format_violation(b.check.report.worst) + refinements +
            (b.note.empty() ? "" : "; " + b.note) + starts_note;
      }
    }
    if (result.has_trajectory) {
      const FlatTrajectory trajectory = result.trajectory;
      result.sample = [trajectory](double t) { return trajectory.jet<4>(t); };
    }
  } catch (const Error& e) {
    result.status = PlanStatus::kInvalidProblem;
    result.has_trajectory = false;
    result.message = e.what();
  } catch (const std::exception& e) {
    result.status = PlanStatus::kSolverFailed;
    result.has_trajectory = false;
    result.message = std::string("planner: ") + e.what();
  }
  return result;
}
#endif  // FLATQUAD_DEFINE_HEAVY

}  // namespace flatquad

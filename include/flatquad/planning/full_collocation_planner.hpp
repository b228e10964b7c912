// plan_full_collocation(): the planner for PlanningMethod::kFullCollocation, the conventional
// full-state collocation baseline (planning/full_collocation_nlp.hpp, docs/full-collocation.md).
//
// It follows the flat planner (planning/planner.hpp) step by step so the two can be compared
// side by side:
//   - the same starts: the straight line (or the user's waypoints) and the multi-start detours of
//     planning/initial_guess.hpp, fitted to the same B-spline as the flat planner and mapped to
//     node states and inputs through the exact flatness map, so both methods start from the same
//     trajectory;
//   - the same backends through solvers/solve.hpp (problem.solver.name: ipopt or nlopt);
//   - the same dense-grid verification: every inequality family of planning/constraint_set.hpp
//     evaluated on the jets of the interpolated trajectory (eq. (FC9)) at the grid of
//     planning/verification.hpp built on the CGL nodes, reported in the same VerificationReport;
//   - the same refinement: where an obstacle or the position box is violated between nodes, a
//     constraint on the interpolated position is added at the peaks of the violation and at a few
//     points spread over each violated stretch of the dense grid (eq. (FC10); each such row
//     couples every node, so a stretch gets a few rows, not one per violated grid point as the
//     flat planner's default does) and the NLP is re-solved, warm-started from the previous
//     solution (same variables), up to verify.max_refinements times.
//     Violations of the other families (lift, attitude, rates, inputs) between nodes are
//     reported, not refined (the baseline imposes them at the nodes only).
// Never throws: an invalid problem comes back as PlanStatus::kInvalidProblem with the reason.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "flatquad/core/compilation.hpp"
#include "flatquad/core/error.hpp"
#include "flatquad/geometry/distance.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"
#include "flatquad/planning/full_collocation_nlp.hpp"
#include "flatquad/planning/full_collocation_trajectory.hpp"
#include "flatquad/planning/initial_guess.hpp"
#include "flatquad/planning/plan_result.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/planning/point_functions.hpp"
#include "flatquad/planning/verification.hpp"
#include "flatquad/solvers/solve.hpp"
#include "flatquad/spline/chebyshev.hpp"
#include "flatquad/spline/knot_vector.hpp"

namespace flatquad {

namespace detail {

/// Dense-grid check of a full-collocation trajectory: the families of constraint_set.hpp on the
/// jets of eq. (FC9) at the normalized times `grid`, reported like check_dense_grid() of
/// verification.hpp (worst per family with its time, obstacle depth in metres, violated grid
/// points for refinement, clearance to the nominal obstacle surfaces).
inline DenseCheck check_full_collocation_grid(const PlanningProblem& problem,
                                              const std::vector<ConstraintFamily>& families,
                                              const FullCollocationTrajectory& trajectory,
                                              const std::vector<double>& grid, double tolerance) {
  const double t0 = trajectory.t0(), T = trajectory.duration();
  auto to_time = [t0, T](double tau) { return t0 + 0.5 * (tau + 1.0) * T; };
  const std::size_t ng = grid.size();
  std::vector<Eigen::Vector3d> position;
  // the families as the flat planner checks them (verification.hpp), on the jets of (FC9)
  DenseCheck out = check_dense_grid_on(
      problem, families,
      [&trajectory, &to_time](double tau, const std::array<int, 3>&) {
        return trajectory.jet(to_time(tau));
      },
      to_time, grid, tolerance, &position);
  VerificationReport& rep = out.report;
  // Clearance to the nominal surfaces: exact distance at the grid point of least distance and
  // its two neighbours, then golden-section search on the interpolant between the neighbours.
  for (std::size_t i = 0; i < problem.obstacles.size(); ++i) {
    const LevelSet level_set(nominal_surface(problem.obstacles[i]));
    const ConstraintSurface& s = level_set.surface();
    std::size_t best_g = 0;
    double best_proxy = std::numeric_limits<double>::infinity();
    for (std::size_t g = 0; g < ng; ++g) {
      const double proxy = level_set.first_order_distance<PowerMethod::kStdPow>(position[g]);
      if (proxy < best_proxy) best_proxy = proxy, best_g = g;
    }
    double lo = grid[best_g == 0 ? 0 : best_g - 1], hi = grid[std::min(ng - 1, best_g + 1)];
    auto distance = [&](double tau) {
      return signed_distance(s, trajectory.jet(to_time(tau)).col(0));
    };
    const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
    double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
    double fa = distance(a), fb = distance(b);
    for (int it = 0; it < 40 && hi - lo > 1e-9; ++it) {
      if (fa < fb) {
        hi = b, b = a, fb = fa, a = hi - golden * (hi - lo), fa = distance(a);
      } else {
        lo = a, a = b, fa = fb, b = lo + golden * (hi - lo), fb = distance(b);
      }
    }
    double best = std::min(fa, fb), best_tau = fa < fb ? a : b;
    const double at_grid = distance(grid[best_g]);
    if (at_grid < best) best = at_grid, best_tau = grid[best_g];
    if (best < rep.min_obstacle_clearance) {
      rep.min_obstacle_clearance = best;
      rep.closest_obstacle = problem.obstacles[i].name.empty() ? "obstacle " + std::to_string(i + 1)
                                                               : problem.obstacles[i].name;
      rep.closest_obstacle_time = to_time(best_tau);
    }
  }
  return out;
}

inline double seconds_between(std::chrono::steady_clock::time_point a,
                              std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// Where to add rows for one family: in every run of consecutive violated grid points, its
/// violation peaks and up to kFullCollocationSitesPerRun points spread evenly over the run
/// (ends included). Each row couples every node, so a run gets a few rows, not one per grid
/// point; peaks alone move from round to round and converge slowly.
inline constexpr int kFullCollocationSitesPerRun = 5;

inline std::vector<double> refinement_taus(const std::vector<double>& violated,
                                           const std::vector<double>& peaks,
                                           const std::vector<double>& grid) {
  std::vector<double> out = peaks;
  std::size_t i = 0;
  while (i < violated.size()) {
    // a run: consecutive grid points
    std::size_t j = i;
    auto grid_index = [&grid](double tau) {
      return static_cast<std::size_t>(std::lower_bound(grid.begin(), grid.end(), tau) -
                                      grid.begin());
    };
    while (j + 1 < violated.size() && grid_index(violated[j + 1]) == grid_index(violated[j]) + 1)
      ++j;
    const std::size_t length = j - i + 1;
    const std::size_t count = std::min<std::size_t>(length, kFullCollocationSitesPerRun);
    for (std::size_t c = 0; c < count; ++c) {
      const std::size_t k = count == 1 ? i : i + c * (length - 1) / (count - 1);
      out.push_back(violated[k]);
    }
    i = j + 1;
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

/// One start of the full-collocation planner, with its refinements.
struct FullCollocationOutcome {
  std::string label;
  std::unique_ptr<FullCollocationNlp> nlp;
  nlp::SolveResult solve;
  DenseCheck check;
  bool converged = false;
  bool verified = false;
  int solves = 0, iterations = 0, refinements = 0;
  double setup_seconds = 0.0, solve_seconds = 0.0;
  std::string note;
};

inline FullCollocationOutcome run_full_collocation_start(
    const PlanningProblem& problem, const std::vector<ConstraintFamily>& families,
    const std::vector<double>& grid, const GuessPath& path, const std::string& label,
    const std::function<void(const std::string&)>& log) {
  using Clock = std::chrono::steady_clock;
  FullCollocationOutcome out;
  out.label = label;
  auto t = Clock::now();
  out.nlp = std::make_unique<FullCollocationNlp>(problem);
  // The flat planner's guess for this path (same spline, same fit), mapped to nodes.
  const double T0 = out.nlp->initial_horizon();
  const KnotVector knots = KnotVector::clamped_uniform(
      problem.spline.intervals, problem.spline.order, problem.spline.smoothness);
  const FlatTrajectory guess(knots, fit_control_points(problem, knots, path, T0), problem.t0,
                             problem.t0 + T0);
  out.nlp->set_start_point(
      out.nlp->point_from_jet([&guess](double time) { return guess.jet<4>(time); }, T0));
  out.setup_seconds += seconds_between(t, Clock::now());
  const nlp::WarmStart* warm = nullptr;
  nlp::WarmStart previous;
  for (;;) {
    out.solve = solve(*out.nlp, problem.solver, warm);
    ++out.solves;
    out.iterations += out.solve.iterations;
    out.solve_seconds += out.solve.seconds;
    out.converged = nlp::succeeded(out.solve.status);
    if (log) {
      log("full_collocation " + label + ": solve " + std::to_string(out.solves) + " (" +
          std::to_string(out.nlp->num_variables()) + " variables, " +
          std::to_string(out.nlp->num_constraints()) + " constraints): " + out.solve.message);
    }
    if (!out.converged) return out;
    t = Clock::now();
    out.check = check_full_collocation_grid(problem, families, out.nlp->trajectory(out.solve.x),
                                            grid, problem.verify.tolerance);
    out.verified = out.check.report.passed;
    out.setup_seconds += seconds_between(t, Clock::now());
    if (out.verified || !problem.verify.refine) return out;
    if (out.refinements >= problem.verify.max_refinements) {
      out.note =
          "refinement limit (" + std::to_string(problem.verify.max_refinements) + ") reached";
      return out;
    }
    // New sites where obstacles or the position box are violated between the nodes.
    std::vector<FullCollocationSite> sites = out.nlp->sites();
    const std::size_t before = sites.size();
    bool other_violations = false;
    for (std::size_t f = 0; f < families.size(); ++f) {
      const ConstraintFamily& fam = families[f];
      const bool refinable = fam.kind == ConstraintFamilyKind::kObstacle ||
                             fam.kind == ConstraintFamilyKind::kPosition;
      if (!refinable) {
        other_violations |= !out.check.violated[f].empty();
        continue;
      }
      for (double tau :
           refinement_taus(out.check.violated[f], out.check.violation_peaks[f], grid)) {
        FullCollocationSite site;
        site.tau = tau;
        if (fam.kind == ConstraintFamilyKind::kObstacle) {
          site.obstacle = fam.index;
        } else {
          site.axis = fam.index;
        }
        sites.push_back(site);
      }
    }
    std::sort(sites.begin(), sites.end());
    sites.erase(std::unique(sites.begin(), sites.end()), sites.end());
    if (sites.size() == before) {
      out.note = other_violations
                     ? "violations of families the baseline imposes at its nodes only (not refined)"
                     : "refinement added no new constraint";
      return out;
    }
    t = Clock::now();
    previous.x = out.solve.x;
    warm = &previous;
    out.nlp = std::make_unique<FullCollocationNlp>(problem, 0, std::move(sites));
    ++out.refinements;
    out.setup_seconds += seconds_between(t, Clock::now());
  }
}

inline std::string describe(const ConstraintViolation& v) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, "%s violated by %.3g at t = %.3f s", v.constraint.c_str(),
                v.violation, v.time);
  std::string s = buffer;
  if (v.depth > 0.0) {
    std::snprintf(buffer, sizeof buffer, " (%.3f m deep)", v.depth);
    s += buffer;
  }
  return s;
}

}  // namespace detail

/// Plans `problem` by full-state collocation (see the file comment). `log`, when set, receives
/// one line per solve.
FLATQUAD_HEAVY_INLINE PlanResult plan_full_collocation(
    const PlanningProblem& problem, const std::function<void(const std::string&)>& log = {});

#if FLATQUAD_DEFINE_HEAVY
FLATQUAD_HEAVY_INLINE PlanResult plan_full_collocation(
    const PlanningProblem& problem, const std::function<void(const std::string&)>& log) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  PlanResult result;
  result.method = "full_collocation";
  try {
    const std::vector<ConstraintFamily> families = constraint_families(problem);
    FullCollocationNlp probe(problem);  // validates the problem before any solve
    const Eigen::VectorXd nodes = probe.nodes();
    const std::vector<double> taus(nodes.data(), nodes.data() + nodes.size());
    const std::vector<double> grid = dense_grid(taus, problem.verify.points_per_interval);

    std::vector<std::pair<std::string, GuessPath>> starts;
    if (problem.initial_guess.kind == InitialGuessKind::kWaypoints) {
      starts.emplace_back("waypoints", polyline_path(problem, problem.initial_guess.waypoints));
    } else {
      starts.emplace_back("straight line", straight_line_path(problem));
    }
    const auto detours = detour_waypoint_sets(problem, problem.initial_guess.multi_start);
    for (std::size_t i = 0; i < detours.size(); ++i) {
      starts.emplace_back("detour " + std::to_string(i + 1), polyline_path(problem, detours[i]));
    }
    result.setup_seconds = detail::seconds_between(t_start, Clock::now());

    std::vector<detail::FullCollocationOutcome> outcomes;
    for (const auto& [label, path] : starts) {
      outcomes.push_back(
          detail::run_full_collocation_start(problem, families, grid, path, label, log));
      const detail::FullCollocationOutcome& o = outcomes.back();
      result.solves += o.solves;
      result.total_iterations += o.iterations;
      result.setup_seconds += o.setup_seconds;
      result.solve_seconds += o.solve_seconds;
    }
    // best: verified with the lowest objective, else converged with the smallest violation,
    // else the first failure (the flat planner's rule)
    auto rank = [](const detail::FullCollocationOutcome& o) {
      return o.verified ? 0 : (o.converged ? 1 : 2);
    };
    const detail::FullCollocationOutcome* best = &outcomes.front();
    for (const detail::FullCollocationOutcome& o : outcomes) {
      if (rank(o) < rank(*best)) {
        best = &o;
      } else if (rank(o) == rank(*best)) {
        if (rank(o) == 0 && o.solve.objective < best->solve.objective) best = &o;
        if (rank(o) == 1 && o.check.report.worst.violation < best->check.report.worst.violation) {
          best = &o;
        }
      }
    }
    const detail::FullCollocationOutcome& b = *best;
    const FullCollocationNlp& nlp = *b.nlp;
    result.solve = b.solve;
    result.num_variables = nlp.num_variables();
    result.num_constraints = nlp.num_constraints();
    result.objective = b.solve.objective;
    const bool sized = b.solve.x.size() == nlp.num_variables();
    result.horizon = sized ? nlp.horizon(b.solve.x.data()) : nlp.initial_horizon();
    for (int k = 0; k < nlp.num_nodes(); ++k) {
      result.collocation_times.push_back(nlp.node_time(k, result.horizon));
    }
    const std::string starts_note =
        starts.size() > 1 ? " (best of " + std::to_string(starts.size()) + " starts)" : "";
    const std::string refinements =
        b.refinements > 0 ? ", " + std::to_string(b.refinements) + " refinement(s) with " +
                                std::to_string(nlp.num_site_rows()) + " rows between nodes"
                          : "";
    if (!b.converged) {
      result.status = PlanStatus::kSolverFailed;
      result.has_trajectory = false;
      result.message = "solver failed: " + b.solve.message + starts_note;
    } else {
      result.verification = b.check.report;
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
            detail::describe(b.check.report.worst) + refinements +
            (b.note.empty() ? "" : "; " + b.note) + starts_note;
      }
    }
    if (result.has_trajectory && sized) {
      const FullCollocationTrajectory trajectory = nlp.trajectory(b.solve.x);
      result.sample = [trajectory](double t) { return trajectory.jet(t); };
    } else {
      result.has_trajectory = false;
    }
  } catch (const Error& e) {
    result.status = PlanStatus::kInvalidProblem;
    result.has_trajectory = false;
    result.message = e.what();
  } catch (const std::exception& e) {
    result.status = PlanStatus::kSolverFailed;
    result.has_trajectory = false;
    result.message = std::string("full collocation planner: ") + e.what();
  }
  return result;
}
#endif  // FLATQUAD_DEFINE_HEAVY

}  // namespace flatquad

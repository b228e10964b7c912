// The one planner driver behind plan() (planning/planner.hpp), whatever the method: the starts,
// the refinement loop of each start, the ranking of their outcomes, the result with its message,
// and the timing. The methods plug in as policies (planning/flat/flat_method.hpp,
// planning/full_collocation/full_collocation_method.hpp), each providing
//
//   using Nlp, Trajectory;                     the NLP class and what a solution is
//   problem(), grid()                          the problem, the dense grid (normalized times)
//   accepts_previous(FlatTrajectory)           whether a previous plan can start this method
//   first_nlp(PlanStart)                       the first NLP of a start, with its initial point
//   trajectory(nlp, x)                         the solution x as a trajectory
//   check(trajectory)                          the dense check (detail::DenseCheck), no clearance
//   add_clearance(trajectory, check)           the clearance report, for the plan returned
//   refine(nlp, x, trajectory, check, note)    the next NLP after a failed check, or null with
//                                              the reason in *note
//   matching_rows(from, to)                    for each row of the next NLP, the row of the last
//                                              that imposes the same, or -1 (warm starts)
//   describe(nlp, x or null, result)           horizon, collocation times, row sites
//   refinement_detail(nlp)                     words after "N refinement(s)" in the message
//
// Never throws: an invalid problem comes back as PlanStatus::kInvalidProblem with the reason.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "flatquad/core/error.hpp"
#include "flatquad/nlp/problem.hpp"
#include "flatquad/planning/initial_guess.hpp"
#include "flatquad/planning/plan_result.hpp"
#include "flatquad/planning/planned_trajectory.hpp"
#include "flatquad/planning/planner_options.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/planning/verification.hpp"
#include "flatquad/solvers/solve.hpp"
#include "flatquad/spline/knot_vector.hpp"
#include "flatquad/trajectory/flat_trajectory.hpp"

namespace flatquad::detail {

using PlanClock = std::chrono::steady_clock;

inline double seconds_since(PlanClock::time_point t) {
  return std::chrono::duration<double>(PlanClock::now() - t).count();
}

/// One start of a plan: its label, its guess path and, for the first start of a replan, the
/// previous plan it follows instead.
struct PlanStart {
  std::string label;
  GuessPath path;
  const FlatTrajectory* previous = nullptr;
  /// The obstacle-free optimum (InitialGuessKind::kObstacleFree) instead of a fit to `path`
  /// (which then holds the straight line).
  bool obstacle_free = false;
};

/// The control points a start begins from (without a previous plan): the obstacle-free optimum
/// or the least-squares fit to the start's path, for horizon `duration`.
inline std::array<Eigen::VectorXd, 3> start_control_points(const PlanningProblem& problem,
                                                           const KnotVector& knots,
                                                           const PlanStart& start,
                                                           double duration) {
  if (start.obstacle_free) {
    return obstacle_free_control_points(problem, knots, duration,
                                        obstacle_free_derivative_order(problem));
  }
  return fit_control_points(problem, knots, start.path, duration);
}

/// The starts: the previous plan (when the method accepts it), else the user's waypoints or the
/// straight line; then the multi-start detours.
template <class Method>
std::vector<PlanStart> plan_starts(const Method& method, const PlanningProblem& problem,
                                   const PlannerOptions& options) {
  std::vector<PlanStart> starts;
  const FlatTrajectory* previous = nullptr;
  if (options.initial_trajectory.has_value()) {
    if (method.accepts_previous(*options.initial_trajectory)) {
      previous = &*options.initial_trajectory;
    } else if (options.log) {
      options.log("initial trajectory ignored: its spline differs from the problem's");
    }
  }
  if (previous != nullptr) {
    starts.push_back({"previous plan", straight_line_path(problem), previous});
  } else if (problem.initial_guess.kind == InitialGuessKind::kWaypoints) {
    starts.push_back({"waypoints", polyline_path(problem, problem.initial_guess.waypoints)});
  } else if (problem.initial_guess.kind == InitialGuessKind::kObstacleFree) {
    starts.push_back({"obstacle-free optimum", straight_line_path(problem), nullptr, true});
  } else {
    starts.push_back({"straight line", straight_line_path(problem)});
  }
  const auto detours = detour_waypoint_sets(problem, problem.initial_guess.multi_start);
  for (std::size_t i = 0; i < detours.size(); ++i) {
    starts.push_back({"detour " + std::to_string(i + 1), polyline_path(problem, detours[i])});
  }
  return starts;
}

/// The warm start of the NLP `to` from the solution `result` of `from`: x, the bound
/// multipliers, and the multipliers of the rows both impose (Method::matching_rows).
template <class Method, class Nlp>
nlp::WarmStart warm_start(const Method& method, const Nlp& from, const nlp::SolveResult& result,
                          const Nlp& to) {
  nlp::WarmStart w;
  w.x = result.x;
  if (result.multipliers.size() != from.num_constraints() ||
      result.lower_bound_multipliers.size() != from.num_variables()) {
    return w;
  }
  const std::vector<int> rows = method.matching_rows(from, to);
  w.constraint_multipliers = Eigen::VectorXd::Zero(to.num_constraints());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i] >= 0) {
      w.constraint_multipliers[static_cast<Eigen::Index>(i)] = result.multipliers[rows[i]];
    }
  }
  w.lower_bound_multipliers = result.lower_bound_multipliers;
  w.upper_bound_multipliers = result.upper_bound_multipliers;
  return w;
}

/// One start with its refinements.
template <class Nlp>
struct StartOutcome {
  bool converged = false;
  bool verified = false;
  nlp::SolveResult solve;
  DenseCheck check;
  std::unique_ptr<Nlp> nlp;
  std::unique_ptr<Nlp> previous_nlp;  ///< the NLP `solve` belongs to after a failed re-solve
  int solves = 0;
  int iterations = 0;
  int refinements = 0;
  bool abandoned = false;  ///< stopped above the best verified plan (abandon_start_margin)
  double setup_seconds = 0.0;
  double solve_seconds = 0.0;
  std::string note;  ///< what happened beyond the last solve's words
};

/// Solves a start and refines it until its dense check holds, refinement is off or exhausted,
/// a re-solve fails (the last converged solution is kept), or an unverified solve ends above
/// `abandon_above` (the start is abandoned: refinement would only raise its objective).
template <class Method>
StartOutcome<typename Method::Nlp> run_start(const Method& method, const PlanStart& start,
                                             const PlannerOptions& options,
                                             double abandon_above = nlp::kInfinity) {
  using Nlp = typename Method::Nlp;
  const PlanningProblem& problem = method.problem();
  StartOutcome<Nlp> out;
  auto t_setup = PlanClock::now();
  out.nlp = method.first_nlp(start);
  out.setup_seconds += seconds_since(t_setup);
  nlp::WarmStart warm;
  bool have_warm = false;
  for (int round = 0;; ++round) {
    nlp::SolveResult result = solve(*out.nlp, problem.solver, have_warm ? &warm : nullptr);
    ++out.solves;
    out.iterations += result.iterations;
    out.solve_seconds += result.seconds;
    // One log line per solve; a converged one says what the dense check found, so that a
    // refinement that does not converge shows where each round's violation went.
    const auto log_solve = [&](const std::string& after) {
      if (!options.log) return;
      options.log(start.label + " solve " + std::to_string(out.solves) + ": " + result.message +
                  ", " + std::to_string(result.iterations) + " iterations, " +
                  std::to_string(out.nlp->num_variables()) + " variables, " +
                  std::to_string(out.nlp->num_constraints()) + " constraints" + after);
    };
    if (!nlp::succeeded(result.status)) {
      log_solve("");
      if (out.converged) {
        out.note = "refinement re-solve failed (" + result.message + ")";
        out.nlp = std::move(out.previous_nlp);  // the NLP the kept solution belongs to
        if (options.report_clearance) {
          method.add_clearance(method.trajectory(*out.nlp, out.solve.x), &out.check);
        }
      } else {
        out.solve = result;
      }
      return out;
    }
    t_setup = PlanClock::now();
    out.converged = true;
    out.solve = result;
    const typename Method::Trajectory trajectory = method.trajectory(*out.nlp, result.x);
    out.check = method.check(trajectory);
    out.verified = out.check.report.passed;
    if (options.log) {
      std::ostringstream objective;
      objective << std::setprecision(6) << result.objective;
      log_solve(
          "; objective " + objective.str() + "; dense check " +
          (out.verified ? std::string("passed") : "failed: " + describe(out.check.report.worst)));
    }
    std::unique_ptr<Nlp> refined;
    if (!out.verified && result.objective > abandon_above) {
      out.abandoned = true;
      out.note = "abandoned after " + std::to_string(out.solves) +
                 " solve(s): objective above the best verified start's";
    } else if (!out.verified && problem.verify.refine && round < problem.verify.max_refinements) {
      refined = method.refine(*out.nlp, result.x, trajectory, out.check, &out.note);
    } else if (!out.verified && problem.verify.refine) {
      out.note = "not verified after " + std::to_string(round) + " refinements";
    }
    if (!refined) {
      // the clearance (exact distances) only for the plan that is returned
      if (options.report_clearance) method.add_clearance(trajectory, &out.check);
      out.setup_seconds += seconds_since(t_setup);
      return out;
    }
    warm = warm_start(method, *out.nlp, result, *refined);
    if (!options.warm_start_multipliers) {
      warm.constraint_multipliers.resize(0);
      warm.lower_bound_multipliers.resize(0);
      warm.upper_bound_multipliers.resize(0);
    }
    have_warm = true;
    out.previous_nlp = std::move(out.nlp);
    out.nlp = std::move(refined);
    ++out.refinements;
    out.setup_seconds += seconds_since(t_setup);
  }
}

/// Plans `problem` with `Method` (see the file comment).
template <class Method>
PlanResult run_plan(const PlanningProblem& problem, const PlannerOptions& options) {
  using Outcome = StartOutcome<typename Method::Nlp>;
  PlanResult result;
  const auto t_start = PlanClock::now();
  result.method = problem.method;
  try {
    const Method method(problem, options);
    const std::vector<PlanStart> starts = plan_starts(method, problem, options);
    result.setup_seconds = seconds_since(t_start);

    std::vector<Outcome> outcomes;
    double best_verified = nlp::kInfinity;
    for (const PlanStart& start : starts) {
      const double abandon_above =
          best_verified < nlp::kInfinity && options.abandon_start_margin < nlp::kInfinity
              ? best_verified + options.abandon_start_margin * std::abs(best_verified)
              : nlp::kInfinity;
      outcomes.push_back(run_start(method, start, options, abandon_above));
      const Outcome& o = outcomes.back();
      if (o.verified) best_verified = std::min(best_verified, o.solve.objective);
      if (o.abandoned) ++result.starts_abandoned;
      result.solves += o.solves;
      result.total_iterations += o.iterations;
      result.setup_seconds += o.setup_seconds;
      result.solve_seconds += o.solve_seconds;
    }
    // best: verified with the lowest objective, else converged with the smallest violation,
    // else the first failure
    const Outcome* best = nullptr;
    auto rank = [](const Outcome& o) { return o.verified ? 0 : (o.converged ? 1 : 2); };
    for (const Outcome& o : outcomes) {
      if (best == nullptr || rank(o) < rank(*best)) {
        best = &o;
      } else if (rank(o) == rank(*best)) {
        if (rank(o) == 0 && o.solve.objective < best->solve.objective) best = &o;
        if (rank(o) == 1 && o.check.report.worst.violation < best->check.report.worst.violation) {
          best = &o;
        }
      }
    }
    const Outcome& b = *best;
    result.solve = b.solve;
    result.num_variables = b.nlp->num_variables();
    result.num_constraints = b.nlp->num_constraints();
    result.objective = b.solve.objective;
    const bool sized = b.solve.x.size() == b.nlp->num_variables();
    method.describe(*b.nlp, sized ? &b.solve.x : nullptr, &result);
    const std::string abandoned_note =
        result.starts_abandoned > 0 ? ", " + std::to_string(result.starts_abandoned) + " abandoned"
                                    : "";
    const std::string starts_note =
        starts.size() > 1
            ? " (best of " + std::to_string(starts.size()) + " starts" + abandoned_note + ")"
            : "";
    if (!b.converged && b.solve.status == nlp::SolveStatus::kInvalidProblem) {
      result.status = PlanStatus::kInvalidProblem;  // e.g. an unknown solver name
      result.message = b.solve.message;
    } else if (!b.converged) {
      result.status = PlanStatus::kSolverFailed;
      result.message = "solver failed: " + b.solve.message + starts_note;
    } else {
      result.verification = b.check.report;
      const std::string refinements = b.refinements > 0
                                          ? ", " + std::to_string(b.refinements) +
                                                " refinement(s)" + method.refinement_detail(*b.nlp)
                                          : "";
      if (b.verified) {
        result.status = PlanStatus::kVerified;
        result.message = "verified on " + std::to_string(b.check.report.grid_points) +
                         " dense-grid points" + refinements + "; " + b.solve.message + starts_note;
      } else {
        const bool warn = problem.verify.on_violation == OnViolation::kWarn;
        result.status = warn ? PlanStatus::kUnverified : PlanStatus::kVerificationFailed;
        result.message =
            std::string(warn ? "UNVERIFIED (on_violation: warn): " : "dense-grid check failed: ") +
            describe(b.check.report.worst) + refinements + (b.note.empty() ? "" : "; " + b.note) +
            starts_note;
      }
    }
    if (sized) {
      PlannedTrajectory trajectory(method.trajectory(*b.nlp, b.solve.x));
      const bool usable =
          result.status == PlanStatus::kVerified || result.status == PlanStatus::kUnverified;
      (usable ? result.trajectory : result.last_iterate) = std::move(trajectory);
    }
  } catch (const Error& e) {
    result.status = PlanStatus::kInvalidProblem;
    result.trajectory = PlannedTrajectory();
    result.message = e.what();
  } catch (const std::exception& e) {
    result.status = PlanStatus::kSolverFailed;
    result.trajectory = PlannedTrajectory();
    result.message = std::string("planner: ") + e.what();
  }
  return result;
}

}  // namespace flatquad::detail

// The flat method as a policy of the planner driver (planning/detail/plan_driver.hpp): the
// paper's B-spline flat outputs with constraints at collocation points (flat_planning_nlp.hpp).
//
// Rows: every family at every collocation point, screened against the current trajectory
// (PlannerOptions::obstacle_screening_distance, screen_lift), plus a previous plan's rows when
// replanning; refinement adds rows where the dense check finds violations (every
// obstacle_refinement_stride-th violated grid point of an obstacle, every refinement_stride-th of
// a smooth bound, and every violation peak), re-screens against the new solution, and re-solves
// warm-started.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flatquad/geometry/distance.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/planning/clearance.hpp"
#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/planning/detail/plan_driver.hpp"  // the policy interface and its types
#include "flatquad/planning/flat/flat_planning_nlp.hpp"
#include "flatquad/spline/collocation.hpp"
#include "flatquad/spline/knot_vector.hpp"
#include "flatquad/trajectory/piecewise_polynomial_jet.hpp"

namespace flatquad::detail {

class FlatMethod {
 public:
  using Nlp = FlatPlanningNlp;
  using Trajectory = FlatTrajectory;

  FlatMethod(const PlanningProblem& problem, const PlannerOptions& options)
      : problem_(problem), options_(options), families_(constraint_families(problem)) {
    const Eigen::VectorXd tau_points =
        collocation_points(problem.collocation.points, problem.collocation.nodes);
    taus_.assign(tau_points.data(), tau_points.data() + tau_points.size());
    grid_ = dense_grid(taus_, problem.verify.points_per_interval);
  }

  const PlanningProblem& problem() const { return problem_; }
  const std::vector<double>& grid() const { return grid_; }

  /// A previous plan starts the flat method when its spline is the problem's.
  bool accepts_previous(const FlatTrajectory& previous) const {
    const KnotVector& kv = previous.knots();
    return kv.intervals() == problem_.spline.intervals && kv.order() == problem_.spline.order &&
           kv.smoothness() == problem_.spline.smoothness;
  }

  std::unique_ptr<Nlp> first_nlp(const PlanStart& start) const {
    const KnotVector knots = KnotVector::clamped_uniform(
        problem_.spline.intervals, problem_.spline.order, problem_.spline.smoothness);
    double T0 = problem_.horizon.duration;
    std::array<Eigen::VectorXd, 3> alpha0;
    const FlatTrajectory* previous = start.previous;
    if (previous != nullptr) {
      // a previous plan with the same spline: its control points (and horizon) as they are
      for (int a = 0; a < 3; ++a) alpha0[static_cast<std::size_t>(a)] = previous->control_points(a);
      if (problem_.horizon.free) {
        T0 = std::clamp(previous->duration(), problem_.horizon.min, problem_.horizon.max);
      }
    } else {
      alpha0 = start_control_points(problem_, knots, start, T0);
    }
    const FlatTrajectory guess(knots, alpha0, problem_.t0, problem_.t0 + T0);
    std::vector<ConstraintSite> sites = screened_sites(guess);
    if (previous != nullptr) {
      // the previous plan's rows (replanning), at the same normalized times
      const double T_previous = previous->duration();
      for (const PlanRowSite& row : options_.initial_rows) {
        const double tau = 2.0 * (row.time - previous->t0()) / T_previous - 1.0;
        if (row.family >= 0 && static_cast<std::size_t>(row.family) < families_.size() &&
            !families_[static_cast<std::size_t>(row.family)].on_control_points &&
            std::isfinite(tau) && tau >= -1.0 && tau <= 1.0) {
          sites.push_back({row.family, tau});
        }
      }
    }
    if (options_.predict_rows) {
      // the rows refinement would add for the guess, from the first solve on
      const DenseCheck guess_check = check(guess);
      if (!guess_check.report.passed) add_violation_sites(guess_check, &sites);
    }
    auto nlp = std::make_unique<Nlp>(problem_, sites, options_.nlp);
    nlp->set_initial_point(nlp->pack(alpha0, T0));
    return nlp;
  }

  Trajectory trajectory(const Nlp& nlp, const Eigen::VectorXd& x) const {
    return nlp.trajectory(x);
  }

  DenseCheck check(const Trajectory& trajectory) const {
    return check_dense_grid(problem_, families_, trajectory, grid_, problem_.verify.tolerance,
                            false);
  }

  /// The clearance on the path the check evaluated (the same positions bit for bit).
  void add_clearance(const Trajectory& trajectory, DenseCheck* check) const {
    add_obstacle_clearance(problem_, PiecewisePolynomialJet(trajectory), grid_, check->positions,
                           &check->report);
  }

  /// Rows at the violation peaks and along the violated stretches, and (when screening) the
  /// rows the trajectory now comes near.
  std::unique_ptr<Nlp> refine(const Nlp& nlp, const Eigen::VectorXd& x,
                              const Trajectory& trajectory, const DenseCheck& check,
                              std::string* /*note*/) const {
    std::vector<ConstraintSite> next = nlp.sites();
    const std::vector<ConstraintSite> screened = screened_sites(trajectory);
    next.insert(next.end(), screened.begin(), screened.end());
    add_violation_sites(check, &next);
    if (options_.obstacle_refinement_window > 0.0) add_window_sites(trajectory, check, &next);
    auto refined = std::make_unique<Nlp>(problem_, next, options_.nlp);
    refined->set_initial_point(x);
    return refined;
  }

  /// The sites refinement adds for a failed dense check: every violation peak and, with
  /// kViolatedGridPoints, points along each violated stretch.
  void add_violation_sites(const DenseCheck& check, std::vector<ConstraintSite>* next) const {
    for (std::size_t f = 0; f < families_.size(); ++f) {
      for (double tau : check.violation_peaks[f]) next->push_back({static_cast<int>(f), tau});
      if (options_.refinement == RefinementPoints::kViolatedGridPoints) {
        // obstacles: every violated point (their violations slide along flat faces otherwise);
        // smooth bounds: a thinned stretch
        const bool obstacle = families_[f].kind == ConstraintFamilyKind::kObstacle;
        const int stride = obstacle ? options_.obstacle_refinement_stride
                                    : (options_.refinement_stride > 0
                                           ? options_.refinement_stride
                                           : std::max(1, problem_.verify.points_per_interval / 10));
        for_each_stride_point(check.violated[f], grid_, stride, [&](double tau) {
          next->push_back({static_cast<int>(f), tau});
        });
      }
    }
  }

  /// PlannerOptions::obstacle_refinement_window: rows of each violated obstacle at every
  /// (points_per_interval / 10)-th grid point of each stretch where the path is within the
  /// window of the obstacle's margin surface (exact signed distance, geometry/distance.hpp), and
  /// at every grid point where it is within 1 cm of it.
  void add_window_sites(const Trajectory& trajectory, const DenseCheck& check,
                        std::vector<ConstraintSite>* next) const {
    constexpr double kActiveArc = 0.01;  // [m]
    const int stride = std::max(1, problem_.verify.points_per_interval / 10);
    const double t0 = trajectory.t0(), duration = trajectory.duration();
    for (std::size_t f = 0; f < families_.size(); ++f) {
      const ConstraintFamily& fam = families_[f];
      if (fam.kind != ConstraintFamilyKind::kObstacle || check.violated[f].empty()) continue;
      const Superellipsoid* ob =
          fam.index >= 0 && static_cast<std::size_t>(fam.index) < problem_.obstacles.size()
              ? &problem_.obstacles[static_cast<std::size_t>(fam.index)]
              : nullptr;
      const detail::DenseObstacle dense(fam.function, ob != nullptr && ob->moving() ? ob : nullptr);
      int in_run = -1;
      for (std::size_t g = 0; g < grid_.size() && g < check.positions.size(); ++g) {
        const double t = t0 + 0.5 * (grid_[g] + 1.0) * duration;
        const double d =
            signed_distance(dense.level_set.surface(), dense.relative(check.positions[g], t));
        if (!(d < options_.obstacle_refinement_window)) {
          in_run = -1;
          continue;
        }
        // Where the path touches the margin surface (an active arc: within 1 cm), a row at
        // every grid point: the plan dips between rows there by its curvature times the
        // spacing squared, which the dense check would find in the next round.
        ++in_run;
        if (d < kActiveArc || in_run % stride == 0)
          next->push_back({static_cast<int>(f), grid_[g]});
      }
    }
  }

  /// For each row of `to`, the row of `from` that imposes the same (boundary rows by position,
  /// inequality rows by site), or -1.
  std::vector<int> matching_rows(const Nlp& from, const Nlp& to) const {
    std::vector<int> rows(static_cast<std::size_t>(to.num_constraints()), -1);
    for (int i = 0; i < to.num_boundary_rows() && i < from.num_boundary_rows(); ++i) {
      rows[static_cast<std::size_t>(i)] = i;
    }
    std::map<ConstraintSite, int> old_rows;
    for (std::size_t k = 0; k < from.sites().size(); ++k) {
      old_rows[from.sites()[k]] = from.row_of_site(static_cast<int>(k));
    }
    for (std::size_t k = 0; k < to.sites().size(); ++k) {
      const auto it = old_rows.find(to.sites()[k]);
      if (it != old_rows.end()) {
        rows[static_cast<std::size_t>(to.row_of_site(static_cast<int>(k)))] = it->second;
      }
    }
    return rows;
  }

  /// Horizon, the final collocation points (initial ones and every row's time) and row sites.
  void describe(const Nlp& nlp, const Eigen::VectorXd* x, PlanResult* result) const {
    result->horizon = x != nullptr ? nlp.horizon(*x) : problem_.horizon.duration;
    std::vector<double> all_tau = taus_;
    for (const ConstraintSite& s : nlp.sites()) all_tau.push_back(s.tau);
    std::sort(all_tau.begin(), all_tau.end());
    all_tau.erase(std::unique(all_tau.begin(), all_tau.end()), all_tau.end());
    for (double tau : all_tau) {
      result->collocation_times.push_back(problem_.t0 + 0.5 * (tau + 1.0) * result->horizon);
    }
    for (const ConstraintSite& s : nlp.sites()) {
      result->row_sites.push_back({s.family, problem_.t0 + 0.5 * (s.tau + 1.0) * result->horizon});
    }
  }

  std::string refinement_detail(const Nlp& /*nlp*/) const { return ""; }

 private:
  // Constraint sites at the collocation points, screened against `reference` when asked.
  std::vector<ConstraintSite> screened_sites(const FlatTrajectory& reference) const {
    std::vector<ConstraintSite> sites;
    const PiecewisePolynomialJet poly(reference);
    std::vector<FlatJet> jets;
    jets.reserve(taus_.size());
    for (double tau : taus_) jets.push_back(poly.jet_at_tau(tau));
    for (std::size_t f = 0; f < families_.size(); ++f) {
      const ConstraintFamily& fam = families_[f];
      if (fam.on_control_points) continue;
      for (std::size_t k = 0; k < taus_.size(); ++k) {
        if (fam.kind == ConstraintFamilyKind::kObstacle) {
          // a moving obstacle screens where it is at the point's time
          ConstraintSurface surface = fam.function.surface;
          const Superellipsoid& ob = problem_.obstacles[static_cast<std::size_t>(fam.index)];
          if (ob.moving()) {
            surface.center +=
                ob.center_at(reference.t0() + 0.5 * (taus_[k] + 1.0) * reference.duration()) -
                ob.center;
          }
          if (!screening_keeps_obstacle_row(surface, jets[k].col(0), options_)) continue;
        }
        if (fam.kind == ConstraintFamilyKind::kLift &&
            !screening_keeps_lift_row(jets[k](2, 2), fam.lower, problem_.vehicle.gravity,
                                      options_)) {
          continue;
        }
        sites.push_back({static_cast<int>(f), taus_[k]});
      }
    }
    return sites;
  }

  // copies: a method never outlives what it was made from by accident (the driver plans with
  // one method per plan, so the copy is once per plan)
  const PlanningProblem problem_;
  const PlannerOptions options_;
  std::vector<ConstraintFamily> families_;
  std::vector<double> taus_;  ///< the collocation points (normalized time)
  std::vector<double> grid_;  ///< the dense grid (normalized time)
};

}  // namespace flatquad::detail

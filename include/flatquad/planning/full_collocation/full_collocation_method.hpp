// The full-state collocation baseline as a policy of the planner driver
// (planning/detail/plan_driver.hpp, docs/full-collocation.md).
//
// It starts like the flat method, from the same guesses fitted to the same B-spline and mapped
// to node states and inputs through the exact flatness map, and is verified on the same dense
// grid built on its CGL nodes. Refinement adds constraints on the interpolated position (FC10)
// where an obstacle or the position box is violated between nodes: at the violation peaks and at
// up to kSitesPerRun points spread over each violated stretch (each such row couples every
// node, so a stretch gets a few rows, not one per violated grid point); with screening it also
// adds the node rows the new solution comes near. Violations of the other families (lift,
// attitude, rates, inputs) between nodes are reported, not refined: the baseline imposes them
// at its nodes only.
//
// Options: screening, report_clearance, warm_start_multipliers, initial_trajectory, log and
// refinement = kPeaks apply; nlp, refinement_stride, obstacle_refinement_stride,
// obstacle_refinement_window and
// initial_rows are the flat method's and refused (Error naming the field) unless at their
// defaults.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Core>

#include "flatquad/flatness/flat_jet.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/planning/clearance.hpp"
#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/planning/detail/plan_driver.hpp"  // the policy interface and its types
#include "flatquad/planning/full_collocation/full_collocation_nlp.hpp"
#include "flatquad/spline/knot_vector.hpp"

namespace flatquad::detail {

class FullCollocationMethod {
 public:
  using Nlp = FullCollocationNlp;
  using Trajectory = FullCollocationTrajectory;

  /// Points per violated stretch of the dense grid that refinement adds (ends included).
  static constexpr int kSitesPerRun = 5;

  FullCollocationMethod(const PlanningProblem& problem, const PlannerOptions& options)
      : problem_(problem), options_(options), families_(constraint_families(problem)) {
    const FullCollocationModel probe(problem);  // validates the problem before any solve
    refuse_flat_options(options);
    const Eigen::VectorXd& nodes = probe.nodes();
    taus_.assign(nodes.data(), nodes.data() + nodes.size());
    grid_ = dense_grid(taus_, problem.verify.points_per_interval);
    initial_horizon_ = probe.initial_horizon();
  }

  const PlanningProblem& problem() const { return problem_; }
  const std::vector<double>& grid() const { return grid_; }

  /// Any previous plan can start full collocation: its jets are mapped to the nodes.
  bool accepts_previous(const FlatTrajectory& /*previous*/) const { return true; }

  std::unique_ptr<Nlp> first_nlp(const PlanStart& start) const {
    double T0 = initial_horizon_;
    std::function<FlatJet(double)> jet;
    if (const FlatTrajectory* previous = start.previous) {
      // the previous plan in normalized time, on this problem's horizon
      if (problem_.horizon.free) {
        T0 = std::clamp(previous->duration(), problem_.horizon.min, problem_.horizon.max);
      }
      const double t0 = problem_.t0, s = previous->duration() / T0;
      jet = [previous, t0, s](double t) {
        FlatJet J = previous->jet<4>(previous->t0() + (t - t0) * s);
        double scale = 1.0;
        for (int k = 1; k <= 4; ++k) J.col(k) *= (scale *= s);
        return J;
      };
    } else {
      // the flat planner's guess for this path (same spline, same fit), mapped to nodes
      const KnotVector knots = KnotVector::clamped_uniform(
          problem_.spline.intervals, problem_.spline.order, problem_.spline.smoothness);
      const FlatTrajectory guess(knots, start_control_points(problem_, knots, start, T0),
                                 problem_.t0, problem_.t0 + T0);
      jet = [guess](double time) { return guess.jet<4>(time); };
    }
    auto nlp = std::make_unique<Nlp>(problem_, 0, std::vector<FullCollocationSite>{},
                                     screened_rows(jet, T0, nullptr));
    nlp->set_start_point(nlp->point_from_jet(jet, T0));
    return nlp;
  }

  Trajectory trajectory(const Nlp& nlp, const Eigen::VectorXd& x) const {
    return nlp.trajectory(x);
  }

  /// The families of constraint_set.hpp on the jets of eq. (FC9) at the dense grid.
  DenseCheck check(const Trajectory& trajectory) const {
    const double t0 = trajectory.t0(), T = trajectory.duration();
    auto to_time = [t0, T](double tau) { return t0 + 0.5 * (tau + 1.0) * T; };
    return check_dense_grid_on(
        problem_, families_,
        [&trajectory, &to_time](double tau, const std::array<int, 3>&) {
          return trajectory.jet(to_time(tau));
        },
        to_time, grid_, problem_.verify.tolerance);
  }

  void add_clearance(const Trajectory& trajectory, DenseCheck* check) const {
    const double t0 = trajectory.t0(), T = trajectory.duration();
    add_obstacle_clearance_on_interpolant(
        problem_, grid_, check->positions,
        [&trajectory, t0, T](double tau) {
          return Eigen::Vector3d(trajectory.jet(t0 + 0.5 * (tau + 1.0) * T).col(0));
        },
        [t0, T](double tau) { return t0 + 0.5 * (tau + 1.0) * T; }, &check->report);
  }

  std::unique_ptr<Nlp> refine(const Nlp& nlp, const Eigen::VectorXd& x,
                              const Trajectory& trajectory, const DenseCheck& check,
                              std::string* note) const {
    // New sites where obstacles or the position box are violated between the nodes.
    std::vector<FullCollocationSite> sites = nlp.sites();
    const std::size_t before = sites.size();
    bool other_violations = false;
    for (std::size_t f = 0; f < families_.size(); ++f) {
      const ConstraintFamily& fam = families_[f];
      const bool refinable = fam.kind == ConstraintFamilyKind::kObstacle ||
                             fam.kind == ConstraintFamilyKind::kPosition;
      if (!refinable) {
        other_violations |= !check.violated[f].empty();
        continue;
      }
      for (double tau : refinement_taus(check.violated[f], check.violation_peaks[f])) {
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
    // and the node rows the new solution comes near (screening)
    const FullCollocationNodeRows rows = screened_rows(
        [&trajectory](double t) { return trajectory.jet(t); }, trajectory.duration(), &nlp);
    const bool new_rows =
        !rows.all && (count_rows(rows) != nlp.num_lift_rows() + nlp.num_obstacle_rows());
    if (sites.size() == before && !new_rows) {
      *note = other_violations
                  ? "violations of families the baseline imposes at its nodes only (not refined)"
                  : "refinement added no new constraint";
      return nullptr;
    }
    auto refined = std::make_unique<Nlp>(problem_, 0, std::move(sites), rows);
    refined->set_start_point(x);
    return refined;
  }

  /// For each row of `to`, the row of `from` that imposes the same, or -1.
  std::vector<int> matching_rows(const Nlp& from, const Nlp& to) const {
    const std::vector<RowKey> from_keys = row_keys(from), to_keys = row_keys(to);
    std::map<RowKey, int> old_rows;
    for (std::size_t i = 0; i < from_keys.size(); ++i) old_rows[from_keys[i]] = static_cast<int>(i);
    std::vector<int> rows(to_keys.size(), -1);
    for (std::size_t i = 0; i < to_keys.size(); ++i) {
      const auto it = old_rows.find(to_keys[i]);
      if (it != old_rows.end()) rows[i] = it->second;
    }
    return rows;
  }

  /// Horizon and the node times.
  void describe(const Nlp& nlp, const Eigen::VectorXd* x, PlanResult* result) const {
    result->horizon = x != nullptr ? nlp.horizon(x->data()) : nlp.initial_horizon();
    for (int k = 0; k < nlp.num_nodes(); ++k) {
      result->collocation_times.push_back(nlp.node_time(k, result->horizon));
    }
  }

  std::string refinement_detail(const Nlp& nlp) const {
    return " with " + std::to_string(nlp.num_site_rows()) + " rows between nodes";
  }

 private:
  // (kind, index, node or site, tau): what a row imposes, to match rows across refinements.
  using RowKey = std::tuple<int, int, int, double>;

  static std::vector<RowKey> row_keys(const Nlp& nlp) {
    std::vector<RowKey> keys;
    for (int i = 0; i < nlp.num_defect_rows(); ++i) keys.emplace_back(0, i, 0, 0.0);
    for (int k : nlp.lift_nodes()) keys.emplace_back(1, k, 0, 0.0);
    for (int k = 0; k < nlp.num_speed_rows(); ++k) keys.emplace_back(2, k, 0, 0.0);
    for (const auto& [o, k] : nlp.obstacle_rows()) keys.emplace_back(3, o, k, 0.0);
    for (const FullCollocationSite& s : nlp.sites())
      keys.emplace_back(4, s.obstacle, s.axis, s.tau);
    return keys;
  }

  static int count_rows(const FullCollocationNodeRows& rows) {
    int count = static_cast<int>(rows.lift.size());
    for (const std::vector<int>& nodes : rows.obstacle) count += static_cast<int>(nodes.size());
    return count;
  }

  void refuse_flat_options(const PlannerOptions& options) const {
    const PlannerOptions defaults;
    auto refuse = [](const std::string& field, const std::string& why) {
      throw Error("PlannerOptions::" + field + ": " + why +
                  "; full collocation expects the default (docs/full-collocation.md)");
    };
    if (options.nlp != defaults.nlp) {
      refuse("nlp",
             "the flat NLP's structural options do not apply to full collocation (its "
             "obstacle rows are the level set (20), its end states fixed variables)");
    }
    if (options.refinement_stride != defaults.refinement_stride) {
      refuse("refinement_stride",
             "full collocation places its own rows along a violated "
             "stretch (FC10), a few per stretch");
    }
    if (options.obstacle_refinement_stride != defaults.obstacle_refinement_stride) {
      refuse("obstacle_refinement_stride",
             "full collocation places its own rows along a "
             "violated stretch (FC10), a few per stretch");
    }
    if (options.obstacle_refinement_window != defaults.obstacle_refinement_window) {
      refuse("obstacle_refinement_window",
             "full collocation places its own rows along a violated stretch (FC10)");
    }
    if (options.predict_rows != defaults.predict_rows) {
      refuse("predict_rows", "full collocation screens its rows against the guess instead");
    }
    if (!options.initial_rows.empty()) {
      refuse("initial_rows",
             "these are rows of a flat plan's NLP, which full collocation does "
             "not have");
    }
  }

  // The lift and obstacle node rows screening keeps for the trajectory `jet` (of time) on
  // horizon T, together with those of `current` (when not null); every row without screening.
  FullCollocationNodeRows screened_rows(const std::function<FlatJet(double)>& jet, double T,
                                        const Nlp* current) const {
    FullCollocationNodeRows rows;
    if (!(options_.obstacle_screening_distance < kUnbounded) && !options_.screen_lift) return rows;
    if (current != nullptr && current->num_lift_rows() == current->num_nodes() &&
        current->num_obstacle_rows() == current->num_obstacles() * (current->num_nodes() - 2)) {
      return rows;  // every row already
    }
    rows.all = false;
    rows.obstacle.resize(problem_.obstacles.size());
    if (current != nullptr) {
      rows.lift = current->lift_nodes();
      for (const auto& [o, k] : current->obstacle_rows()) {
        rows.obstacle[static_cast<std::size_t>(o)].push_back(k);
      }
    }
    const int n = static_cast<int>(taus_.size());
    for (int k = 0; k < n; ++k) {
      const FlatJet J = jet(problem_.t0 + 0.5 * T * (taus_[static_cast<std::size_t>(k)] + 1.0));
      if (screening_keeps_lift_row(J(2, 2), problem_.bounds.min_lift_acceleration,
                                   problem_.vehicle.gravity, options_)) {
        rows.lift.push_back(k);
      }
      if (k == 0 || k == n - 1) continue;
      for (std::size_t o = 0; o < problem_.obstacles.size(); ++o) {
        const ConstraintSurface s =
            constraint_surface(problem_.obstacles[o], problem_.safety_margin);
        if (screening_keeps_obstacle_row(s, J.col(0), options_)) rows.obstacle[o].push_back(k);
      }
    }
    std::sort(rows.lift.begin(), rows.lift.end());
    rows.lift.erase(std::unique(rows.lift.begin(), rows.lift.end()), rows.lift.end());
    for (std::vector<int>& nodes : rows.obstacle) {
      std::sort(nodes.begin(), nodes.end());
      nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    }
    return rows;
  }

  // Where to add rows for one family: in every run of consecutive violated grid points, its
  // violation peaks and (kViolatedGridPoints) up to kSitesPerRun points spread evenly over the
  // run, ends included. Peaks alone move from round to round and converge slowly.
  std::vector<double> refinement_taus(const std::vector<double>& violated,
                                      const std::vector<double>& peaks) const {
    std::vector<double> out = peaks;
    if (options_.refinement == RefinementPoints::kViolatedGridPoints) {
      auto grid_index = [this](double tau) {
        return static_cast<std::size_t>(std::lower_bound(grid_.begin(), grid_.end(), tau) -
                                        grid_.begin());
      };
      std::size_t i = 0;
      while (i < violated.size()) {
        // a run: consecutive grid points
        std::size_t j = i;
        while (j + 1 < violated.size() &&
               grid_index(violated[j + 1]) == grid_index(violated[j]) + 1)
          ++j;
        const std::size_t length = j - i + 1;
        const std::size_t count = std::min<std::size_t>(length, kSitesPerRun);
        for (std::size_t c = 0; c < count; ++c) {
          const std::size_t k = count == 1 ? i : i + c * (length - 1) / (count - 1);
          out.push_back(violated[k]);
        }
        i = j + 1;
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

  // copies: a method never outlives what it was made from by accident (the driver plans with
  // one method per plan, so the copy is once per plan)
  const PlanningProblem problem_;
  const PlannerOptions options_;
  std::vector<ConstraintFamily> families_;
  std::vector<double> taus_;  ///< the CGL nodes (normalized time)
  std::vector<double> grid_;  ///< the dense grid (normalized time)
  double initial_horizon_ = 0.0;
};

}  // namespace flatquad::detail

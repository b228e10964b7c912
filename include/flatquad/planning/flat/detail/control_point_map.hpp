// The control points of the flat NLP as affine functions of its free variables y:
// alpha = G y + g0 (docs/planner.md, (P2)).
//
// With a fixed horizon the boundary conditions (B1)-(B6) are linear in alpha. Each is solved for
// one pivot control point (the one its leading jet entry reaches first from the end it
// constrains; the clamped basis makes that coefficient nonzero), so the first and last few
// control points of each axis become affine functions of the others and no equality rows remain.
// Otherwise G = I, g0 = 0 and (B1)-(B6) are rows of the NLP.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/spline/bspline.hpp"
#include "flatquad/spline/knot_vector.hpp"

namespace flatquad::detail {

/// alpha_p = offset + sum_k coefs[k] * y[vars[k]].
struct ControlPointDependency {
  std::vector<int> vars;
  std::vector<double> coefs;
  double offset = 0.0;
};

struct ControlPointMap {
  std::vector<ControlPointDependency> dependency;  ///< per control point (3 Nc)
  std::vector<int> free_index;     ///< y index of each control point, -1 if eliminated
  std::vector<int> alpha_of_free;  ///< control point of each y
  int num_free = 0;
  bool eliminated = false;  ///< (B1)-(B6) eliminated: no equality rows
};

/// The map for `knots` (horizon `duration` when fixed); eliminates (B1)-(B6) when `eliminate`
/// and the pivots make a regular system, else the identity.
inline ControlPointMap control_point_map(const PlanningProblem& problem, const KnotVector& knots,
                                         double duration, bool eliminate) {
  const int nc = knots.num_control_points();
  const int na = 3 * nc;
  ControlPointMap map;
  map.dependency.assign(static_cast<std::size_t>(na), ControlPointDependency{});
  map.free_index.assign(static_cast<std::size_t>(na), -1);
  const std::vector<BoundaryCondition> bcs = boundary_conditions(problem);
  std::vector<int> pivots;
  if (eliminate) {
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
      const int j = bc.tau < 0.0 ? e.order : nc - 1 - e.order;
      const int p = e.axis * nc + j;
      if (taken[static_cast<std::size_t>(p)]) {
        ok = false;
        break;
      }
      taken[static_cast<std::size_t>(p)] = true;
      pivots.push_back(p);
    }
    if (ok) {
      const int m = static_cast<int>(bcs.size());
      const BoundaryEquations eq = boundary_equations(bcs, knots, duration);
      const Eigen::MatrixXd& C = eq.C;
      const Eigen::VectorXd& d = eq.d;
      Eigen::MatrixXd CP(m, m);
      for (int i = 0; i < m; ++i) CP.col(i) = C.col(pivots[static_cast<std::size_t>(i)]);
      Eigen::FullPivLU<Eigen::MatrixXd> lu(CP);
      if (lu.rank() == m) {
        map.eliminated = true;
        map.num_free = 0;
        for (int p = 0; p < na; ++p) {
          if (!taken[static_cast<std::size_t>(p)]) {
            map.free_index[static_cast<std::size_t>(p)] = map.num_free++;
            map.alpha_of_free.push_back(p);
          }
        }
        // alpha_P = CP^-1 (d - C_F y)
        Eigen::MatrixXd CF(m, map.num_free);
        for (int p = 0; p < na; ++p) {
          const int v = map.free_index[static_cast<std::size_t>(p)];
          if (v >= 0) CF.col(v) = C.col(p);
        }
        const Eigen::MatrixXd GP = -lu.solve(CF);
        const Eigen::VectorXd g0 = lu.solve(d);
        const double scale = std::max(1.0, GP.cwiseAbs().maxCoeff());
        for (int i = 0; i < m; ++i) {
          ControlPointDependency& dep =
              map.dependency[static_cast<std::size_t>(pivots[static_cast<std::size_t>(i)])];
          dep.offset = g0[i];
          for (int v = 0; v < map.num_free; ++v) {
            if (std::abs(GP(i, v)) > 1e-14 * scale) {
              dep.vars.push_back(v);
              dep.coefs.push_back(GP(i, v));
            }
          }
        }
      }
    }
  }
  if (!map.eliminated) {
    map.num_free = na;
    map.alpha_of_free.clear();
    for (int p = 0; p < na; ++p) {
      map.free_index[static_cast<std::size_t>(p)] = p;
      map.alpha_of_free.push_back(p);
    }
  }
  for (int p = 0; p < na; ++p) {
    const int v = map.free_index[static_cast<std::size_t>(p)];
    if (v >= 0)
      map.dependency[static_cast<std::size_t>(p)] = ControlPointDependency{{v}, {1.0}, 0.0};
  }
  return map;
}

}  // namespace flatquad::detail

// What the full-collocation baseline checks before it poses its NLP: the problem (node count,
// node distribution, cost, horizon) and the fixed end states (FC3), whose bounds (FC4),
// speed (FC6) and obstacle (FC7) conditions are checked here instead of being posed as rows.
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "flatquad/core/error.hpp"
#include "flatquad/core/state.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/spline/collocation.hpp"

namespace flatquad::detail {

/// Throws Error when `problem` on n nodes cannot be posed by full collocation.
inline void check_full_collocation_problem(const PlanningProblem& problem, int n, int max_nodes) {
  problem.vehicle.validate();
  // D is dense: the defects alone have 10 n^2 Jacobian entries, the jerk cost (3n)^2 / 2
  // Hessian entries; 400 nodes is about 2 million of each.
  require(n >= 5 && n <= max_nodes,
          "full collocation: expected between 5 and " + std::to_string(max_nodes) +
              " collocation points (the differentiation matrix is dense), got " +
              std::to_string(n));
  require(problem.collocation.nodes == NodeDistribution::kChebyshevGaussLobatto,
          "full collocation: the pseudospectral differentiation matrix needs "
          "chebyshev_gauss_lobatto nodes (uniform nodes make polynomial interpolation "
          "ill-conditioned, Runge's phenomenon)");
  const CostSpec& c = problem.cost;
  if (c.kind == CostKind::kMinDerivative) {
    require(c.derivative_order >= 2 && c.derivative_order <= 4,
            "full collocation: expected a cost derivative order of 2, 3 or 4, got " +
                std::to_string(c.derivative_order));
    require(n >= c.derivative_order + 2,
            "full collocation: too few points for the cost's derivative order");
  }
  if (c.kind == CostKind::kMinTime) {
    require(problem.horizon.free, "full collocation: min_time needs a free horizon");
  }
  if (c.kind == CostKind::kMinEffort) {
    require(c.effort_weights.allFinite() && (c.effort_weights.array() >= 0.0).all(),
            "full collocation: effort weights must be finite and non-negative");
  }
  const HorizonSpec& h = problem.horizon;
  if (h.free) {
    require(std::isfinite(h.min) && std::isfinite(h.max) && h.min > 0.0 && h.min <= h.max,
            "full collocation: expected 0 < horizon.min <= horizon.max, got [" +
                std::to_string(h.min) + ", " + std::to_string(h.max) + "]");
  } else {
    require(std::isfinite(h.duration) && h.duration > 0.0,
            "full collocation: expected a positive horizon, got " + std::to_string(h.duration));
  }
  require(std::isfinite(problem.t0), "full collocation: t0 must be finite");
}

/// The state X of a boundary state (12)-(13), fixed at the end nodes.
inline State fixed_end_state(const BoundaryState& b) {
  using namespace state_index;
  State X;
  X[kX] = b.position[0];
  X[kVx] = b.velocity[0];
  X[kY] = b.position[1];
  X[kVy] = b.velocity[1];
  X[kZ] = b.position[2];
  X[kVz] = b.velocity[2];
  X[kTheta] = b.pitch;
  X[kThetaDot] = b.pitch_rate;
  X[kPhi] = b.roll;
  X[kPhiDot] = b.roll_rate;
  return X;
}

/// Throws Error when the fixed end state X (`which`: "start" or "goal") violates a bound, the
/// speed limit or an obstacle (margin included).
inline void check_end_state(const PlanningProblem& problem,
                            const std::vector<ConstraintSurface>& surfaces, const State& X,
                            const char* which) {
  using namespace state_index;
  const BoundsSpec& b = problem.bounds;
  require(X.allFinite(), std::string("full collocation: the ") + which + " state is not finite");
  for (int a = 0; a < 3; ++a) {
    const double p = X[2 * a];
    require(p >= b.position_min[a] && p <= b.position_max[a],
            std::string("full collocation: the ") + which + " position is outside the box");
  }
  auto inside = [](double value, const Interval& i) { return value >= i.min && value <= i.max; };
  require(inside(X[kTheta], b.pitch) && inside(X[kPhi], b.roll) &&
              inside(X[kThetaDot], b.pitch_rate) && inside(X[kPhiDot], b.roll_rate),
          std::string("full collocation: the ") + which +
              " attitude or body rate is outside its bounds");
  const double speed2 = X[kVx] * X[kVx] + X[kVy] * X[kVy] + X[kVz] * X[kVz];
  require(!std::isfinite(b.max_speed) || speed2 <= b.max_speed * b.max_speed,
          std::string("full collocation: the ") + which + " speed exceeds max_speed");
  for (std::size_t o = 0; o < surfaces.size(); ++o) {
    require(level_set<PowerMethod::kStdPow>(surfaces[o], X[kX], X[kY], X[kZ]) >= 0.0,
            std::string("full collocation: the ") + which + " position is inside obstacle " +
                std::to_string(o + 1) + " (with its safety margin)");
  }
}

}  // namespace flatquad::detail

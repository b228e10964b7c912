// A moving obstacle's path from the scenario file: three muParser expressions of t (like the
// disturbances), the displacement of the obstacle's centre from its `center` [m]
// (docs/scenario.md, "obstacles", `motion.path`).
#pragma once

#include <array>
#include <string>

#include "flatquad/geometry/obstacle_motion.hpp"

namespace flatquad::cli {

/// The path d(t) = (x(t), y(t), z(t)) of the three expressions, with its velocity and
/// acceleration by fourth-order central differences of the expressions (step 1e-3 s; errors
/// near 1e-10 for smooth paths, documented in docs/scenario.md). `key` names the expressions
/// in errors. Evaluation is serialized, so copies of a scenario can share it between threads.
/// Throws Error when an expression does not parse or uses unknown names.
ObstaclePath expression_obstacle_path(const std::array<std::string, 3>& expressions,
                                      const std::string& key);

}  // namespace flatquad::cli

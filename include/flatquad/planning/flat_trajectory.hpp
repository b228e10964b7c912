// Deprecated forwarding header, kept for one release: FlatTrajectory lives in
// flatquad/trajectory/flat_trajectory.hpp (docs/architecture.md, "Moved headers").
#pragma once

#include "flatquad/trajectory/flat_trajectory.hpp"

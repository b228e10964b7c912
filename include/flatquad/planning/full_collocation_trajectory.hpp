// Deprecated forwarding header, kept for one release: FullCollocationTrajectory lives in
// flatquad/planning/full_collocation/full_collocation_trajectory.hpp (docs/architecture.md, "Moved
// headers").
#pragma once

#include "flatquad/planning/full_collocation/full_collocation_trajectory.hpp"

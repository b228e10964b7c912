// Deprecated forwarding header, kept for one release: plan_full_collocation() lives in
// flatquad/planning/planner.hpp, and the full-collocation method in
// flatquad/planning/full_collocation/ (docs/architecture.md, "Moved headers").
#pragma once

#include "flatquad/planning/planner.hpp"

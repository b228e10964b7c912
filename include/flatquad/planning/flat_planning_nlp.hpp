// Deprecated forwarding header, kept for one release: FlatPlanningNlp lives in
// flatquad/planning/flat/flat_planning_nlp.hpp (docs/architecture.md, "Moved headers").
#pragma once

#include "flatquad/planning/flat/flat_planning_nlp.hpp"

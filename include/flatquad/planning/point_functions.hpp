// Deprecated forwarding header, kept for one release: the flat NLP's point functions (internals)
// live in flatquad/planning/detail/point_functions.hpp (docs/architecture.md, "Moved headers").
#pragma once

#include "flatquad/planning/detail/point_functions.hpp"

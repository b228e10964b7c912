// flatquad::plan() compiled once, in this one translation unit (include/flatquad/core/
// compilation.hpp).
#include "flatquad/planning/planner.hpp"

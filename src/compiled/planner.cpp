// flatquad::plan() and flatquad::plan_full_collocation() (which planner.hpp includes) compiled
// once, in this one translation unit (include/flatquad/core/compilation.hpp).
#include "flatquad/planning/planner.hpp"

// The planner bridge of backends.hpp (one translation unit: the planner is the heaviest code
// to compile, and a TU of its own lets the build run it in parallel with the rest).
#include "backends.hpp"
#include "flatquad/planning/planner.hpp"

namespace flatquad::cli {

PlanResult run_planner(const PlanningProblem& problem, const PlannerTuning& tuning,
                       const PlannerLog& log) {
  PlannerOptions options;
  options.obstacle_screening_distance = tuning.obstacle_screening_distance;
  options.screen_lift = tuning.screen_lift;
  options.log = log;
  return plan(problem, options);
}

}  // namespace flatquad::cli

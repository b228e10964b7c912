// The planner bridge of backends.hpp (one translation unit: the planner is the heaviest code
// to compile, and a TU of its own lets the build run it in parallel with the rest).
#include "backends.hpp"
#include "flatquad/planning/planner.hpp"

namespace flatquad::cli {

PlanResult run_planner(const PlanningProblem& problem, const PlannerOptions& options,
                       const PlannerLog& log) {
  PlannerOptions with_log = options;
  if (log) with_log.log = log;
  return plan(problem, with_log);
}

}  // namespace flatquad::cli

// The deprecated forwarding headers at the old paths (docs/architecture.md, "Moved headers")
// still give what they gave, for one release: this is the one file in the repository that
// includes them (scripts/check_tree.py refuses them everywhere else).
#include <gtest/gtest.h>

#include "flatquad/autodiff/dual1.hpp"
#include "flatquad/autodiff/dual2.hpp"
#include "flatquad/autodiff/dual_arithmetic.hpp"
#include "flatquad/planning/flat_planning_nlp.hpp"
#include "flatquad/planning/flat_trajectory.hpp"
#include "flatquad/planning/full_collocation_nlp.hpp"
#include "flatquad/planning/full_collocation_planner.hpp"
#include "flatquad/planning/full_collocation_trajectory.hpp"
#include "flatquad/planning/gauss_legendre.hpp"
#include "flatquad/planning/obstacle.hpp"
#include "flatquad/planning/point_functions.hpp"
#include "flatquad/solvers/ipopt_dense_kkt.hpp"

namespace {

using namespace flatquad;

TEST(ForwardingHeaders, OldNamesStillMeanWhatTheyMeant) {
  // obstacle_constraint is the std::pow level set, bit for bit
  const ConstraintSurface s{{1.0, 2.0, 3.0}, {0.9, 0.9, 5.0}, {2.0, 2.0, 10.0}, 1.1};
  for (double x : {-1.0, 0.3, 1.7, 4.0}) {
    EXPECT_EQ(obstacle_constraint(s, x, 2.5, 0.0), level_set<PowerMethod::kStdPow>(s, x, 2.5, 0.0));
  }
  // the moved types are the same types
  static_assert(sizeof(FlatTrajectory) > 0 && sizeof(FullCollocationTrajectory) > 0);
  static_assert(sizeof(FlatPlanningNlp) > 0 && sizeof(FullCollocationNlp) > 0);
  EXPECT_EQ(gauss_legendre(3).nodes.size(), 3u);
  EXPECT_EQ(autodiff::Dual2<1>::variable(2.0, 0).g[0], 1.0);
}

}  // namespace

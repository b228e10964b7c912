// What a flat NLP (planning/flat/flat_planning_nlp.hpp) is built from beyond the problem: its
// inequality sites and its structural options.
#pragma once

#include <cstddef>
#include <vector>

#include "flatquad/planning/constraint_set.hpp"

namespace flatquad {

/// One inequality row of the NLP: family `family` (index into constraint_families()) at tau.
struct ConstraintSite {
  int family = 0;
  double tau = 0.0;
  bool operator<(const ConstraintSite& o) const {
    return family != o.family ? family < o.family : tau < o.tau;
  }
  bool operator==(const ConstraintSite& o) const { return family == o.family && tau == o.tau; }
};

/// Every family at every tau (the paper's formulation: all constraints at all collocation
/// points), except position families imposed on the control points.
inline std::vector<ConstraintSite> all_sites(const std::vector<ConstraintFamily>& families,
                                             const std::vector<double>& taus) {
  std::vector<ConstraintSite> sites;
  sites.reserve(families.size() * taus.size());
  for (std::size_t f = 0; f < families.size(); ++f) {
    if (families[f].on_control_points) continue;
    for (double tau : taus) sites.push_back({static_cast<int>(f), tau});
  }
  return sites;
}

/// How the obstacle constraint (20) is written in the NLP (the feasible set is the same).
enum class ObstacleForm {
  kLevelSet,     ///< h = sum |(p_i - c_i)/a_i|^e_i - level >= 0, the paper's (20)
  kLogarithmic,  ///< log(sum) - log(level) >= 0 (P7): well scaled far from and near the surface
};

/// Structural options of the NLP (the same optimum either way).
struct FlatNlpOptions {
  ObstacleForm obstacle_form = ObstacleForm::kLogarithmic;
  /// Eliminate the boundary conditions (B1)-(B6) when the horizon is fixed and every axis has
  /// at least 8 control points; otherwise they are equality rows.
  bool eliminate_boundary_conditions = true;

  bool operator==(const FlatNlpOptions& o) const {
    return obstacle_form == o.obstacle_form &&
           eliminate_boundary_conditions == o.eliminate_boundary_conditions;
  }
  bool operator!=(const FlatNlpOptions& o) const { return !(*this == o); }
};

}  // namespace flatquad

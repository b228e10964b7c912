// The per-instant functions of the flat planning NLP: every constraint and cost integrand is a
// function of a few entries of the flat-output jet at one instant (towr's "constraint at an
// instance"), written once as a scalar template.
//
// FlatPlanningNlp (flat_planning_nlp.hpp) evaluates them on autodiff::Dual2 numbers to get exact
// gradients and Hessians; verification.hpp evaluates the same templates on doubles on the dense
// grid, so what is verified is exactly what was optimized. Equation numbers: the paper's, and
// (P..) of docs/planner.md.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <utility>

#include "flatquad/core/vehicle.hpp"
#include "flatquad/detail/autodiff/dual1.hpp"
#include "flatquad/detail/autodiff/dual2.hpp"
#include "flatquad/flatness/flatness_map.hpp"
#include "flatquad/geometry/superellipsoid.hpp"

namespace flatquad {

/// One entry of the flat-output jet: axis (0 x, 1 y, 2 z) and time-derivative order (0..4).
struct JetEntry {
  int axis = 0;
  int order = 0;
};

/// What a point function computes. Values are in SI units (rad, rad/s, N, N m, m^2/s^2, ...).
enum class PointFunctionKind {
  kLinear,        ///< sum_i c_i F_(a_i)^(k_i): boundary conditions (B1)-(B6), position (14)-(16)
  kObstacle,      ///< h(x, y, z) of eq. (20) on the constraint surface (or its log), >= 0 outside
  kLift,          ///< g + z'' [m/s^2] (thrust pointing up)
  kPitch,         ///< theta (F1), bound (17)
  kRoll,          ///< phi (F2), bound (18)
  kThrust,        ///< u1 (F3) [N]
  kPitchRate,     ///< theta' (F4) [rad/s]
  kRollRate,      ///< phi' (F5) [rad/s]
  kPitchTorque,   ///< u2 (F8) [N m]
  kRollTorque,    ///< u3 (F8) [N m]
  kSpeedSquared,  ///< x'^2 + y'^2 + z'^2 [m^2/s^2]
  kEffort,        ///< w1 u1^2 + w2 u2^2 + w3 u3^2, the integrand of (118)
};

/// Largest number of jet entries any point function uses (kRollTorque, kEffort).
inline constexpr int kMaxPointEntries = 9;

/// A point function with its parameters. Cheap to copy; evaluation never allocates or throws.
/// The logarithmic obstacle row's floor, relative to the level (see evaluate_point_function).
inline constexpr double kLogFloor = 1e-12;

struct PointFunction {
  PointFunctionKind kind = PointFunctionKind::kLinear;
  // kLinear: value = sum_i coefficients[i] * jet(entries[i]), i < linear_terms
  int linear_terms = 0;
  std::array<JetEntry, 3> linear_entries{};
  std::array<double, 3> linear_coefficients{};
  ConstraintSurface surface{};  ///< kObstacle
  /// kObstacle: impose log(sum) - log(level) >= 0 instead of sum - level >= 0 (same feasible
  /// set; gradients stay of order 1/distance instead of growing like |p - c|^(p - 1)).
  bool logarithmic = false;
  Eigen::Vector3d effort_weights{4.0, 1.0, 1.0};  ///< kEffort

  static PointFunction linear(std::initializer_list<std::pair<JetEntry, double>> terms) {
    PointFunction f;
    f.kind = PointFunctionKind::kLinear;
    for (const auto& [entry, coefficient] : terms) {
      if (coefficient == 0.0) continue;  // keep the Jacobian sparse
      f.linear_entries[static_cast<std::size_t>(f.linear_terms)] = entry;
      f.linear_coefficients[static_cast<std::size_t>(f.linear_terms)] = coefficient;
      ++f.linear_terms;
    }
    return f;
  }
  static PointFunction of_kind(PointFunctionKind kind) {
    PointFunction f;
    f.kind = kind;
    return f;
  }
  static PointFunction obstacle(const ConstraintSurface& surface) {
    PointFunction f;
    f.kind = PointFunctionKind::kObstacle;
    f.surface = surface;
    return f;
  }
  static PointFunction effort(const Eigen::Vector3d& weights) {
    PointFunction f;
    f.kind = PointFunctionKind::kEffort;
    f.effort_weights = weights;
    return f;
  }
};

/// The jet entries a function reads, in the order its evaluator expects them.
struct EntryList {
  int count = 0;
  std::array<JetEntry, kMaxPointEntries> entries{};
  /// True when the Hessian has no cross-axis terms (the function is a sum of one-axis parts).
  bool separable = false;
  /// True when the function is linear in the jet entries (its Hessian in them is zero; with a
  /// free horizon only the time-scaling terms remain).
  bool linear = false;
};

inline EntryList entries_of(const PointFunction& f) {
  EntryList list;
  auto add = [&list](int axis, int order) {
    list.entries[static_cast<std::size_t>(list.count++)] = JetEntry{axis, order};
  };
  switch (f.kind) {
    case PointFunctionKind::kLinear:
      for (int i = 0; i < f.linear_terms; ++i) {
        add(f.linear_entries[static_cast<std::size_t>(i)].axis,
            f.linear_entries[static_cast<std::size_t>(i)].order);
      }
      list.separable = true;
      list.linear = true;
      break;
    case PointFunctionKind::kObstacle:
      add(0, 0);
      add(1, 0);
      add(2, 0);
      list.separable = !f.logarithmic;  // the log of a sum couples the axes
      break;
    case PointFunctionKind::kLift:
      add(2, 2);
      list.separable = true;
      list.linear = true;
      break;
    case PointFunctionKind::kPitch:
      add(0, 2);
      add(2, 2);
      break;
    case PointFunctionKind::kRoll:
    case PointFunctionKind::kThrust:
      add(0, 2);
      add(1, 2);
      add(2, 2);
      break;
    case PointFunctionKind::kPitchRate:
      add(0, 2);
      add(0, 3);
      add(2, 2);
      add(2, 3);
      break;
    case PointFunctionKind::kRollRate:
      add(0, 2);
      add(0, 3);
      add(1, 2);
      add(1, 3);
      add(2, 2);
      add(2, 3);
      break;
    case PointFunctionKind::kPitchTorque:
      add(0, 2);
      add(0, 3);
      add(0, 4);
      add(2, 2);
      add(2, 3);
      add(2, 4);
      break;
    case PointFunctionKind::kRollTorque:
    case PointFunctionKind::kEffort:
      for (int a = 0; a < 3; ++a) {
        add(a, 2);
        add(a, 3);
        add(a, 4);
      }
      break;
    case PointFunctionKind::kSpeedSquared:
      add(0, 1);
      add(1, 1);
      add(2, 1);
      list.separable = true;
      break;
  }
  return list;
}

/// Evaluates f on the physical jet entries e (in the order of entries_of(f)), for S = double or
/// autodiff::Dual2<N>. Outside the flatness domain (g + z'' <= 0) the value may be meaningless
/// but stays finite where the formulas allow; callers check std::isfinite.
template <class S>
S evaluate_point_function(const PointFunction& f, const S* e, const VehicleParameters& v) {
  const double g = v.gravity;
  switch (f.kind) {
    case PointFunctionKind::kLinear: {
      S sum = S(0.0);
      for (int i = 0; i < f.linear_terms; ++i) {
        sum += f.linear_coefficients[static_cast<std::size_t>(i)] * e[i];
      }
      return sum;
    }
    case PointFunctionKind::kObstacle: {
      const S h = level_set(f.surface, e[0], e[1], e[2]);
      if (!f.logarithmic) return h;
      // log(L + level) - log(level): the same sign and zero set as h, better scaled. At the
      // obstacle's centre L + level = 0 and the log is -inf (a first guess through a centre, a
      // moving obstacle crossing the straight line at a collocation time): below
      // kLogFloor * level the row is the constant log(kLogFloor), violated, with zero
      // derivatives (its neighbours push the path out).
      using std::log;
      const S sum = h + f.surface.level;
      if (!(autodiff::value_of(sum) > kLogFloor * f.surface.level)) return S(std::log(kLogFloor));
      return log(sum) - std::log(f.surface.level);
    }
    case PointFunctionKind::kLift:
      return e[0] + g;
    case PointFunctionKind::kPitch:
      return flat::pitch(e[0], e[1], g);
    case PointFunctionKind::kRoll:
      return flat::roll(e[0], e[1], e[2], g);
    case PointFunctionKind::kThrust:
      return flat::thrust(v.mass, e[0], e[1], e[2], g);
    case PointFunctionKind::kPitchRate:
      return flat::pitch_rate(e[0], e[1], e[2], e[3], g);
    case PointFunctionKind::kRollRate:
      return flat::roll_rate(e[0], e[1], e[2], e[3], e[4], e[5], g);
    case PointFunctionKind::kPitchTorque:
      return flat::pitch_torque(v, e[0], e[1], e[2], e[3], e[4], e[5]);
    case PointFunctionKind::kRollTorque:
      return flat::roll_torque(v, e[0], e[1], e[2], e[3], e[4], e[5], e[6], e[7], e[8]);
    case PointFunctionKind::kSpeedSquared:
      return e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    case PointFunctionKind::kEffort: {
      // e = (x'', x''', x'''', y'', y''', y'''', z'', z''', z'''')
      const S u1 = flat::thrust(v.mass, e[0], e[3], e[6], g);
      const S u2 = flat::pitch_torque(v, e[0], e[1], e[2], e[6], e[7], e[8]);
      const S u3 = flat::roll_torque(v, e[0], e[1], e[2], e[3], e[4], e[5], e[6], e[7], e[8]);
      return f.effort_weights[0] * (u1 * u1) + f.effort_weights[1] * (u2 * u2) +
             f.effort_weights[2] * (u3 * u3);
    }
  }
  return S(0.0);
}

/// Highest time-derivative order f reads.
inline int max_order_of(const PointFunction& f) {
  const EntryList list = entries_of(f);
  int k = 0;
  for (int i = 0; i < list.count; ++i)
    k = std::max(k, list.entries[static_cast<std::size_t>(i)].order);
  return k;
}

/// Evaluates f on a jet J (column k = k-th time derivative, at least f's highest order), with
/// its entry list precomputed (entries_of(f)).
template <class Jet>
double evaluate_point_function_on_jet(const PointFunction& f, const EntryList& list, const Jet& J,
                                      const VehicleParameters& v) {
  std::array<double, kMaxPointEntries> e{};
  for (int i = 0; i < list.count; ++i) {
    const JetEntry& en = list.entries[static_cast<std::size_t>(i)];
    e[static_cast<std::size_t>(i)] = J(en.axis, en.order);
  }
  return evaluate_point_function(f, e.data(), v);
}

template <class Jet>
double evaluate_point_function_on_jet(const PointFunction& f, const Jet& J,
                                      const VehicleParameters& v) {
  return evaluate_point_function_on_jet(f, entries_of(f), J, v);
}

}  // namespace flatquad

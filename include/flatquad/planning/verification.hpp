// Verification between collocation points (docs/planner.md, "Verification").
//
// After every solve the planner evaluates every inequality family of constraint_set.hpp on a
// dense grid (points_per_interval points in every interval between consecutive collocation
// points, both ends of the horizon included) and reports, per family and overall, the worst
// violation with its time, and for obstacles the depth in metres into the constraint surface;
// plus the smallest Euclidean clearance from the path to any nominal obstacle surface.
//
// Jets on the grid come from a piecewise-polynomial copy of the flat trajectory (Taylor
// coefficients at each knot interval's midpoint, evaluated by Horner's rule), exact up to
// rounding; distances use a fast projection onto the superellipsoid (Newton inside, Illinois
// outside), checked against signed_distance() of obstacle.hpp by the tests.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "flatquad/core/error.hpp"
#include "flatquad/planning/constraint_set.hpp"
#include "flatquad/planning/flat_trajectory.hpp"
#include "flatquad/planning/obstacle.hpp"
#include "flatquad/planning/plan_result.hpp"
#include "flatquad/planning/planning_problem.hpp"
#include "flatquad/planning/point_functions.hpp"

namespace flatquad {

/// The flat trajectory as polynomial pieces, one per knot interval, for fast dense evaluation.
class PiecewisePolynomialJet {
 public:
  explicit PiecewisePolynomialJet(const FlatTrajectory& trajectory)
      : t0_(trajectory.t0()), duration_(trajectory.duration()) {
    const KnotVector& kv = trajectory.knots();
    degree_ = kv.order() - 1;
    breaks_ = kv.breakpoints();
    const int r = kv.order();
    std::array<double, kMaxSplineOrder * kMaxSplineOrder> b{};
    std::vector<double> factorial(static_cast<std::size_t>(r), 1.0);
    for (int k = 1; k < r; ++k)
      factorial[static_cast<std::size_t>(k)] = factorial[static_cast<std::size_t>(k - 1)] * k;
    for (std::size_t i = 0; i + 1 < breaks_.size(); ++i) {
      const double m = 0.5 * (breaks_[i] + breaks_[i + 1]);
      const double h = 0.5 * (breaks_[i + 1] - breaks_[i]);
      const int first = basis_derivatives(kv, m, r - 1, b.data());
      Piece piece;
      piece.mid = m;
      piece.half = h;
      for (int a = 0; a < 3; ++a) {
        const Eigen::VectorXd& alpha = trajectory.control_points(a);
        double hk = 1.0;
        for (int k = 0; k < r; ++k) {
          double d = 0.0;
          for (int j = 0; j < r; ++j)
            d += b[static_cast<std::size_t>(k * r + j)] * alpha[first + j];
          piece.c[static_cast<std::size_t>(a)][static_cast<std::size_t>(k)] =
              d * hk / factorial[static_cast<std::size_t>(k)];
          hk *= h;
        }
      }
      pieces_.push_back(piece);
    }
  }

  double t0() const { return t0_; }
  double tf() const { return t0_ + duration_; }

  /// Normalized time of t.
  double to_tau(double t) const { return 2.0 * (t - t0_) / duration_ - 1.0; }
  double to_time(double tau) const { return t0_ + 0.5 * (tau + 1.0) * duration_; }

  /// Jet at normalized time tau (clamped to [-1, 1]), column k = d^k/dt^k for k = 0..max_order
  /// (at most 4; higher columns are zero).
  FlatJet jet_at_tau(double tau, int max_order = 4) const {
    max_order = std::clamp(max_order, 0, 4);
    return jet_at_tau(tau, {max_order, max_order, max_order});
  }

  /// The same with a highest order per axis (x, y, z): entries up to an axis's order are bit for
  /// bit those of jet_at_tau(tau, k) for any k >= it; higher ones are zero.
  FlatJet jet_at_tau(double tau, const std::array<int, 3>& axis_order) const {
    tau = std::clamp(tau, -1.0, 1.0);
    std::size_t i = static_cast<std::size_t>(std::upper_bound(breaks_.begin(), breaks_.end(), tau) -
                                             breaks_.begin());
    i = std::clamp<std::size_t>(i == 0 ? 0 : i - 1, 0, pieces_.size() - 1);
    const Piece& p = pieces_[i];
    const double u = (tau - p.mid) / p.half;
    const double scale = (2.0 / duration_) / p.half;  // d/dt = scale d/du
    FlatJet J = FlatJet::Zero();
    for (int a = 0; a < 3; ++a) {
      const int max_order = std::clamp(axis_order[static_cast<std::size_t>(a)], 0, 4);
      // Horner with derivatives: d[k] = k-th derivative / k!
      std::array<double, 5> d{};
      const auto& c = p.c[static_cast<std::size_t>(a)];
      for (int k = degree_; k >= 0; --k) {
        for (int j = max_order; j >= 1; --j) {
          d[static_cast<std::size_t>(j)] =
              d[static_cast<std::size_t>(j)] * u + d[static_cast<std::size_t>(j - 1)];
        }
        d[0] = d[0] * u + c[static_cast<std::size_t>(k)];
      }
      double f = 1.0, sc = 1.0;
      for (int k = 0; k <= max_order; ++k) {
        J(a, k) = d[static_cast<std::size_t>(k)] * f * sc;
        f *= (k + 1);
        sc *= scale;
      }
    }
    return J;
  }

 private:
  struct Piece {
    double mid = 0.0, half = 1.0;
    std::array<std::array<double, kMaxSplineOrder>, 3> c{};
  };
  double t0_ = 0.0, duration_ = 1.0;
  int degree_ = 0;
  std::vector<double> breaks_;
  std::vector<Piece> pieces_;
};

namespace detail {

// |a|^p for the dense check, bit for bit detail::fast_pow_abs(a, p) (point_functions.hpp) with
// the integer test done once per obstacle: n = p - 2 when p is an integer in [2, 64], else -1.
// The paper's exponents 2 and 10 take the explicit squarings the general loop performs.
inline double dense_pow_abs(double a, double p, int n) {
  const double x = std::abs(a);
  if (x == 0.0) return 0.0;
  double xm2;
  switch (n) {
    case -1:
      xm2 = std::pow(x, p - 2.0);
      break;
    case 0:
      xm2 = 1.0;
      break;
    case 8: {
      const double x2 = x * x, x4 = x2 * x2;
      xm2 = x4 * x4;
      break;
    }
    default:
      xm2 = integer_power(x, n);
  }
  return xm2 * x * x;
}

// An obstacle family's value on the dense grid: evaluate_point_function() of kObstacle, bit for
// bit, without its per-call dispatch and exponent tests.
struct DenseObstacle {
  ConstraintSurface s;
  std::array<int, 3> n{};
  bool logarithmic = false;

  explicit DenseObstacle(const PointFunction& f) : s(f.surface), logarithmic(f.logarithmic) {
    for (int i = 0; i < 3; ++i) {
      const double p = s.exponents[i];
      n[static_cast<std::size_t>(i)] =
          p == std::floor(p) && p >= 2.0 && p <= 64.0 ? static_cast<int>(p) - 2 : -1;
    }
  }
  double value(const FlatJet& J) const {
    const double h =
        dense_pow_abs((J(0, 0) - s.center[0]) / s.semi_axes[0], s.exponents[0], n[0]) +
        dense_pow_abs((J(1, 0) - s.center[1]) / s.semi_axes[1], s.exponents[1], n[1]) +
        dense_pow_abs((J(2, 0) - s.center[2]) / s.semi_axes[2], s.exponents[2], n[2]) - s.level;
    if (!logarithmic) return h;
    return std::log(h + s.level) - std::log(s.level);
  }
};

// v + mu k v^(e-1) = u for v in [0, u] (mu, k > 0, e >= 2): Newton from the right, where the
// left side is increasing and convex, so the iterates decrease monotonically to the root.
inline double shrink_newton(double u, double mu, double k, double e) {
  if (u <= 0.0) return 0.0;
  double v = std::min(u, std::pow(u / (mu * k), 1.0 / (e - 1.0)));
  const bool integral = e == std::floor(e) && e <= 64.0;
  for (int it = 0; it < 100; ++it) {
    const double p = integral ? integer_power(v, static_cast<int>(e) - 2) : std::pow(v, e - 2.0);
    const double g = v + mu * k * p * v - u;
    const double dg = 1.0 + mu * k * (e - 1.0) * p;
    const double step = g / dg;
    v -= step;
    if (v < 0.0) v = 0.0;
    if (std::abs(step) <= 1e-15 * u) break;
  }
  return v;
}

// Euclidean distance from an outside point (componentwise |p - c| = u, sum > level) to the
// surface sum (v_i / a_i)^e_i = level: the KKT point v_i(mu) of the projection, with mu found by
// the Illinois method on log(sum(mu)) = log(level) in log(mu).
inline double fast_outside_distance(const ConstraintSurface& s, const Eigen::Vector3d& u) {
  std::array<double, 3> k{};
  for (int i = 0; i < 3; ++i)
    k[static_cast<std::size_t>(i)] = s.exponents[i] / std::pow(s.semi_axes[i], s.exponents[i]);
  auto point = [&](double mu) {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i)
      v[i] = shrink_newton(u[i], mu, k[static_cast<std::size_t>(i)], s.exponents[i]);
    return v;
  };
  auto residual = [&](double log_mu) {
    const Eigen::Vector3d v = point(std::exp(log_mu));
    return std::log(surface_sum(s, v)) - std::log(s.level);
  };
  // bracket: residual decreases in mu
  double a = -30.0, b = 0.0;
  double fa = residual(a), fb = residual(b);
  for (int it = 0; it < 60 && fb > 0.0; ++it) {
    a = b, fa = fb;
    b += 2.0;
    fb = residual(b);
  }
  for (int it = 0; it < 60 && fa < 0.0; ++it) {
    b = a, fb = fa;
    a -= 10.0;
    fa = residual(a);
  }
  int side = 0;
  double x = b;
  for (int it = 0; it < 200; ++it) {
    x = (a * fb - b * fa) / (fb - fa);
    const double fx = residual(x);
    if (std::abs(fx) < 1e-15 || std::abs(b - a) < 1e-13) break;
    if (fx * fb > 0.0) {
      b = x, fb = fx;
      if (side == -1) fa *= 0.5;
      side = -1;
    } else {
      a = x, fa = fx;
      if (side == 1) fb *= 0.5;
      side = 1;
    }
  }
  return (point(std::exp(x)) - u).norm();
}

}  // namespace detail

/// Signed distance [m] from p to the surface: positive outside (exact Euclidean distance, fast),
/// negative inside (the depth of signed_distance() in obstacle.hpp).
inline double surface_distance(const ConstraintSurface& s, const Eigen::Vector3d& p) {
  const Eigen::Vector3d u = (p - s.center).cwiseAbs();
  if (detail::surface_sum(s, u) > s.level) return detail::fast_outside_distance(s, u);
  return signed_distance(s, p);
}

/// The dense verification grid in normalized time: points_per_interval points per interval of
/// the (sorted) collocation points, both ends included.
inline std::vector<double> dense_grid(std::vector<double> collocation_tau,
                                      int points_per_interval) {
  require(points_per_interval >= 1,
          "verify points_per_interval: expected >= 1, got " + std::to_string(points_per_interval));
  collocation_tau.push_back(-1.0);
  collocation_tau.push_back(1.0);
  std::sort(collocation_tau.begin(), collocation_tau.end());
  collocation_tau.erase(std::unique(collocation_tau.begin(), collocation_tau.end()),
                        collocation_tau.end());
  std::vector<double> grid;
  grid.reserve(collocation_tau.size() * static_cast<std::size_t>(points_per_interval) + 1);
  for (std::size_t i = 0; i + 1 < collocation_tau.size(); ++i) {
    const double a = collocation_tau[i], b = collocation_tau[i + 1];
    for (int k = 0; k < points_per_interval; ++k)
      grid.push_back(a + (b - a) * k / points_per_interval);
  }
  grid.push_back(1.0);
  return grid;
}

/// Adds the smallest clearance from the path to the nominal obstacle surfaces (no margin) to
/// `report`: per obstacle, the grid point minimizing the first-order estimate L / |grad L|, its
/// exact distance, and for the obstacles that can be the closest a walk to the grid minimum of
/// the exact distance and a parabola through it and its two neighbours.
inline void add_obstacle_clearance(const PlanningProblem& problem,
                                   const PiecewisePolynomialJet& poly,
                                   const std::vector<double>& grid,
                                   const std::vector<Eigen::Vector3d>& position,
                                   VerificationReport* report) {
  VerificationReport& rep = *report;
  const std::size_t ng = grid.size();
  // clearance to the nominal surfaces: exact distance around the best grid candidates of the
  // first-order estimate L / |grad L|, refined by a parabola through three grid neighbours
  // per obstacle: the best local minimum of the proxy on the grid, its exact distance
  struct Candidate {
    std::size_t obstacle = 0, g = 0;
    double distance = kUnbounded;
  };
  std::vector<Candidate> candidates;
  std::vector<double> proxy(ng);
  for (std::size_t i = 0; i < problem.obstacles.size(); ++i) {
    const ConstraintSurface s = nominal_surface(problem.obstacles[i]);
    std::array<int, 3> n{};  // integer exponents recognized once (detail::dense_pow_abs)
    for (int a = 0; a < 3; ++a) {
      const double p = s.exponents[a];
      n[static_cast<std::size_t>(a)] =
          p == std::floor(p) && p >= 2.0 && p <= 64.0 ? static_cast<int>(p) - 2 : -1;
    }
    for (std::size_t g = 0; g < ng; ++g) {
      const Eigen::Vector3d d = position[g] - s.center;
      double sum = 0.0, grad2 = 0.0;
      for (int a = 0; a < 3; ++a) {
        const double x = std::abs(d[a]) / s.semi_axes[a];
        const double xp =
            detail::dense_pow_abs(x, s.exponents[a], n[static_cast<std::size_t>(a)]);
        sum += xp;
        const double gr = x > 0.0 ? s.exponents[a] * xp / (x * s.semi_axes[a]) : 0.0;
        grad2 += gr * gr;
      }
      proxy[g] = grad2 > 0.0 ? (sum - s.level) / std::sqrt(grad2) : -kUnbounded;
    }
    const std::size_t g =
        static_cast<std::size_t>(std::min_element(proxy.begin(), proxy.end()) - proxy.begin());
    candidates.push_back({i, g, surface_distance(s, position[g])});
  }
  double smallest = kUnbounded;
  for (const Candidate& c : candidates) smallest = std::min(smallest, c.distance);
  // refine the candidates that can matter: three grid neighbours and a parabola
  for (const Candidate& c : candidates) {
    if (!(c.distance <= 1.5 * smallest + 0.05)) continue;
    const ConstraintSurface s = nominal_surface(problem.obstacles[c.obstacle]);
    const std::size_t g = c.g, lo = g == 0 ? 0 : g - 1, hi = std::min(ng - 1, g + 1);
    std::array<double, 3> taus{grid[lo], grid[g], grid[hi]};
    std::array<double, 3> d{surface_distance(s, position[lo]), c.distance,
                            surface_distance(s, position[hi])};
    // walk downhill along the grid if the proxy's minimum is off the true one
    std::size_t at = g;
    for (int step = 0; step < 50; ++step) {
      if (d[0] < d[1] && at > 1) {
        --at;
        taus = {grid[at - 1], grid[at], grid[at + 1]};
        d = {surface_distance(s, position[at - 1]), d[0], d[1]};
      } else if (d[2] < d[1] && at + 2 < ng) {
        ++at;
        taus = {grid[at - 1], grid[at], grid[at + 1]};
        d = {d[1], d[2], surface_distance(s, position[at + 1])};
      } else {
        break;
      }
    }
    double best = std::min({d[0], d[1], d[2]});
    double best_tau = d[1] == best ? taus[1] : (d[0] == best ? taus[0] : taus[2]);
    if (d[1] <= d[0] && d[1] <= d[2] && taus[0] < taus[1] && taus[1] < taus[2]) {
      const double h1 = taus[1] - taus[0], h2 = taus[2] - taus[1];
      const double s1 = (d[1] - d[0]) / h1, s2 = (d[2] - d[1]) / h2;
      const double curvature = (s2 - s1) / (0.5 * (h1 + h2));
      if (curvature > 0.0) {
        // d'(t) is linear through s1 at the first midpoint and s2 at the second
        const double tau_min =
            std::clamp(0.5 * (taus[0] + taus[1]) - s1 / curvature, taus[0], taus[2]);
        const double dm = surface_distance(s, poly.jet_at_tau(tau_min, 0).col(0));
        if (dm < best) best = dm, best_tau = tau_min;
      }
    }
    if (best < rep.min_obstacle_clearance) {
      const Superellipsoid& ob = problem.obstacles[c.obstacle];
      rep.min_obstacle_clearance = best;
      rep.closest_obstacle =
          ob.name.empty() ? "obstacle " + std::to_string(c.obstacle + 1) : ob.name;
      rep.closest_obstacle_time = poly.to_time(best_tau);
    }
  }
}

/// The same for a trajectory alone (positions evaluated on the grid here).
inline void add_obstacle_clearance(const PlanningProblem& problem, const FlatTrajectory& trajectory,
                                   const std::vector<double>& grid, VerificationReport* report) {
  const PiecewisePolynomialJet poly(trajectory);
  std::vector<Eigen::Vector3d> position(grid.size());
  for (std::size_t g = 0; g < grid.size(); ++g) position[g] = poly.jet_at_tau(grid[g], 0).col(0);
  add_obstacle_clearance(problem, poly, grid, position, report);
}

/// Everything the dense check finds: the report, and for refinement the grid points where each
/// family's violation has a local maximum above the tolerance.
struct DenseCheck {
  VerificationReport report;
  std::vector<std::vector<double>> violation_peaks;  ///< per family, normalized times
  std::vector<std::vector<double>> violated;         ///< per family, every violated grid point
  std::vector<Eigen::Vector3d> positions;  ///< the path at every grid point (for the clearance)
};

/// Evaluates every family on `grid` (normalized times) for any trajectory: `jet_at(tau,
/// axis_order)` returns the flat outputs' jet at normalized time tau, each axis a at least to
/// derivative order axis_order[a] (std::array<int, 3>); `to_time(tau)` gives seconds. Fills
/// `position` (the path on the grid, for the clearance) when not null. The flat planner's
/// check_dense_grid() and the full-collocation planner's check both run on this.
template <class JetAt, class ToTime>
DenseCheck check_dense_grid_on(const PlanningProblem& problem,
                               const std::vector<ConstraintFamily>& families, const JetAt& jet_at,
                               const ToTime& to_time, const std::vector<double>& grid,
                               double tolerance, std::vector<Eigen::Vector3d>* position = nullptr) {
  DenseCheck out;
  VerificationReport& rep = out.report;
  rep.grid_points = static_cast<int>(grid.size());
  rep.tolerance = tolerance;
  out.violation_peaks.assign(families.size(), {});
  out.violated.assign(families.size(), {});
  const std::size_t nf = families.size(), ng = grid.size();
  std::vector<double> violation(nf * ng, 0.0);
  std::vector<Eigen::Vector3d> positions(ng);
  bool evaluation_failed = false;
  // the highest order each axis needs, and the obstacles' fast evaluators
  std::array<int, 3> axis_order{0, 0, 0};
  std::vector<EntryList> entries;
  std::vector<detail::DenseObstacle> obstacles;
  std::vector<int> obstacle_of(nf, -1);
  for (std::size_t f = 0; f < nf; ++f) {
    const ConstraintFamily& fam = families[f];
    entries.push_back(entries_of(fam.function));
    const EntryList& list = entries.back();
    for (int i = 0; i < list.count; ++i) {
      const JetEntry& e = list.entries[static_cast<std::size_t>(i)];
      int& k = axis_order[static_cast<std::size_t>(e.axis)];
      k = std::max(k, e.order);
    }
    if (fam.function.kind == PointFunctionKind::kObstacle) {
      obstacle_of[f] = static_cast<int>(obstacles.size());
      obstacles.emplace_back(fam.function);
    }
  }
  for (std::size_t g = 0; g < ng; ++g) {
    const FlatJet J = jet_at(grid[g], axis_order);
    positions[g] = J.col(0);
    for (std::size_t f = 0; f < nf; ++f) {
      const ConstraintFamily& fam = families[f];
      double value =
          obstacle_of[f] >= 0
              ? obstacles[static_cast<std::size_t>(obstacle_of[f])].value(J)
              : evaluate_point_function_on_jet(fam.function, entries[f], J, problem.vehicle);
      double lower = fam.lower, upper = fam.upper;
      if (fam.squared) value = std::sqrt(std::max(0.0, value)), upper = std::sqrt(upper);
      double v = std::max(lower - value, value - upper);
      if (!std::isfinite(v)) v = std::numeric_limits<double>::infinity(), evaluation_failed = true;
      violation[f * ng + g] = v;
    }
  }
  rep.worst = ConstraintViolation{};
  rep.per_constraint.clear();
  const std::array<int, 3> full_order{4, 4, 4};
  for (std::size_t f = 0; f < nf; ++f) {
    const ConstraintFamily& fam = families[f];
    const double* v = violation.data() + f * ng;
    std::size_t worst = 0;
    for (std::size_t g = 1; g < ng; ++g) {
      if (v[g] > v[worst]) worst = g;
    }
    ConstraintViolation cv;
    cv.time = to_time(grid[worst]);
    cv.violation = v[worst];
    cv.constraint = fam.name;
    if (fam.kind != ConstraintFamilyKind::kObstacle && fam.kind != ConstraintFamilyKind::kLift) {
      const FlatJet J = jet_at(grid[worst], full_order);
      double value = evaluate_point_function_on_jet(fam.function, J, problem.vehicle);
      if (fam.squared) value = std::sqrt(std::max(0.0, value));
      const double upper = fam.squared ? std::sqrt(fam.upper) : fam.upper;
      cv.constraint += (value - upper >= fam.lower - value) ? " max" : " min";
    }
    if (fam.kind == ConstraintFamilyKind::kObstacle && v[worst] > 0.0) {
      cv.depth = std::max(0.0, -surface_distance(fam.function.surface, positions[worst]));
    }
    rep.per_constraint.push_back(cv);
    if (cv.violation > rep.worst.violation) rep.worst = cv;
    // violation peaks for refinement
    for (std::size_t g = 0; g < ng; ++g) {
      if (!(v[g] > tolerance)) continue;
      out.violated[f].push_back(grid[g]);
      const bool left_ok = g == 0 || v[g] >= v[g - 1];
      const bool right_ok = g + 1 == ng || v[g] > v[g + 1];
      if (left_ok && right_ok) out.violation_peaks[f].push_back(grid[g]);
    }
  }
  rep.passed = !evaluation_failed && !(rep.worst.violation > tolerance);
  if (position != nullptr) *position = positions;
  out.positions = std::move(positions);
  return out;
}

/// Evaluates every family on `grid` (normalized times) for `trajectory`.
inline DenseCheck check_dense_grid(const PlanningProblem& problem,
                                   const std::vector<ConstraintFamily>& families,
                                   const FlatTrajectory& trajectory,
                                   const std::vector<double>& grid, double tolerance,
                                   bool report_clearance = true) {
  const PiecewisePolynomialJet poly(trajectory);
  DenseCheck out = check_dense_grid_on(
      problem, families,
      [&poly](double tau, const std::array<int, 3>& order) { return poly.jet_at_tau(tau, order); },
      [&poly](double tau) { return poly.to_time(tau); }, grid, tolerance);
  if (report_clearance) add_obstacle_clearance(problem, poly, grid, out.positions, &out.report);
  return out;
}

/// Dense-grid verification of a trajectory against every constraint of `problem`, with the
/// collocation points given as normalized times (docs/planner.md, "Verification").
inline VerificationReport verify_trajectory(const PlanningProblem& problem,
                                            const FlatTrajectory& trajectory,
                                            const std::vector<double>& collocation_tau) {
  const std::vector<ConstraintFamily> families = constraint_families(problem);
  const std::vector<double> grid = dense_grid(collocation_tau, problem.verify.points_per_interval);
  return check_dense_grid(problem, families, trajectory, grid, problem.verify.tolerance).report;
}

}  // namespace flatquad

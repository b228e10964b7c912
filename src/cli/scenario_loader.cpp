// The scenario loader: YAML -> PlanningProblem, ControllerOptions, PlantOptions,
// SimulationOptions, with every check of docs/scenario.md. Messages follow input_error.hpp.
#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>

#include "flatquad/control/gains.hpp"
#include "flatquad/geometry/distance.hpp"
#include "flatquad/geometry/superellipsoid.hpp"
#include "flatquad/nlp/problem.hpp"
#include "flatquad/planning/limits.hpp"
#include "flatquad/simulation/disturbance_expression.hpp"
#include "obstacle_path.hpp"
#include "scenario.hpp"
#include "yaml_view.hpp"

namespace flatquad::cli {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;
constexpr long long kNoMax = std::numeric_limits<long long>::max();

// The plan's limits are the library's (planning/limits.hpp); these are the tracking run's.
constexpr double kMaxOutputSamples = 2e6;  // per controller
constexpr double kMaxControlSteps = 1e8;
constexpr double kBoxTolerance = 1e-9;

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

std::string fmt_vec(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + fmt(v[i]);
  return s + "]";
}

Eigen::Vector3d vec3(const YamlValue& v) { return v.numbers(3); }

// An integer within one of the library's ranges (planning/limits.hpp).
int integer_in(const YamlValue& v, const limits::IntegerRange& r) {
  return static_cast<int>(v.integer(r.min, r.max));
}

// The library's list of accepted names, as choice() takes them.
template <std::size_t N>
std::vector<std::string> names(const std::array<const char*, N>& list) {
  return std::vector<std::string>(list.begin(), list.end());
}

// A pair [pitch, roll] given in radians under `key` or in degrees under `key_deg`, converted to
// radians; each component within +-limit_rad (exclusive when `strict`).
struct AnglePair {
  Eigen::Vector2d value = Eigen::Vector2d::Zero();
  std::optional<YamlValue> source;
  bool degrees = false;
};

AnglePair angle_pair(const YamlMap& m, const std::string& key, double limit_rad, bool strict,
                     const std::string& what) {
  m.exclusive(key, key + "_deg");
  AnglePair out;
  std::optional<YamlValue> v = m.find(key);
  if (!v) {
    v = m.find(key + "_deg");
    out.degrees = v.has_value();
  }
  if (!v) return out;
  out.source = v;
  const double scale = out.degrees ? kDegree : 1.0;
  const Eigen::Vector2d raw = v->numbers(2);
  const double limit = out.degrees ? limit_rad / kDegree : limit_rad;
  for (int i = 0; i < 2; ++i) {
    const bool ok = strict ? std::abs(raw[i]) < limit : std::abs(raw[i]) <= limit;
    if (!ok) {
      v->item(static_cast<std::size_t>(i))
          .expected(what + " with |value| " + (strict ? "< " : "<= ") + fmt(limit) +
                    (out.degrees ? " deg" : " rad"));
    }
  }
  out.value = raw * scale;
  return out;
}

// A scalar given in `key` (SI) or `key_deg` (degrees -> radians).
std::optional<double> angle_scalar(const YamlMap& m, const std::string& key) {
  m.exclusive(key, key + "_deg");
  if (auto v = m.find(key)) return v->non_negative();
  if (auto v = m.find(key + "_deg")) return v->non_negative() * kDegree;
  return std::nullopt;
}

// ---- vehicle -----------------------------------------------------------------------------------

VehicleParameters load_vehicle(const YamlValue& v) {
  const YamlMap m = v.map({"mass", "inertia", "arm_length", "gravity"});
  VehicleParameters p;
  p.mass = m.at("mass").positive();
  const YamlValue inertia = m.at("inertia");
  const Eigen::Vector3d I = inertia.numbers(3);
  for (int i = 0; i < 3; ++i) {
    if (!(I[i] > 0.0)) {
      inertia.item(static_cast<std::size_t>(i)).expected("a moment of inertia > 0 [kg m^2]");
    }
  }
  p.inertia_x = I[0];
  p.inertia_y = I[1];
  p.inertia_z = I[2];
  p.arm_length = m.at("arm_length").positive();
  if (auto g = m.find("gravity")) p.gravity = g->positive();
  return p;
}

// ---- plan --------------------------------------------------------------------------------------

BoundaryState load_boundary(const YamlValue& v, std::optional<YamlValue>* position_source,
                            AnglePair* attitude_source, AnglePair* rates_source) {
  const YamlMap m =
      v.map({"position", "velocity", "attitude", "attitude_deg", "rates", "rates_deg"});
  BoundaryState b;
  const YamlValue position = m.at("position");
  b.position = vec3(position);
  *position_source = position;
  if (auto vel = m.find("velocity")) b.velocity = vec3(*vel);
  *attitude_source = angle_pair(m, "attitude", kPi / 2, true, "an angle");
  b.pitch = attitude_source->value[0];
  b.roll = attitude_source->value[1];
  *rates_source = angle_pair(m, "rates", std::numeric_limits<double>::max(), false, "a rate");
  b.pitch_rate = rates_source->value[0];
  b.roll_rate = rates_source->value[1];
  return b;
}

Interval load_interval(const YamlValue& v, bool non_negative_min) {
  const YamlMap m = v.map({"min", "max"});
  Interval iv;
  if (auto lo = m.find("min")) iv.min = non_negative_min ? lo->non_negative() : lo->number();
  if (auto hi = m.find("max")) {
    iv.max = hi->number();
    if (!(iv.max >= iv.min)) {
      hi->expected("a maximum >= min = " + fmt(iv.min) + " (inverted bounds)");
    }
  }
  if (!m.has("min") && !m.has("max")) v.fail("expected at least one of 'min' and 'max'");
  return iv;
}

// {min: [a, b], max: [c, d]} for a pair, optionally in degrees; fills two intervals.
void load_pair_interval(const YamlValue& v, double scale, double limit, const std::string& unit,
                        Interval* first, Interval* second) {
  const YamlMap m = v.map({"min", "max"});
  if (!m.has("min") && !m.has("max")) v.fail("expected at least one of 'min' and 'max'");
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(-kUnbounded);
  Eigen::Vector2d hi = Eigen::Vector2d::Constant(kUnbounded);
  auto check_limit = [&](const YamlValue& list, const Eigen::Vector2d& raw) {
    for (int i = 0; i < 2; ++i) {
      if (std::abs(raw[i]) > limit) {
        list.item(static_cast<std::size_t>(i))
            .expected("a value in [" + fmt(-limit) + ", " + fmt(limit) + "] " + unit);
      }
    }
  };
  if (auto l = m.find("min")) {
    const Eigen::Vector2d raw = l->numbers(2);
    check_limit(*l, raw);
    lo = raw * scale;
  }
  if (auto h = m.find("max")) {
    const Eigen::Vector2d raw = h->numbers(2);
    check_limit(*h, raw);
    hi = raw * scale;
    for (int i = 0; i < 2; ++i) {
      if (!(hi[i] >= lo[i])) {
        h->item(static_cast<std::size_t>(i))
            .expected("a maximum >= min = " + fmt(lo[i] / scale) + " " + unit +
                      " (inverted bounds)");
      }
    }
  }
  *first = Interval{lo[0], hi[0]};
  *second = Interval{lo[1], hi[1]};
}

struct BoundsSources {
  std::optional<YamlValue> position;
};

BoundsSpec load_bounds(const YamlValue& v, BoundsSources* sources) {
  const YamlMap m = v.map({"position", "position_mode", "attitude", "attitude_deg", "rates",
                           "rates_deg", "thrust", "torques", "speed", "min_lift_acceleration"});
  BoundsSpec b;
  if (auto p = m.find("position")) {
    sources->position = p;
    const YamlMap pm = p->map({"min", "max"});
    if (!pm.has("min") && !pm.has("max")) p->fail("expected at least one of 'min' and 'max'");
    if (auto lo = pm.find("min")) b.position_min = vec3(*lo);
    if (auto hi = pm.find("max")) {
      b.position_max = vec3(*hi);
      for (int i = 0; i < 3; ++i) {
        if (!(b.position_max[i] >= b.position_min[i])) {
          hi->item(static_cast<std::size_t>(i))
              .expected("a maximum >= min = " + fmt(b.position_min[i]) + " m (inverted bounds)");
        }
      }
    }
  }
  if (auto mode = m.find("position_mode")) {
    b.position_mode = mode->choice({"control_points", "collocation_points"}) == "control_points"
                          ? PositionBoundMode::kControlPoints
                          : PositionBoundMode::kCollocationPoints;
  }
  m.exclusive("attitude", "attitude_deg");
  if (auto a = m.find("attitude")) load_pair_interval(*a, 1.0, kPi / 2, "rad", &b.pitch, &b.roll);
  if (auto a = m.find("attitude_deg")) {
    load_pair_interval(*a, kDegree, 90.0, "deg", &b.pitch, &b.roll);
  }
  m.exclusive("rates", "rates_deg");
  const double big = std::numeric_limits<double>::max();
  if (auto r = m.find("rates"))
    load_pair_interval(*r, 1.0, big, "rad/s", &b.pitch_rate, &b.roll_rate);
  if (auto r = m.find("rates_deg")) {
    load_pair_interval(*r, kDegree, big, "deg/s", &b.pitch_rate, &b.roll_rate);
  }
  if (auto t = m.find("thrust")) b.thrust = load_interval(*t, true);
  if (auto t = m.find("torques")) {
    load_pair_interval(*t, 1.0, big, "N m", &b.pitch_torque, &b.roll_torque);
  }
  if (auto s = m.find("speed")) {
    const YamlMap sm = s->map({"max"});
    b.max_speed = sm.at("max").positive();
  }
  if (auto l = m.find("min_lift_acceleration")) b.min_lift_acceleration = l->positive();
  return b;
}

// `motion`: {velocity: [vx, vy, vz]} from `center` at t0, or {path: {x, y, z}} expressions of t
// (the centre's displacement from `center`), exactly one of the two.
ObstacleMotion load_motion(const YamlValue& v, double t0, double horizon_hint) {
  const YamlMap m = v.map({"velocity", "path"});
  m.exclusive("velocity", "path");
  if (auto vel = m.find("velocity")) return ObstacleMotion::constant_velocity(vec3(*vel), t0);
  const auto path = m.find("path");
  if (!path) v.expected("a mapping with velocity: [vx, vy, vz] or path: {x, y, z}");
  const YamlMap pm = path->map({"x", "y", "z"});
  std::array<std::string, 3> texts{"0", "0", "0"};
  static const char* const kAxis[3] = {"x", "y", "z"};
  for (std::size_t a = 0; a < 3; ++a) {
    if (auto e = pm.find(kAxis[a])) texts[a] = e->text();
  }
  ObstaclePath f;
  try {
    f = expression_obstacle_path(texts, path->path());
  } catch (const Error& err) {
    // name the axis whose expression is wrong (the expression's own message names it too)
    std::string what = err.what();
    for (std::size_t a = 0; a < 3; ++a) {
      const std::string prefix = path->path() + "." + kAxis[a] + ": ";
      if (what.compare(0, prefix.size(), prefix) == 0) {
        pm.at(kAxis[a]).fail(what.substr(prefix.size()));
      }
    }
    path->fail(what);
  }
  for (int k = 0; k <= 4; ++k) {
    const double t = t0 + 0.25 * k * horizon_hint;
    const ObstaclePathSample s = f(t);
    if (!s.displacement.allFinite() || !s.velocity.allFinite() || !s.acceleration.allFinite()) {
      path->fail("expected expressions with finite values, got a non-finite value at t = " +
                 fmt(t) + " s");
    }
  }
  std::string description = "path (" + texts[0] + ", " + texts[1] + ", " + texts[2] + ")";
  return ObstacleMotion::along(std::move(f), std::move(description));
}

Superellipsoid load_obstacle(const YamlValue& v, std::size_t index, double t0,
                             double horizon_hint) {
  const YamlMap m = v.map({"name", "center", "semi_axes", "exponents", "motion"});
  Superellipsoid ob;
  ob.name = m.has("name") ? m.at("name").text() : "obstacle " + std::to_string(index + 1);
  ob.center = vec3(m.at("center"));
  const YamlValue axes = m.at("semi_axes");
  ob.semi_axes = vec3(axes);
  for (int i = 0; i < 3; ++i) {
    if (!(ob.semi_axes[i] > 0.0)) {
      axes.item(static_cast<std::size_t>(i)).expected("a semi-axis > 0 [m]");
    }
  }
  if (auto e = m.find("exponents")) {
    ob.exponents = vec3(*e);
    for (int i = 0; i < 3; ++i) {
      if (!(ob.exponents[i] >= limits::kMinObstacleExponent &&
            ob.exponents[i] <= limits::kMaxObstacleExponent)) {
        e->item(static_cast<std::size_t>(i))
            .expected("an exponent in [2, 100] (twice differentiable)");
      }
    }
  }
  if (auto motion = m.find("motion")) ob.motion = load_motion(*motion, t0, horizon_hint);
  return ob;
}

void load_cost(const YamlMap& m, PlanningProblem* p) {
  const YamlValue cost = m.at("cost");
  const std::string c =
      cost.choice({"min_jerk", "min_snap", "min_acceleration", "min_time", "min_effort"});
  if (c == "min_acceleration" || c == "min_jerk" || c == "min_snap") {
    p->cost.kind = CostKind::kMinDerivative;
    p->cost.derivative_order = c == "min_acceleration" ? 2 : (c == "min_jerk" ? 3 : 4);
  } else if (c == "min_time") {
    p->cost.kind = CostKind::kMinTime;
  } else {
    p->cost.kind = CostKind::kMinEffort;
  }
  if (auto w = m.find("effort_weights")) {
    const YamlValue& wv = *w;
    p->cost.effort_weights = vec3(wv);
    for (int i = 0; i < 3; ++i) {
      if (!(p->cost.effort_weights[i] >= 0.0)) {
        wv.item(static_cast<std::size_t>(i)).expected("a weight >= 0");
      }
    }
    if (p->cost.effort_weights.sum() <= 0.0) wv.expected("at least one positive weight");
  }
  if (auto q = m.find("effort_quadrature_points")) {
    p->cost.effort_quadrature_points = integer_in(*q, limits::kEffortQuadraturePoints);
  }
}

void load_horizon(const YamlMap& m, PlanningProblem* p) {
  const YamlValue h = m.at("horizon");
  if (h.is_map()) {
    const YamlMap hm = h.map({"min", "max", "initial"});
    p->horizon.free = true;
    p->horizon.min = hm.at("min").positive();
    const YamlValue hi = hm.at("max");
    p->horizon.max = hi.positive();
    if (!(p->horizon.max > p->horizon.min)) {
      hi.expected("a maximum horizon > min = " + fmt(p->horizon.min) + " s (inverted bounds)");
    }
    if (p->horizon.max > limits::kMaxHorizon)
      hi.expected("a horizon <= " + fmt(limits::kMaxHorizon) + " s");
    if (auto init = hm.find("initial")) {
      p->horizon.duration = init->positive();
      if (p->horizon.duration < p->horizon.min || p->horizon.duration > p->horizon.max) {
        init->expected("an initial horizon in [min, max] = [" + fmt(p->horizon.min) + ", " +
                       fmt(p->horizon.max) + "] s");
      }
    } else {
      p->horizon.duration = std::clamp(HorizonSpec{}.duration, p->horizon.min, p->horizon.max);
    }
    if (p->cost.kind == CostKind::kMinDerivative) {
      h.fail(
          "a free horizon {min, max, initial} needs cost min_time or min_effort (a derivative "
          "cost always prefers the longest horizon); give a number of seconds");
    }
  } else {
    if (p->cost.kind == CostKind::kMinTime) {
      h.expected("a free horizon {min, max, initial} for cost min_time");
    }
    p->horizon.free = false;
    p->horizon.duration = h.positive();
    if (p->horizon.duration > limits::kMaxHorizon)
      h.expected("a horizon <= " + fmt(limits::kMaxHorizon) + " s");
  }
}

void check_point_in_box(const YamlValue& src, const Eigen::Vector3d& point, const BoundsSpec& b,
                        const std::string& what) {
  static const char* axis_name[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    if (point[i] < b.position_min[i] - kBoxTolerance ||
        point[i] > b.position_max[i] + kBoxTolerance) {
      src.fail("expected " + what + " inside plan.bounds.position, got " + fmt_vec(point) + " (" +
               axis_name[i] + " = " + fmt(point[i]) + " outside [" + fmt(b.position_min[i]) + ", " +
               fmt(b.position_max[i]) + "])");
    }
  }
}

void check_point_clear(const YamlValue& src, const Eigen::Vector3d& point,
                       const std::vector<Superellipsoid>& obstacles, const SafetyMargin& margin,
                       const std::string& what, double time) {
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    // a moving obstacle where it is at `time` (the start or the arrival)
    const ConstraintSurface s =
        constraint_surface(obstacles[k].moving() ? obstacles[k].at(time) : obstacles[k], margin);
    const double h = level_set<PowerMethod::kStdPow>(s, point[0], point[1], point[2]);
    if (!(h >= 0.0)) {
      const double depth = -signed_distance(s, point);
      src.fail("expected " + what + " outside every obstacle and its safety margin, got " +
               fmt_vec(point) + ", " + fmt(depth) + " m inside '" + obstacles[k].name +
               "' (plan.obstacles[" + std::to_string(k) + "], constraint value " + fmt(h) + ")");
    }
  }
}

void check_angles_in_bounds(const AnglePair& a, const Interval& pitch, const Interval& roll,
                            const std::string& what) {
  if (!a.source) return;
  const Interval iv[2] = {pitch, roll};
  static const char* names[2] = {"pitch", "roll"};
  const double scale = a.degrees ? 1.0 / kDegree : 1.0;
  for (int i = 0; i < 2; ++i) {
    if (a.value[i] < iv[i].min - kBoxTolerance || a.value[i] > iv[i].max + kBoxTolerance) {
      a.source->fail("expected a " + std::string(names[i]) + " " + what + " inside the bounds [" +
                     fmt(iv[i].min * scale) + ", " + fmt(iv[i].max * scale) + "], got " +
                     fmt(a.value[i] * scale));
    }
  }
}

void check_sizes(const YamlMap& plan, const PlanningProblem& p) {
  const double points = p.collocation.points;
  const double obstacles = static_cast<double>(p.obstacles.size());
  const double nonzeros = limits::jacobian_nonzeros(p);
  if (nonzeros > limits::kMaxJacobianNonzeros) {
    const YamlValue src = plan.find("collocation") ? *plan.find("collocation") : plan.self();
    std::ostringstream s;
    s.precision(2);
    s << "the NLP is too large: about " << std::scientific << nonzeros
      << " Jacobian nonzeros (limit " << limits::kMaxJacobianNonzeros << "), from " << points
      << " collocation points, " << obstacles << " obstacles and spline order " << p.spline.order;
    src.fail(s.str());
  }
  const double dense = limits::verification_points(p);
  if (dense > limits::kMaxVerificationPoints) {
    const YamlValue src = plan.find("verify") ? *plan.find("verify") : plan.self();
    src.fail("the dense verification grid is too large: " + fmt(dense) + " points (limit " +
             fmt(limits::kMaxVerificationPoints) + "); lower verify.points_per_interval");
  }
}

PlanningProblem load_plan(const YamlValue& v, const VehicleParameters& vehicle,
                          const std::string& name, bool require_flat, PlannerOptions* tuning) {
  const YamlMap m =
      v.map({"horizon", "t0", "cost", "effort_weights", "effort_quadrature_points", "spline",
             "collocation", "start", "goal", "bounds", "obstacles", "safety_margin", "method",
             "initial_guess", "solver", "verify", "screening"});
  if (auto sc = m.find("screening")) {
    const YamlMap sm = sc->map({"obstacle_distance", "lift", "predict_rows"});
    if (auto d = sm.find("obstacle_distance"))
      tuning->obstacle_screening_distance = d->non_negative();
    if (auto l = sm.find("lift")) tuning->screen_lift = l->boolean();
    if (auto r = sm.find("predict_rows")) tuning->predict_rows = r->boolean();
  }
  PlanningProblem p;
  p.name = name;
  p.vehicle = vehicle;
  if (auto t0 = m.find("t0")) p.t0 = t0->number();
  load_cost(m, &p);
  load_horizon(m, &p);

  if (auto s = m.find("spline")) {
    const YamlMap sm = s->map({"intervals", "order", "smoothness"});
    p.spline.intervals = integer_in(sm.at("intervals"), limits::kSplineIntervals);
    const YamlValue order = sm.at("order");
    p.spline.order = integer_in(order, limits::kSplineOrder);
    const YamlValue smooth = sm.at("smoothness");
    const long long smoothness = smooth.integer(limits::kMinSplineSmoothness, kNoMax);
    if (smoothness >= p.spline.order) {
      smooth.expected("an integer in [" + std::to_string(limits::kMinSplineSmoothness) + ", " +
                      std::to_string(p.spline.order - 1) +
                      "] (smoothness < order = " + std::to_string(p.spline.order) + ")");
    }
    p.spline.smoothness = static_cast<int>(smoothness);
    const long long nc =
        KnotVector::control_point_count(p.spline.intervals, p.spline.order, p.spline.smoothness);
    if (nc > limits::kControlPoints.max) {
      s->fail("too many control points: " + std::to_string(nc) + " per axis (limit " +
              std::to_string(limits::kControlPoints.max) + ")");
    }
    if (nc < limits::kControlPoints.min) {
      s->fail(
          "expected at least 8 control points per axis (the 8 boundary conditions on x and "
          "y), got N (r - s) + s = " +
          std::to_string(nc));
    }
  }
  if (auto c = m.find("collocation")) {
    const YamlMap cm = c->map({"points", "nodes"});
    const long long min_points = limits::min_collocation_points(p.spline.intervals);
    p.collocation.points =
        static_cast<int>(cm.at("points").integer(min_points, limits::kMaxCollocationPoints));
    if (auto nodes = cm.find("nodes")) {
      p.collocation.nodes = nodes->choice({"chebyshev_gauss_lobatto", "uniform"}) == "uniform"
                                ? NodeDistribution::kUniform
                                : NodeDistribution::kChebyshevGaussLobatto;
    }
  } else if (p.collocation.points < limits::min_collocation_points(p.spline.intervals)) {
    v.fail("expected a collocation section with at least " +
           std::to_string(limits::min_collocation_points(p.spline.intervals)) + " points");
  }

  std::optional<YamlValue> start_pos, goal_pos;
  AnglePair start_att, start_rates, goal_att, goal_rates;
  p.start = load_boundary(m.at("start"), &start_pos, &start_att, &start_rates);
  p.goal = load_boundary(m.at("goal"), &goal_pos, &goal_att, &goal_rates);

  BoundsSources bounds_sources;
  if (auto b = m.find("bounds")) p.bounds = load_bounds(*b, &bounds_sources);

  if (auto obs = m.find("obstacles")) {
    if (!obs->is_null()) {
      const auto items = obs->items(0, limits::kMaxObstacles);
      for (std::size_t k = 0; k < items.size(); ++k)
        p.obstacles.push_back(load_obstacle(items[k], k, p.t0, p.horizon.duration));
    }
  }
  if (auto sm = m.find("safety_margin")) {
    const YamlMap mm = sm->map({"value", "kind"});
    p.safety_margin.value = mm.at("value").non_negative();
    if (auto kind = mm.find("kind")) {
      p.safety_margin.kind = kind->choice({"level_set", "distance"}) == "distance"
                                 ? SafetyMarginKind::kDistance
                                 : SafetyMarginKind::kLevelSet;
    }
  }
  if (auto method = m.find("method")) {
    p.method = method->choice({"flat", "full_collocation"}) == "flat"
                   ? PlanningMethod::kFlat
                   : PlanningMethod::kFullCollocation;
    if (require_flat && p.method != PlanningMethod::kFlat) {
      method->fail("flatquad-track tracks flat plans (B-splines): expected flat, got " +
                   method->text() + " (plan with flatquad-plan instead)");
    }
  }
  if (auto ig = m.find("initial_guess")) {
    const YamlMap gm = ig->map({"kind", "waypoints", "multi_start", "seed", "abandon_margin"});
    if (auto a = gm.find("abandon_margin")) tuning->abandon_start_margin = a->non_negative();
    if (auto w = gm.find("waypoints")) {
      for (const auto& item : w->items(1, limits::kMaxWaypoints)) {
        p.initial_guess.waypoints.push_back(vec3(item));
      }
      p.initial_guess.kind = InitialGuessKind::kWaypoints;
    }
    if (auto kind = gm.find("kind")) {
      const std::string k = kind->choice({"straight_line", "waypoints", "obstacle_free"});
      const bool waypoints = k == "waypoints";
      p.initial_guess.kind = waypoints              ? InitialGuessKind::kWaypoints
                             : k == "obstacle_free" ? InitialGuessKind::kObstacleFree
                                                    : InitialGuessKind::kStraightLine;
      if (waypoints && p.initial_guess.waypoints.empty()) {
        ig->fail("missing required key 'waypoints' (initial_guess.kind is waypoints)");
      }
    }
    if (auto ms = gm.find("multi_start"))
      p.initial_guess.multi_start = integer_in(*ms, limits::kMultiStart);
    if (auto seed = gm.find("seed")) {
      p.initial_guess.seed = static_cast<unsigned>(seed->integer(0, 4294967295LL));
    }
  }
  if (auto s = m.find("solver")) {
    const YamlMap sm = s->map({"name", "tolerance", "constraint_tolerance", "max_iterations",
                               "max_seconds", "print_level", "nlopt_algorithm", "derivative_test",
                               "mu_strategy", "mu_oracle", "linear_solver"});
    if (auto n = sm.find("name")) p.solver.name = n->choice(names(nlp::kSolverNames));
    if (auto t = sm.find("tolerance")) p.solver.tolerance = t->positive();
    if (auto t = sm.find("constraint_tolerance")) p.solver.constraint_tolerance = t->positive();
    if (auto it = sm.find("max_iterations")) {
      p.solver.max_iterations = integer_in(*it, limits::kSolverIterations);
    }
    if (auto t = sm.find("max_seconds")) p.solver.max_seconds = t->positive();
    if (auto pl = sm.find("print_level"))
      p.solver.print_level = integer_in(*pl, limits::kPrintLevel);
    if (auto a = sm.find("nlopt_algorithm")) {
      p.solver.nlopt_algorithm = a->choice(names(nlp::kNloptAlgorithms));
    }
    if (auto d = sm.find("derivative_test")) p.solver.derivative_test = d->boolean();
    if (auto mu = sm.find("mu_strategy")) {
      p.solver.ipopt_mu_strategy = mu->choice(names(nlp::kIpoptMuStrategies));
    }
    if (auto mo = sm.find("mu_oracle")) {
      p.solver.ipopt_mu_oracle = mo->choice(names(nlp::kIpoptMuOracles));
    }
    if (auto ls = sm.find("linear_solver")) {
      p.solver.ipopt_linear_solver = ls->choice(names(nlp::kIpoptLinearSolvers));
    }
  }
  if (auto vs = m.find("verify")) {
    const YamlMap vm = vs->map({"points_per_interval", "refine", "max_refinements", "tolerance",
                                "on_violation", "warm_start_multipliers", "obstacle_window"});
    if (auto w = vm.find("warm_start_multipliers")) tuning->warm_start_multipliers = w->boolean();
    if (auto w = vm.find("obstacle_window")) tuning->obstacle_refinement_window = w->non_negative();
    if (auto n = vm.find("points_per_interval")) {
      p.verify.points_per_interval = integer_in(*n, limits::kPointsPerInterval);
    }
    if (auto r = vm.find("refine")) p.verify.refine = r->boolean();
    if (auto r = vm.find("max_refinements"))
      p.verify.max_refinements = integer_in(*r, limits::kMaxRefinements);
    if (auto t = vm.find("tolerance")) p.verify.tolerance = t->non_negative();
    if (auto o = vm.find("on_violation")) {
      p.verify.on_violation =
          o->choice({"fail", "warn"}) == "fail" ? OnViolation::kFail : OnViolation::kWarn;
    }
  }

  check_sizes(m, p);

  // Consistency of the boundary states with the bounds and obstacles.
  check_point_in_box(*start_pos, p.start.position, p.bounds, "a start position");
  check_point_in_box(*goal_pos, p.goal.position, p.bounds, "a goal position");
  check_point_clear(*start_pos, p.start.position, p.obstacles, p.safety_margin, "a start position",
                    p.t0);
  check_point_clear(*goal_pos, p.goal.position, p.obstacles, p.safety_margin, "a goal position",
                    p.t0 + p.horizon.duration);
  check_angles_in_bounds(start_att, p.bounds.pitch, p.bounds.roll, "angle");
  check_angles_in_bounds(goal_att, p.bounds.pitch, p.bounds.roll, "angle");
  check_angles_in_bounds(start_rates, p.bounds.pitch_rate, p.bounds.roll_rate, "rate");
  check_angles_in_bounds(goal_rates, p.bounds.pitch_rate, p.bounds.roll_rate, "rate");
  if (p.start.velocity.norm() > p.bounds.max_speed) {
    m.at("start")
        .map({"position", "velocity", "attitude", "attitude_deg", "rates", "rates_deg"})
        .at("velocity")
        .fail("expected a speed <= plan.bounds.speed.max = " + fmt(p.bounds.max_speed) +
              " m/s, got " + fmt(p.start.velocity.norm()));
  }
  if (p.goal.velocity.norm() > p.bounds.max_speed) {
    m.at("goal")
        .map({"position", "velocity", "attitude", "attitude_deg", "rates", "rates_deg"})
        .at("velocity")
        .fail("expected a speed <= plan.bounds.speed.max = " + fmt(p.bounds.max_speed) +
              " m/s, got " + fmt(p.goal.velocity.norm()));
  }
  return p;
}

// ---- track -------------------------------------------------------------------------------------

// Poles given as numbers (real) or [re, im] pairs (a conjugate pair), at most max_items entries;
// each in the open left half plane.
std::vector<std::complex<double>> pole_list(const YamlValue& v, std::size_t max_items) {
  std::vector<std::complex<double>> poles;
  for (const auto& item : v.items(1, max_items)) {
    if (item.is_sequence()) {
      const Eigen::Vector2d ri = item.numbers(2);
      if (!(ri[0] < 0.0)) item.expected("a pole pair [re, im] with re < 0 (Hurwitz)");
      if (ri[1] == 0.0)
        item.expected("a pole pair [re, im] with im != 0 (a number for a real pole)");
      poles.emplace_back(ri[0], ri[1]);
      poles.emplace_back(ri[0], -ri[1]);
    } else {
      const double re = item.number();
      if (!(re < 0.0)) item.expected("a real pole < 0 (Hurwitz)");
      poles.emplace_back(re, 0.0);
    }
  }
  return poles;
}

// Gains (K_i1, ..., K_iN) from poles given as numbers (real) or [re, im] pairs (a conjugate pair).
template <std::size_t N>
std::array<double, N> gains_from_poles(const YamlValue& v) {
  const std::vector<std::complex<double>> poles = pole_list(v, N);
  if (poles.size() != N) {
    v.expected(std::to_string(N) +
               " poles (numbers for real poles, [re, im] for a conjugate pair)");
  }
  std::array<std::complex<double>, N> p{};
  std::copy(poles.begin(), poles.end(), p.begin());
  try {
    return poles_to_gains(p, v.path());
  } catch (const Error& e) {
    v.fail(e.what());
  }
}

template <std::size_t N>
std::array<double, N> gain_list(const YamlValue& v) {
  const Eigen::VectorXd g = v.numbers(static_cast<int>(N));
  std::array<double, N> k{};
  for (std::size_t i = 0; i < N; ++i) k[i] = g[static_cast<Eigen::Index>(i)];
  if (!is_hurwitz(k)) {
    std::ostringstream poles;
    for (const auto& p : gains_to_poles(k)) {
      poles << " " << fmt(p.real()) << (p.imag() >= 0 ? "+" : "") << fmt(p.imag()) << "i";
    }
    v.fail(std::string("expected Hurwitz gains (error polynomial ") +
           (N == 4 ? "s^4 + K4 s^3 + K3 s^2 + K2 s + K1" : "s^2 + K2 s + K1") +
           " with all roots in the open left half plane), got " + fmt_vec(g) + " with poles" +
           poles.str());
  }
  return k;
}

State load_offset(const YamlValue& v) {
  const YamlMap m =
      v.map({"position", "velocity", "attitude", "attitude_deg", "rates", "rates_deg"});
  using namespace state_index;
  State x = State::Zero();
  if (auto p = m.find("position")) {
    const Eigen::Vector3d d = vec3(*p);
    x[kX] = d[0];
    x[kY] = d[1];
    x[kZ] = d[2];
  }
  if (auto p = m.find("velocity")) {
    const Eigen::Vector3d d = vec3(*p);
    x[kVx] = d[0];
    x[kVy] = d[1];
    x[kVz] = d[2];
  }
  const AnglePair a = angle_pair(m, "attitude", kPi / 2, true, "an angle offset");
  x[kTheta] = a.value[0];
  x[kPhi] = a.value[1];
  const AnglePair r = angle_pair(m, "rates", std::numeric_limits<double>::max(), false, "a rate");
  x[kThetaDot] = r.value[0];
  x[kPhiDot] = r.value[1];
  return x;
}

// `track.plant.actuator`: the rotors. Values are mapped as written; RotorOptions::validate (via
// validate_simulation_options) checks them.
RotorOptions load_actuator(const YamlValue& v) {
  const YamlMap m =
      v.map({"layout", "torque_ratio", "thrust_min", "thrust_max", "lag", "lag_up", "lag_down"});
  RotorOptions o;
  if (auto l = m.find("layout"))
    o.layout = l->choice({"x", "plus"}) == "plus" ? RotorLayout::kPlus : RotorLayout::kX;
  if (auto c = m.find("torque_ratio")) o.torque_ratio = c->number();
  if (auto f = m.find("thrust_min")) o.thrust_min = f->number();
  if (auto f = m.find("thrust_max")) o.thrust_max = f->number();
  m.exclusive("lag", "lag_up");
  m.exclusive("lag", "lag_down");
  if (auto l = m.find("lag")) o.lag_up = o.lag_down = l->number();
  if (auto l = m.find("lag_up")) o.lag_up = l->number();
  if (auto l = m.find("lag_down")) o.lag_down = l->number();
  return o;
}

// A signed scalar given in `key` (SI) or `key_deg` (degrees -> radians).
std::optional<double> signed_angle(const YamlMap& m, const std::string& key) {
  m.exclusive(key, key + "_deg");
  if (auto v = m.find(key)) return v->number();
  if (auto v = m.find(key + "_deg")) return v->number() * kDegree;
  return std::nullopt;
}

void load_plant(const YamlValue& v, double horizon_hint, TrackSpec* t) {
  const YamlMap m =
      v.map({"arm_length_error", "disturbances", "noise", "initial_offset", "model", "actuator",
             "measurement_delay", "input_delay", "inertia_products", "yaw_loop", "initial_yaw",
             "initial_yaw_deg", "initial_yaw_rate", "initial_yaw_rate_deg"});
  if (auto a = m.find("arm_length_error")) {
    t->plant.arm_length_error = a->number();
    if (!(t->plant.arm_length_error > -1.0 && t->plant.arm_length_error <= 10.0)) {
      a->expected("a relative arm-length error in (-1, 10] (true l = l (1 + value))");
    }
  }
  if (auto d = m.find("disturbances")) {
    const YamlMap dm = d->map({"x", "y", "z", "theta", "phi"});
    const std::array<double, 5> probes{0.0, 0.25 * horizon_hint, 0.5 * horizon_hint,
                                       0.75 * horizon_hint, horizon_hint};
    for (std::size_t i = 0; i < 5; ++i) {
      auto e = dm.find(kDisturbanceChannels[i]);
      if (!e) continue;
      const std::string text = e->text();
      try {
        const DisturbanceExpression expression(text, e->path(), t->disturbance_constants);
        for (double t : probes) {
          const double value = expression(t);
          if (!std::isfinite(value)) {
            e->fail("expected an expression with finite values, got '" + text +
                    "' = " + fmt(value) + " at t = " + fmt(t) + " s");
          }
        }
      } catch (const InputError&) {
        throw;
      } catch (const Error& err) {
        // DisturbanceExpression names the key itself: keep only what follows it.
        std::string what = err.what();
        const std::string prefix = e->path() + ": ";
        if (what.compare(0, prefix.size(), prefix) == 0) what = what.substr(prefix.size());
        e->fail(what);
      }
      t->disturbance_expressions[i] = text;
    }
  }
  if (auto n = m.find("noise")) {
    const YamlMap nm = n->map(
        {"position", "velocity", "attitude", "attitude_deg", "rates", "rates_deg", "seed", "rate"});
    if (auto p = nm.find("position")) t->plant.noise.position = p->non_negative();
    if (auto p = nm.find("velocity")) t->plant.noise.velocity = p->non_negative();
    if (auto a = angle_scalar(nm, "attitude")) t->plant.noise.attitude = *a;
    if (auto r = angle_scalar(nm, "rates")) t->plant.noise.rates = *r;
    if (auto s = nm.find("seed"))
      t->plant.noise.seed = static_cast<unsigned>(s->integer(0, 4294967295LL));
    if (auto r = nm.find("rate")) t->plant.noise.rate = r->positive();
  }
  if (auto o = m.find("initial_offset")) t->plant.initial_offset = load_offset(*o);
  if (auto x = m.find("model")) {
    t->plant.model = x->choice({"paper", "rigid_body"}) == "rigid_body" ? PlantModel::kRigidBody
                                                                        : PlantModel::kPaper;
  }
  if (auto a = m.find("actuator")) {
    t->plant.has_actuator = true;
    t->plant.actuator = load_actuator(*a);
  }
  if (auto d = m.find("measurement_delay")) t->plant.measurement_delay = d->number();
  if (auto d = m.find("input_delay")) t->plant.input_delay = d->number();
  // The rigid body's keys.
  const bool rigid = t->plant.model == PlantModel::kRigidBody;
  for (const char* key : {"inertia_products", "yaw_loop", "initial_yaw", "initial_yaw_deg",
                          "initial_yaw_rate", "initial_yaw_rate_deg"}) {
    if (auto k = m.find(key); k && !rigid) {
      k->fail("needs model: rigid_body (the paper's plant has no yaw and a diagonal inertia)");
    }
  }
  RigidBodyOptions& rb = t->plant.rigid_body;
  if (auto p = m.find("inertia_products")) rb.inertia_products = vec3(*p);
  if (auto y = m.find("yaw_loop")) {
    const YamlMap ym = y->map({"bandwidth"});
    if (auto b = ym.find("bandwidth")) rb.yaw_loop.bandwidth = b->number();
  }
  if (auto a = signed_angle(m, "initial_yaw")) rb.initial_yaw = *a;
  if (auto r = signed_angle(m, "initial_yaw_rate")) rb.initial_yaw_rate = *r;
}

// The library's checks name the key of a bad value ("plant.actuator.lag_up: expected ...",
// relative to `track`): the message points at that key in the file (or at the deepest part of
// its path that the file has) and keeps what follows the key.
[[noreturn]] void fail_at_library_key(const YamlValue& track, const std::string& what) {
  const std::size_t colon = what.find(": ");
  if (colon == std::string::npos) track.fail(what);
  const std::string key = what.substr(0, colon);
  YamlValue at = track;
  std::istringstream parts(key);
  std::string part;
  while (std::getline(parts, part, '.')) {
    std::optional<YamlValue> next;
    if (at.is_map()) next = at.open_map().find(part);
    if (!next) at.fail(child_path("track", key) + ": " + what.substr(colon + 2));
    at = *next;
  }
  at.fail(what.substr(colon + 2));
}

// `track.compensation`: what every law of the run knows of the vehicle (CompensationOptions).
// `plant` copies the plant's rotors and delays (the law knows the vehicle as it is); a mapping
// gives them one by one, with the same `actuator` keys as track.plant.actuator. Needs the plant
// section first (load_track reads it before).
void load_compensation(const YamlValue& v, TrackSpec* t) {
  CompensationOptions& c = t->compensation;
  if (v.is_scalar()) {
    v.choice({"plant"});
    c.actuator_model = t->plant.has_actuator;
    c.actuator = t->plant.actuator;
    c.measurement_delay = t->plant.measurement_delay;
    c.input_delay = t->plant.input_delay;
    c.rigid_body = t->plant.model == PlantModel::kRigidBody;
    return;
  }
  const YamlMap m =
      v.map({"actuator", "measurement_delay", "input_delay", "lead", "lead_gain", "lead_collective",
             "lead_step", "prediction_step", "observer_lag", "estimate_derivatives", "rigid_body"});
  if (auto a = m.find("actuator")) {
    c.actuator_model = true;
    if (a->is_scalar()) {
      a->choice({"plant"});
      if (!t->plant.has_actuator) a->fail("the plant has no actuator (track.plant.actuator)");
      c.actuator = t->plant.actuator;
    } else {
      c.actuator = load_actuator(*a);
    }
  }
  if (auto d = m.find("measurement_delay")) c.measurement_delay = d->number();
  if (auto d = m.find("input_delay")) c.input_delay = d->number();
  if (auto b = m.find("lead")) c.lead = b->boolean();
  if (auto g = m.find("lead_gain")) c.lead_gain = g->number_in(0.0, 1.0, "a gain in [0, 1]");
  if (auto b = m.find("lead_collective")) c.lead_collective = b->boolean();
  if (auto h = m.find("lead_step")) c.lead_step = h->number();
  if (auto h = m.find("prediction_step")) c.prediction_step = h->number();
  if (auto l = m.find("observer_lag")) c.observer_lag = l->non_negative();
  if (auto b = m.find("estimate_derivatives")) c.estimate_derivatives = b->boolean();
  if (auto b = m.find("rigid_body")) c.rigid_body = b->boolean();
}

void load_integrator(const YamlValue& v, TrackSpec* t) {
  const YamlMap m = v.map({"rtol", "atol", "output_rate", "control_rate", "max_steps", "max_step",
                           "duration", "method", "sampled_method"});
  auto& io = t->simulation.integrator;
  if (auto r = m.find("rtol")) io.relative_tolerance = r->number_in(1e-14, 1e-1, "a tolerance");
  if (auto a = m.find("atol")) io.absolute_tolerance = a->number_in(1e-16, 1.0, "a tolerance");
  if (auto s = m.find("max_steps")) io.max_steps = static_cast<long>(s->integer(1, 1000000000));
  if (auto s = m.find("max_step")) io.max_step = s->positive();
  if (auto meth = m.find("method")) io.use_bdf = meth->choice({"bdf", "adams"}) == "bdf";
  if (auto sm = m.find("sampled_method")) {
    t->simulation.sampled_integrator = sm->choice({"dormand_prince", "cvode"}) == "cvode"
                                           ? SampledIntegrator::kCvode
                                           : SampledIntegrator::kDormandPrince;
  }
  if (auto r = m.find("output_rate")) t->simulation.output_rate = r->positive();
  if (auto c = m.find("control_rate")) {
    if (c->is_scalar() && c->text() == "continuous") {
      t->simulation.control_rate = 0.0;
    } else {
      if (!c->is_scalar()) c->expected("'continuous' or a rate in Hz");
      try {
        t->simulation.control_rate = c->positive();
      } catch (const InputError&) {
        c->expected("'continuous' or a rate > 0 in Hz");
      }
    }
  }
  if (auto d = m.find("duration")) t->simulation.duration = d->positive();
}

// One observer design: {bandwidth: w} or {poles: [...]}, with an optional order (the number of
// poles is order + 1; given poles fix the order when it is absent).
ObserverChannelOptions load_observer_channel(const YamlValue& v, ObserverChannelOptions o) {
  const YamlMap m = v.map({"bandwidth", "poles", "order"});
  m.exclusive("bandwidth", "poles");
  if (auto order = m.find("order"))
    o.order = static_cast<int>(order->integer(1, kMaxObserverOrder));
  if (auto b = m.find("bandwidth")) {
    o.bandwidth = b->positive();
    o.poles_given = false;
  }
  if (auto p = m.find("poles")) {
    const std::vector<std::complex<double>> poles = pole_list(*p, kMaxObserverChannelStates);
    const std::size_t n = poles.size();
    if (m.find("order")) {
      if (n != static_cast<std::size_t>(o.order) + 1) {
        p->expected(std::to_string(o.order + 1) + " poles for order " + std::to_string(o.order) +
                    " (order + 1; numbers for real poles, [re, im] for a conjugate pair)");
      }
    } else if (n < 2 || n > static_cast<std::size_t>(kMaxObserverChannelStates)) {
      p->expected("2 to " + std::to_string(kMaxObserverChannelStates) +
                  " poles (order + 1 for an order in [1, " + std::to_string(kMaxObserverOrder) +
                  "])");
    } else {
      o.order = static_cast<int>(n) - 1;
    }
    o.poles_given = true;
    o.poles = {};
    for (std::size_t k = 0; k < n; ++k) o.poles[k] = poles[k];
  }
  try {
    validate_observer_channel(o, v.path());
  } catch (const Error& e) {
    v.fail(e.what());
  }
  return o;
}

ObserverOptions load_observer(const YamlValue& v) {
  const YamlMap m = v.map({"translational", "rotational", "startup"});
  ObserverOptions o;
  if (auto s = m.find("startup")) {
    if (s->is_scalar() && s->text() == "auto") {
      o.startup = -1.0;
    } else {
      try {
        o.startup = s->non_negative();
      } catch (const InputError&) {
        s->expected("'auto' or a duration >= 0 s");
      }
    }
  }
  if (auto t = m.find("translational"))
    o.translational = load_observer_channel(*t, o.translational);
  if (auto r = m.find("rotational")) o.rotational = load_observer_channel(*r, o.rotational);
  return o;
}

TrackSpec load_track(const YamlValue& v, const PlanningProblem* plan,
                     const ExpressionConstants& constants, const VehicleParameters& vehicle) {
  const YamlMap m = v.map({"controllers", "gains", "poles", "robust", "feedforward_reconstruction",
                           "attitude_limit", "attitude_limit_deg", "plant", "integrator",
                           "divergence_limit", "observer", "fail_on_collision", "hover_before",
                           "replan", "compensation", "min_thrust_acceleration"});
  TrackSpec t;
  t.disturbance_constants = constants;
  if (auto c = m.find("controllers")) {
    t.controllers.clear();
    std::vector<std::string> names;
    for (const ControllerKind k : kControllerKinds) names.emplace_back(to_string(k));
    for (const auto& item : c->items(1, kControllerKinds.size())) {
      const std::string name = item.choice(names);
      ControllerKind kind = ControllerKind::kFeedback;
      controller_kind_from_string(name, &kind);
      if (std::find(t.controllers.begin(), t.controllers.end(), kind) != t.controllers.end()) {
        item.fail("duplicate controller '" + name + "'");
      }
      t.controllers.push_back(kind);
    }
  }
  m.exclusive("gains", "poles");
  if (auto g = m.find("gains")) {
    const YamlMap gm = g->map({"x", "y", "z"});
    if (auto x = gm.find("x")) t.controller.gains.x = gain_list<4>(*x);
    if (auto y = gm.find("y")) t.controller.gains.y = gain_list<4>(*y);
    if (auto z = gm.find("z")) t.controller.gains.z = gain_list<2>(*z);
  }
  if (auto p = m.find("poles")) {
    const YamlMap pm = p->map({"x", "y", "z"});
    t.controller.gains.x = gains_from_poles<4>(pm.at("x"));
    t.controller.gains.y = gains_from_poles<4>(pm.at("y"));
    t.controller.gains.z = gains_from_poles<2>(pm.at("z"));
  }
  const bool robust_needed =
      std::any_of(t.controllers.begin(), t.controllers.end(), [](ControllerKind k) {
        return k == ControllerKind::kRobustFeedback || k == ControllerKind::kRobustFeedforward;
      });
  if (auto r = m.find("robust")) {
    const YamlMap rm = r->map({"alpha", "beta", "epsilon", "Q", "form", "saturation", "derivatives",
                               "loop_max_iterations", "loop_tolerance"});
    auto& ro = t.controller.robust;
    if (auto a = rm.find("alpha")) {
      ro.alpha = a->number();
      if (!(ro.alpha >= 0.0 && ro.alpha < 1.0)) a->expected("alpha in [0, 1)");
    }
    if (robust_needed) {
      ro.beta = rm.at("beta").non_negative();
    } else if (auto b = rm.find("beta")) {
      ro.beta = b->non_negative();
    }
    if (auto e = rm.find("epsilon")) ro.epsilon = e->positive();
    if (auto q = rm.find("Q")) {
      if (q->is_scalar() && q->text() == "identity") {
        ro.q_scale = 1.0;
      } else {
        try {
          ro.q_scale = q->positive();
        } catch (const InputError&) {
          q->expected("'identity' or a positive number (Q = value * I)");
        }
      }
    }
    if (auto f = rm.find("form")) {
      ro.form = f->choice({"per_axis", "vector"}) == "vector" ? RobustForm::kVector
                                                              : RobustForm::kPerAxis;
    }
    if (auto s = rm.find("saturation")) {
      ro.saturation = s->choice({"boundary_layer", "smooth"}) == "smooth"
                          ? RobustSaturation::kSmooth
                          : RobustSaturation::kBoundaryLayer;
    }
    if (auto it = rm.find("loop_max_iterations")) {
      ro.loop_max_iterations = static_cast<int>(it->integer(1, 1000));
    }
    if (auto tol = rm.find("loop_tolerance")) ro.loop_tolerance = tol->positive();
    if (auto d = rm.find("derivatives")) {
      ro.derivatives = d->choice({"error_model", "zero"}) == "zero"
                           ? RobustDerivatives::kZero
                           : RobustDerivatives::kErrorModel;
    }
  } else if (robust_needed) {
    m.self().fail("missing required key 'robust' (with an explicit beta) for controllers rfb/rff");
  }
  if (auto f = m.find("feedforward_reconstruction")) {
    t.controller.feedforward_reconstruction =
        f->choice({"quasi_static", "applied_thrust"}) == "applied_thrust"
            ? FeedforwardReconstruction::kAppliedThrust
            : FeedforwardReconstruction::kQuasiStatic;
  }
  const double horizon_hint =
      plan ? (plan->horizon.free ? plan->horizon.max : plan->horizon.duration) : 10.0;
  if (auto o = m.find("observer")) t.observer = load_observer(*o);
  if (auto f = m.find("fail_on_collision")) t.fail_on_collision = f->boolean();
  if (auto h = m.find("hover_before"))
    t.simulation.hover_before = h->number_in(0.0, 3600.0, "a duration [s]");
  if (auto p = m.find("plant")) load_plant(*p, horizon_hint, &t);
  if (auto i = m.find("integrator")) load_integrator(*i, &t);
  if (auto d = m.find("divergence_limit")) t.simulation.divergence_limit = d->positive();
  if (auto r = m.find("replan")) {
    const YamlMap rm =
        r->map({"rate", "horizon", "solver", "sensing_radius", "latency", "fallback"});
    t.replan.enabled = true;
    if (!plan) r->fail("replanning needs the scenario's plan section (the problem it replans)");
    if (auto x = rm.find("rate")) {
      t.replan.rate = x->positive();
      if (!(t.replan.rate <= 1000.0)) x->expected("a rate in (0, 1000] Hz");
    }
    if (auto x = rm.find("horizon")) t.replan.horizon = x->positive();
    if (auto x = rm.find("solver")) t.replan.solver = x->choice({"ipopt", "nlopt"});
    if (auto x = rm.find("fallback")) {
      t.replan.fallback = x->choice({"ipopt", "nlopt", "none"});
      if (t.replan.fallback == "none") t.replan.fallback.clear();
    }
    if (auto x = rm.find("sensing_radius")) t.replan.sensing_radius = x->non_negative();
    if (auto x = rm.find("latency")) {
      t.replan.latency = x->non_negative();
      if (!(t.replan.latency < horizon_hint)) x->expected("a latency shorter than the horizon [s]");
    }
    if (plan->horizon.free) {
      r->fail("replanning needs a fixed plan.horizon (the arrival time), got a free one");
    }
  }
  if (auto a = m.find("min_thrust_acceleration")) {
    t.controller.min_thrust_acceleration = a->number();
  }
  if (auto c = m.find("compensation")) load_compensation(*c, &t);
  m.exclusive("attitude_limit", "attitude_limit_deg");
  if (auto a = m.find("attitude_limit")) {
    t.controller.attitude_limit = a->number();
    if (!(t.controller.attitude_limit > 0.0 && t.controller.attitude_limit <= kPi / 2)) {
      a->expected("a limit in (0, pi/2] rad");
    }
  }
  if (auto a = m.find("attitude_limit_deg")) {
    const double deg = a->number();
    if (!(deg > 0.0 && deg <= 90.0)) a->expected("a limit in (0, 90] deg");
    t.controller.attitude_limit = std::min(deg * kDegree, kPi / 2);
  }
  // The plant's options as the library checks them (delays against the control rate, rotors,
  // the rigid body's inertia), and the law's model of the vehicle.
  try {
    validate_simulation_options(t.plant, t.simulation);
    validate_plant_options(t.plant, vehicle);
    t.compensation.validate("compensation");
    require(!t.compensation.enabled() || t.simulation.control_rate > 0.0,
            "compensation: needs the sampled loop (integrator.control_rate a rate in Hz): the "
            "law models the rotors and the delays tick by tick");
    require(std::isfinite(t.controller.min_thrust_acceleration) &&
                t.controller.min_thrust_acceleration >= 0.0 &&
                t.controller.min_thrust_acceleration < vehicle.gravity,
            "min_thrust_acceleration: expected a value in [0, g) m/s^2, got " +
                std::to_string(t.controller.min_thrust_acceleration));
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    fail_at_library_key(v, e.what());
  }

  // Sizes: samples per run and control steps.
  const double duration = t.simulation.duration > 0.0 ? t.simulation.duration : horizon_hint;
  const double flown = duration + t.simulation.hover_before;
  if (duration * t.simulation.output_rate > kMaxOutputSamples) {
    const YamlValue src = m.find("integrator") ? *m.find("integrator") : m.self();
    src.fail("too many output samples: " + fmt(duration * t.simulation.output_rate) +
             " per controller (limit " + fmt(kMaxOutputSamples) + "); lower output_rate");
  }
  if (flown * t.simulation.control_rate > kMaxControlSteps) {
    const YamlValue src = m.find("integrator") ? *m.find("integrator") : m.self();
    src.fail("too many control steps: " + fmt(flown * t.simulation.control_rate) + " (limit " +
             fmt(kMaxControlSteps) + "); lower control_rate");
  }
  return t;
}

Scenario load_root(const YamlValue& root, const std::string& file, const LoadOptions& options) {
  if (root.is_null()) {
    root.fail(
        "expected a scenario (a mapping with keys name, vehicle, plan, track), got an empty "
        "document");
  }
  const YamlMap m = root.map({"name", "description", "vehicle", "plan", "track"});
  Scenario s;
  s.file = file;
  s.name = m.has("name") ? m.at("name").text() : std::filesystem::path(file).stem().string();
  if (auto d = m.find("description")) (void)d->text();
  s.problem.name = s.name;
  s.problem.vehicle = load_vehicle(m.at("vehicle"));
  if (auto p = m.find("plan")) {
    s.problem = load_plan(*p, s.problem.vehicle, s.name, options.require_flat_method, &s.planner);
    s.has_plan = true;
  } else if (options.require_plan) {
    root.fail("missing required key 'plan'");
  }
  if (auto t = m.find("track")) {
    s.track = load_track(*t, s.has_plan ? &s.problem : nullptr, options.disturbance_constants,
                         s.problem.vehicle);
    s.has_track = true;
  } else if (options.require_track) {
    root.fail("missing required key 'track' (flatquad-track needs a track section)");
  }
  return s;
}

}  // namespace

Scenario load_scenario_text(const std::string& text, const std::string& file,
                            const LoadOptions& options) {
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) {
    throw InputError(SourceLocation{file, 1, 1},
                     "(top level): expected a scenario (a mapping with keys name, vehicle, plan, "
                     "track), got an empty file");
  }
  const YamlValue root = parse_document(text, file);
  return load_root(root, file, options);
}

Scenario load_scenario_file(const std::string& path, const LoadOptions& options) {
  const std::string text = read_text_file(path, "scenario file", kMaxScenarioBytes);
  return load_scenario_text(text, path, options);
}

}  // namespace flatquad::cli

// Issue 7's table of malformed inputs: every one must make both commands exit with code 2 and
// one clear line on stderr that names the file, the line and the key, and leave every output
// untouched (pre-existing files unchanged, nothing new created, no temporary files left).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "run_command.hpp"
#include "scenario.hpp"

namespace {

using flatquad::testing::CommandResult;
using flatquad::testing::lines_of;
using flatquad::testing::list_dir;
using flatquad::testing::read_file;
using flatquad::testing::run_command;
using flatquad::testing::TempDir;
using flatquad::testing::write_file;

// A valid scenario; each case breaks one thing in it.
const std::string kBase = R"(name: base
vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}
plan:
  horizon: 5.0
  cost: min_jerk
  spline: {intervals: 1, order: 12, smoothness: 11}
  collocation: {points: 25, nodes: chebyshev_gauss_lobatto}
  start: {position: [0, 0, 0], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  goal:  {position: [5, 11, 0], velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}
  bounds:
    position: {min: [0, 0, 0], max: [10, 15, 10]}
    attitude_deg: {min: [-90, -90], max: [90, 90]}
  obstacles:
    - {name: block, center: [2, 7, 5], semi_axes: [2, 1, 5], exponents: [10, 10, 10]}
    - {name: cylinder, center: [2, 3, 5], semi_axes: [0.9, 0.9, 5], exponents: [2, 2, 10]}
  safety_margin: {value: 0.1, kind: level_set}
  solver: {name: ipopt, tolerance: 1.0e-8, max_iterations: 500}
  verify: {points_per_interval: 100, refine: true, on_violation: fail}
track:
  controllers: [fb, rff]
  gains: {x: [625, 500, 150, 20], y: [625, 500, 150, 20], z: [25, 10]}
  robust: {alpha: 0.4, beta: 1.0, epsilon: 0.1, Q: identity}
  plant:
    arm_length_error: 0.4
    disturbances: {x: "cos(2*t)+1", y: "0", z: "0", theta: "0", phi: "0"}
  integrator: {rtol: 1.0e-8, atol: 1.0e-10, output_rate: 100, control_rate: continuous}
)";

const std::string kPlanHeader =
    "t,x,y,z,vx,vy,vz,ax,ay,az,jx,jy,jz,sx,sy,sz,theta,phi,theta_dot,phi_dot,u1,u2,u3\n";

// "<t>,0,0,...,0" with 23 fields; substr(10) of plan_row(0.0) is the 21 trailing ",0" fields.
std::string plan_row(double t) {
  std::string row = std::to_string(t);  // "0.000000" for 0: 8 characters, then ",0" x 22
  for (int i = 0; i < 22; ++i) row += ",0";
  return row + "\n";
}

enum class Tool { kBoth, kPlan, kTrack };

struct BadCase {
  std::string name;
  std::string text;  // the scenario file
  std::string key;   // the key path the message must name
  int line = 0;      // the line it must name (0: the message has no line, e.g. unreadable)
  std::string hint;  // another substring the message must contain
  Tool tool = Tool::kBoth;
  std::string plan_name;  // when set: a --plan file for flatquad-track, the file the message names
  std::string plan_text;
  std::vector<std::string> plan_args;   // extra flatquad-plan arguments
  std::vector<std::string> track_args;  // extra flatquad-track arguments
  std::string file = "s.yaml";          // the file the message must name
};

int line_of(const std::string& text, std::size_t pos) {
  return 1 +
         static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

// kBase with `from` replaced by `to` (exactly once); the expected line is where `from` was.
BadCase replaced(const std::string& name, const std::string& from, const std::string& to,
                 const std::string& key, const std::string& hint = "") {
  const std::size_t pos = kBase.find(from);
  EXPECT_NE(pos, std::string::npos) << name << ": '" << from << "' not in the base scenario";
  EXPECT_EQ(kBase.find(from, pos + 1), std::string::npos)
      << name << ": '" << from << "' is ambiguous";
  BadCase c;
  c.name = name;
  c.text = kBase;
  if (pos != std::string::npos) c.text.replace(pos, from.size(), to);
  c.key = key;
  c.line = line_of(c.text, pos == std::string::npos ? 0 : pos);
  c.hint = hint;
  return c;
}

BadCase raw(const std::string& name, const std::string& text, const std::string& key, int line,
            const std::string& hint = "") {
  BadCase c;
  c.name = name;
  c.text = text;
  c.key = key;
  c.line = line;
  c.hint = hint;
  return c;
}

BadCase with_plan_file(const std::string& name, const std::string& file, const std::string& text,
                       const std::string& key, int line, const std::string& hint = "") {
  BadCase c;
  c.name = name;
  c.text = kBase;
  c.key = key;
  c.line = line;
  c.hint = hint;
  c.tool = Tool::kTrack;
  c.plan_name = file;
  c.plan_text = text;
  c.file = file;
  return c;
}

std::vector<BadCase> cases() {
  std::vector<BadCase> v;
  // -- not a scenario at all
  v.push_back(raw("empty file", "", "(top level)", 1, "empty"));
  v.push_back(raw("only comments", "# nothing here\n\n", "(top level)", 1, "empty"));
  v.push_back(raw("not YAML", "name: x\nvehicle: {mass: 0.5, inertia: [1, 1\n", "vehicle", 3,
                  "not valid YAML"));
  v.push_back(raw("binary garbage",
                  std::string("\x7f"
                              "ELF\x02\x01\x01\0\0\0\0",
                              12),
                  "(top level)", 1, "binary"));
  v.push_back(raw("invalid UTF-8", "name: \xff\xfe\xfd\n", "(top level)", 1, "UTF-8"));
  v.push_back(raw("a list, not a mapping", "- 1\n- 2\n", "(top level)", 1, "expected a mapping"));
  v.push_back(raw("a scalar, not a mapping", "hello\n", "(top level)", 1, "expected a mapping"));
  {
    // cut in the middle of the obstacle list
    const std::size_t cut = kBase.find("semi_axes: [0.9");
    v.push_back(raw("truncated", kBase.substr(0, cut), "plan.obstacles", line_of(kBase, cut),
                    "not valid YAML"));
  }
  v.push_back(raw("tab indentation", "name: x\nplan:\n\thorizon: 5\n", "plan.horizon", 3, "YAML"));
  // -- missing keys
  v.push_back(replaced(
      "missing vehicle",
      "vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004], arm_length: 0.2, gravity: 9.81}\n", "",
      "(top level)", "missing required key 'vehicle'"));
  v.back().line = 1;  // the mapping that lacks the key
  v.push_back(
      replaced("missing mass", "mass: 0.5, ", "", "vehicle", "missing required key 'mass'"));
  v.push_back(replaced("missing start",
                       "  start: {position: [0, 0, 0], velocity: [0, 0, 0], attitude_deg: [0, 0], "
                       "rates_deg: [0, 0]}\n",
                       "", "plan", "missing required key 'start'"));
  v.back().line = 4;
  v.push_back(replaced("missing goal position", "goal:  {position: [5, 11, 0], ", "goal:  {",
                       "plan.goal", "missing required key 'position'"));
  v.push_back(replaced("negative abandon margin", "  safety_margin:",
                       "  initial_guess: {abandon_margin: -1}\n  safety_margin:",
                       "plan.initial_guess.abandon_margin", "a number >= 0"));
  v.push_back(replaced("unknown initial guess kind", "  safety_margin:",
                       "  initial_guess: {kind: obstacle_fre}\n  safety_margin:",
                       "plan.initial_guess.kind", "obstacle_free"));
  v.push_back(replaced("missing spline order", "{intervals: 1, order: 12, smoothness: 11}",
                       "{intervals: 1, smoothness: 11}", "plan.spline", "'order'"));
  v.push_back(
      replaced("missing beta for robust controllers", "beta: 1.0, ", "", "track.robust", "'beta'"));
  // -- unknown keys and typos
  v.push_back(replaced("typo at top level", "vehicle: {mass", "vehicel: {mass", "vehicel",
                       "did you mean 'vehicle'"));
  v.push_back(
      replaced("typo spline", "  spline: {", "  splin: {", "plan.splin", "did you mean 'spline'"));
  v.push_back(replaced("typo collocation", "  collocation: {", "  colocation: {", "plan.colocation",
                       "did you mean 'collocation'"));
  v.push_back(replaced("typo semi_axes", "semi_axes: [2, 1, 5]", "semiaxes: [2, 1, 5]",
                       "plan.obstacles[0].semiaxes", "did you mean 'semi_axes'"));
  v.push_back(replaced("typo in a track key", "  controllers: [fb, rff]", "  controlers: [fb, rff]",
                       "track.controlers", "did you mean 'controllers'"));
  v.push_back(replaced("unknown key", "  cost: min_jerk\n", "  cost: min_jerk\n  frobnicate: 3\n",
                       "plan.frobnicate", "unknown key"));
  v.back().line += 1;
  v.push_back(replaced("typo in a value", "cost: min_jerk", "cost: min_jerks", "plan.cost",
                       "did you mean 'min_jerk'"));
  v.push_back(replaced("unknown controller", "[fb, rff]", "[fb, rffx]", "track.controllers[1]",
                       "did you mean 'rff'"));
  v.push_back(replaced("duplicate key", "  cost: min_jerk\n",
                       "  cost: min_jerk\n  cost: min_snap\n", "plan.cost", "duplicate key"));
  v.back().line += 1;
  // -- wrong types
  v.push_back(
      replaced("mass is a word", "mass: 0.5", "mass: heavy", "vehicle.mass", "expected a number"));
  v.push_back(replaced("mass is a quoted number", "mass: 0.5", "mass: \"0.5\"", "vehicle.mass",
                       "the string"));
  v.push_back(replaced("inertia is a number", "inertia: [0.002, 0.002, 0.004]", "inertia: 0.002",
                       "vehicle.inertia", "list of 3 numbers"));
  v.push_back(replaced("spline is a number", "spline: {intervals: 1, order: 12, smoothness: 11}",
                       "spline: 12", "plan.spline", "expected a mapping"));
  v.push_back(replaced("order is not an integer", "order: 12,", "order: 12.5,", "plan.spline.order",
                       "integer"));
  v.push_back(replaced("obstacles is a mapping",
                       "  obstacles:\n    - {name: block, center: [2, 7, 5], semi_axes: [2, 1, 5], "
                       "exponents: [10, 10, 10]}\n    - {name: cylinder, center: [2, 3, 5], "
                       "semi_axes: [0.9, 0.9, 5], exponents: [2, 2, 10]}\n",
                       "  obstacles: {a: 1}\n", "plan.obstacles", "list"));
  v.push_back(replaced("refine is not a boolean", "refine: true", "refine: maybe",
                       "plan.verify.refine", "true or false"));
  v.push_back(replaced("obstacle window < 0", "refine: true", "refine: true, obstacle_window: -0.5",
                       "plan.verify.obstacle_window", ">= 0"));
  v.push_back(replaced("obstacle window not a number", "refine: true",
                       "refine: true, obstacle_window: wide", "plan.verify.obstacle_window",
                       "number"));
  // -- wrong lengths
  v.push_back(replaced("position of length 2", "start: {position: [0, 0, 0]",
                       "start: {position: [0, 0]", "plan.start.position", "list of 3 numbers"));
  v.push_back(replaced("inertia of length 2", "inertia: [0.002, 0.002, 0.004]",
                       "inertia: [0.002, 0.002]", "vehicle.inertia", "list of 3 numbers"));
  v.push_back(replaced("gains of length 3", "x: [625, 500, 150, 20]", "x: [625, 500, 150]",
                       "track.gains.x", "list of 4 numbers"));
  // -- non-finite numbers
  v.push_back(replaced("NaN mass", "mass: 0.5", "mass: .nan", "vehicle.mass", "finite"));
  v.push_back(
      replaced("infinite horizon", "horizon: 5.0", "horizon: .inf", "plan.horizon", "finite"));
  v.push_back(replaced("NaN in a list", "center: [2, 7, 5]", "center: [2, nan, 5]",
                       "plan.obstacles[0].center[1]", "finite"));
  v.push_back(replaced("overflowing number", "tolerance: 1.0e-8", "tolerance: 1.0e999",
                       "plan.solver.tolerance", "finite"));
  // -- physical parameters
  v.push_back(replaced("zero mass", "mass: 0.5", "mass: 0", "vehicle.mass", "> 0"));
  v.push_back(replaced("negative arm length", "arm_length: 0.2", "arm_length: -0.2",
                       "vehicle.arm_length", "> 0"));
  v.push_back(replaced("negative inertia", "inertia: [0.002, 0.002, 0.004]",
                       "inertia: [0.002, -0.002, 0.004]", "vehicle.inertia[1]", "> 0"));
  v.push_back(replaced("zero gravity", "gravity: 9.81", "gravity: 0", "vehicle.gravity", "> 0"));
  v.push_back(replaced("zero semi-axis", "semi_axes: [2, 1, 5]", "semi_axes: [2, 0, 5]",
                       "plan.obstacles[0].semi_axes[1]", "> 0"));
  v.push_back(replaced("exponent below 2", "exponents: [2, 2, 10]", "exponents: [1, 2, 10]",
                       "plan.obstacles[1].exponents[0]", "[2, 100]"));
  v.push_back(replaced("zero horizon", "horizon: 5.0", "horizon: 0", "plan.horizon", "> 0"));
  // -- inverted bounds
  v.push_back(replaced("inverted position box", "max: [10, 15, 10]", "max: [10, -15, 10]",
                       "plan.bounds.position.max[1]", "inverted"));
  v.push_back(replaced("inverted attitude bounds", "min: [-90, -90], max: [90, 90]",
                       "min: [-90, 30], max: [90, 20]", "plan.bounds.attitude_deg.max[1]",
                       "inverted"));
  v.push_back(replaced("inverted horizon", "horizon: 5.0\n  cost: min_jerk",
                       "horizon: {min: 10, max: 2}\n  cost: min_time", "plan.horizon.max",
                       "inverted"));
  v.push_back(replaced("attitude beyond 90 deg", "max: [90, 90]", "max: [90, 120]",
                       "plan.bounds.attitude_deg.max[1]", "[-90, 90]"));
  // -- start and goal
  v.push_back(replaced("start outside the box", "start: {position: [0, 0, 0]",
                       "start: {position: [-1, 0, 0]", "plan.start.position",
                       "inside plan.bounds.position"));
  v.push_back(replaced("goal outside the box", "goal:  {position: [5, 11, 0]",
                       "goal:  {position: [5, 16, 0]", "plan.goal.position",
                       "inside plan.bounds.position"));
  v.push_back(replaced("start inside an obstacle", "start: {position: [0, 0, 0]",
                       "start: {position: [2, 3, 0]", "plan.start.position", "inside 'cylinder'"));
  v.push_back(replaced("goal inside an obstacle", "goal:  {position: [5, 11, 0]",
                       "goal:  {position: [2.5, 7, 1]", "plan.goal.position", "inside 'block'"));
  v.push_back(replaced("start attitude at 90 deg",
                       "velocity: [0, 0, 0], attitude_deg: [0, 0], rates_deg: [0, 0]}\n  goal",
                       "velocity: [0, 0, 0], attitude_deg: [90, 0], rates_deg: [0, 0]}\n  goal",
                       "plan.start.attitude_deg[0]", "< 90"));
  // -- spline and collocation
  v.push_back(replaced("order below 5", "order: 12, smoothness: 11", "order: 3, smoothness: 2",
                       "plan.spline.order", "integer in [5, 16]"));
  v.push_back(replaced("smoothness equal to order", "smoothness: 11", "smoothness: 12",
                       "plan.spline.smoothness", "smoothness < order"));
  v.push_back(replaced("zero collocation points", "points: 25", "points: 0",
                       "plan.collocation.points", "[3, 4000]"));
  v.push_back(replaced("min_time with a fixed horizon", "cost: min_jerk", "cost: min_time",
                       "plan.horizon", "free horizon"));
  v.back().line = 4;
  // -- absurd sizes
  v.push_back(replaced("a million collocation points", "points: 25", "points: 1000000",
                       "plan.collocation.points", "[3, 4000]"));
  v.push_back(replaced("too many control points", "{intervals: 1, order: 12, smoothness: 11}",
                       "{intervals: 2000, order: 16, smoothness: 4}", "plan.spline",
                       "too many control points"));
  v.push_back(replaced("huge dense grid", "points_per_interval: 100",
                       "points_per_interval: 1000000", "plan.verify", "too large"));
  v.push_back(replaced("huge output rate", "output_rate: 100", "output_rate: 1.0e9",
                       "track.integrator", "too many output samples"));
  // -- track section
  v.push_back(replaced("disturbance does not parse", "x: \"cos(2*t)+1\"", "x: \"cos(2*t+1\"",
                       "track.plant.disturbances.x", "invalid expression"));
  v.push_back(replaced("disturbance with an unknown variable", "x: \"cos(2*t)+1\"",
                       "x: \"cos(2*s)+1\"", "track.plant.disturbances.x", "unknown variable"));
  v.push_back(replaced("disturbance not finite", "y: \"0\"", "y: \"1/(t-t)\"",
                       "track.plant.disturbances.y", "finite"));
  v.push_back(replaced("non-Hurwitz gains", "x: [625, 500, 150, 20]", "x: [625, 500, 150, -20]",
                       "track.gains.x", "Hurwitz"));
  v.push_back(replaced("alpha of 1", "alpha: 0.4", "alpha: 1.0", "track.robust.alpha", "[0, 1)"));
  v.push_back(
      replaced("negative epsilon", "epsilon: 0.1", "epsilon: -0.1", "track.robust.epsilon", "> 0"));
  v.push_back(replaced("tracking a full-collocation plan", "  cost: min_jerk\n",
                       "  cost: min_jerk\n  method: full_collocation\n", "plan.method",
                       "tracks flat plans"));
  v.back().line += 1;
  v.back().tool = Tool::kTrack;
  v.push_back(replaced("bad control rate", "control_rate: continuous", "control_rate: fast",
                       "track.integrator.control_rate", "continuous"));
  // -- the disturbance observer (track.observer), fail_on_collision, hover_before: each value
  // on a line of its own after `controllers`
  const auto observer = [&](const std::string& name, const std::string& yaml,
                            const std::string& key, const std::string& hint) {
    v.push_back(replaced(name, "  controllers: [fb, rff]\n",
                         "  controllers: [fb, rff, fb_dob]\n" + yaml + "\n", key, hint));
    v.back().line += 1;
    v.back().tool = Tool::kTrack;
  };
  observer("observer order 0", "  observer: {translational: {order: 0}}",
           "track.observer.translational.order", "[1, 3]");
  observer("observer order 4", "  observer: {rotational: {order: 4, bandwidth: 50}}",
           "track.observer.rotational.order", "[1, 3]");
  observer("observer bandwidth 0", "  observer: {translational: {bandwidth: 0}}",
           "track.observer.translational.bandwidth", "> 0");
  observer("observer bandwidth negative", "  observer: {rotational: {bandwidth: -40}}",
           "track.observer.rotational.bandwidth", "> 0");
  observer("observer bandwidth infinite", "  observer: {rotational: {bandwidth: .inf}}",
           "track.observer.rotational.bandwidth", "finite");
  observer("observer pole in the right half plane",
           "  observer: {translational: {poles: [-10, 5, -20]}}",
           "track.observer.translational.poles[1]", "< 0");
  observer("observer pole on the imaginary axis",
           "  observer: {translational: {poles: [[0, 3], -20]}}",
           "track.observer.translational.poles[0]", "re < 0");
  observer("observer pole pair with no imaginary part",
           "  observer: {translational: {poles: [[-4, 0], -20]}}",
           "track.observer.translational.poles[0]", "im != 0");
  observer("observer poles and order disagree",
           "  observer: {translational: {order: 3, poles: [-10, -20]}}",
           "track.observer.translational.poles", "4 poles for order 3");
  observer("observer with one pole", "  observer: {translational: {poles: [-10]}}",
           "track.observer.translational.poles", "2 to 4 poles");
  observer("observer bandwidth and poles",
           "  observer: {rotational: {bandwidth: 9, poles: [-1, -2]}}", "track.observer.rotational",
           "not both");
  observer("observer typo", "  observer: {translational: {bandwith: 9}}",
           "track.observer.translational.bandwith", "did you mean 'bandwidth'");
  observer("observer startup negative", "  observer: {startup: -0.1}", "track.observer.startup",
           "'auto' or a duration");
  observer("observer startup word", "  observer: {startup: soon}", "track.observer.startup",
           "'auto' or a duration");
  observer("fail_on_collision not a boolean", "  fail_on_collision: maybe",
           "track.fail_on_collision", "true or false");
  observer("hover_before negative", "  hover_before: -1", "track.hover_before", "[0, 3600]");
  // -- the plant as vehicles are (track.plant: model, actuator, delays, the rigid body's keys),
  // each on a line of its own after arm_length_error (`extra` lines further down)
  const auto plant = [&](const std::string& name, const std::string& yaml, const std::string& key,
                         const std::string& hint, int extra = 0) {
    v.push_back(replaced(name, "    arm_length_error: 0.4\n",
                         "    arm_length_error: 0.4\n" + yaml + "\n", key, hint));
    v.back().line += 1 + extra;
    v.back().tool = Tool::kTrack;
  };
  plant("plant model typo", "    model: rigid", "track.plant.model", "did you mean 'rigid_body'");
  plant("actuator layout typo", "    actuator: {layout: pluss}", "track.plant.actuator.layout",
        "did you mean 'plus'");
  plant("actuator lag negative", "    actuator: {lag_up: -0.01, lag_down: 0.02}",
        "track.plant.actuator.lag_up", "[0, 10] s");
  plant("actuator thrust_max below thrust_min", "    actuator: {thrust_min: 2, thrust_max: 1}",
        "track.plant.actuator.thrust_max", "above thrust_min");
  plant("actuator lag and lag_up", "    actuator: {lag: 0.02, lag_up: 0.01}",
        "track.plant.actuator", "not both");
  plant("actuator one lag in the continuous loop", "    actuator: {lag_up: 0.02}",
        "track.plant.actuator.lag_down", "sampled loop");
  plant("actuator torque ratio 0", "    actuator: {torque_ratio: 0}",
        "track.plant.actuator.torque_ratio", "> 0");
  plant("measurement delay in the continuous loop", "    measurement_delay: 0.01",
        "track.plant.measurement_delay", "sampled loop");
  plant("input delay negative", "    input_delay: -0.01", "track.plant.input_delay", "[0, 10] s");
  plant("inertia products on the paper plant", "    inertia_products: [0, 0, 0]",
        "track.plant.inertia_products", "model: rigid_body");
  plant("initial yaw on the paper plant", "    initial_yaw_deg: 10", "track.plant.initial_yaw_deg",
        "model: rigid_body");
  plant("inertia not positive definite",
        "    model: rigid_body\n    inertia_products: [0.0025, 0, 0]",
        "track.plant.inertia_products", "positive definite", 1);
  plant("yaw loop bandwidth negative", "    model: rigid_body\n    yaw_loop: {bandwidth: -1}",
        "track.plant.yaw_loop.bandwidth", "[0, 10000]", 1);
  plant("yaw loop typo", "    model: rigid_body\n    yaw_loop: {bandwith: 5}",
        "track.plant.yaw_loop.bandwith", "did you mean 'bandwidth'", 1);
  v.push_back(replaced("unknown observer controller", "[fb, rff]", "[fb, fb_dobb]",
                       "track.controllers[1]", "did you mean 'fb_dob'"));
  v.back().tool = Tool::kTrack;
  // -- plan files given to flatquad-track --plan
  v.push_back(with_plan_file("plan CSV with missing columns", "bad.csv",
                             "t,x,y,z\n0,0,0,0\n0.1,0,0,0\n", "header", 1, "missing 'vx'"));
  v.push_back(with_plan_file("plan CSV with non-monotonic time", "bad.csv",
                             kPlanHeader + plan_row(0.0) + plan_row(0.01) + plan_row(0.005), "t", 4,
                             "strictly increasing"));
  v.push_back(with_plan_file("plan CSV with a word", "bad.csv",
                             kPlanHeader + plan_row(0.0) + "0.01,abc" + plan_row(0.0).substr(10),
                             "x", 3, "finite number"));
  v.push_back(
      with_plan_file("plan JSON that failed", "bad.json",
                     "{\"format\": \"flatquad-plan-summary\", \"status\": \"solver failed\", "
                     "\"trajectory\": null}\n",
                     "status", 1, "verified"));
  v.push_back(with_plan_file("plan JSON that is not JSON", "bad.json", "{\"format\": [1, 2\n",
                             "(top level)", 2, "not valid YAML"));
  v.push_back(
      with_plan_file("plan JSON with too few control points", "bad.json",
                     "{\"format\": \"flatquad-plan-summary\", \"status\": \"verified\",\n"
                     " \"trajectory\": {\"kind\": \"bspline\", \"intervals\": 1, \"order\": 6,"
                     " \"smoothness\": 5, \"t0\": 0, \"tf\": 5,\n"
                     "  \"control_points\": {\"x\": [0, 0, 0, 0, 0, 0], \"y\": [0, 0, 0],"
                     " \"z\": [0, 0, 0, 0, 0, 0]}}}\n",
                     "trajectory.control_points.y", 3, "list of 6 items"));
  // -- command line
  {
    BadCase c = raw("negative CSV rate", kBase, "--rate", 0, "> 0");
    c.tool = Tool::kPlan;
    c.plan_args = {"--rate", "-5"};
    c.file = "command line";
    v.push_back(c);
    BadCase d = raw("unknown controller flag", kBase, "--controller", 0, "did you mean 'rff'");
    d.tool = Tool::kTrack;
    d.track_args = {"--controller", "rbf"};
    d.file = "command line";
    v.push_back(d);
    BadCase e =
        raw("unknown observer controller flag", kBase, "--controller", 0, "did you mean 'ff_dob'");
    e.tool = Tool::kTrack;
    e.track_args = {"--controller", "fb,ff_dobb"};
    e.file = "command line";
    v.push_back(e);
  }
  return v;
}

void expect_one_clear_line(const BadCase& c, const CommandResult& r, const std::string& tool) {
  SCOPED_TRACE(tool + " on '" + c.name + "'");
  EXPECT_EQ(r.signal, 0) << "killed by signal " << r.signal << "\n" << r.err;
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const auto lines = lines_of(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  const std::string& msg = lines[0];
  if (std::getenv("FLATQUAD_PRINT_MESSAGES")) std::cout << tool << ": " << msg << "\n";
  std::string prefix = "error: " + c.file + (c.line > 0 ? ":" + std::to_string(c.line) + ":" : "");
  EXPECT_EQ(msg.rfind(prefix, 0), 0u)
      << "expected the message to start with '" << prefix << "', got: " << msg;
  EXPECT_NE(msg.find(c.key), std::string::npos) << "key '" << c.key << "' not named: " << msg;
  if (!c.hint.empty()) {
    EXPECT_NE(msg.find(c.hint), std::string::npos) << "'" << c.hint << "' missing: " << msg;
  }
  EXPECT_EQ(msg.find("terminate"), std::string::npos) << msg;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(BadScenarios, TableHasAtLeastFortyCases) { EXPECT_GE(cases().size(), 40u); }

TEST(BadScenarios, BaseScenarioIsValid) {
  EXPECT_NO_THROW(flatquad::cli::load_scenario_text(kBase, "base.yaml", {true, true}));
}

TEST(BadScenarios, EachExitsTwoWithOneLocatedMessageAndTouchesNoOutput) {
  TempDir capture("capture");
  for (const BadCase& c : cases()) {
    TempDir dir("bad");
    write_file(dir / "s.yaml", c.text);
    write_file(dir / "plan.csv", "OLD CSV\n");
    write_file(dir / "plan.json", "OLD JSON\n");
    std::filesystem::create_directory(dir / "out");
    write_file(dir / "out" / "summary.json", "OLD SUMMARY\n");
    write_file(dir / "out" / "track_fb.csv", "OLD TRACK\n");
    if (!c.plan_name.empty()) write_file(dir / c.plan_name, c.plan_text);
    const auto before = list_dir(dir.path());
    const auto before_out = list_dir(dir / "out");

    if (c.tool != Tool::kTrack) {
      std::vector<std::string> argv{FLATQUAD_PLAN_EXE, "s.yaml",    "-o",
                                    "plan.csv",        "--summary", "plan.json"};
      argv.insert(argv.end(), c.plan_args.begin(), c.plan_args.end());
      expect_one_clear_line(c, run_command(argv, dir.path(), capture.path()), "flatquad-plan");
    }
    if (c.tool != Tool::kPlan) {
      std::vector<std::string> argv{FLATQUAD_TRACK_EXE, "s.yaml", "-o", "out"};
      if (!c.plan_name.empty()) {
        argv.push_back("--plan");
        argv.push_back(c.plan_name);
      }
      argv.insert(argv.end(), c.track_args.begin(), c.track_args.end());
      expect_one_clear_line(c, run_command(argv, dir.path(), capture.path()), "flatquad-track");
    }
    SCOPED_TRACE(c.name);
    EXPECT_EQ(list_dir(dir.path()), before);
    EXPECT_EQ(list_dir(dir / "out"), before_out);
    EXPECT_EQ(read_file(dir / "plan.csv"), "OLD CSV\n");
    EXPECT_EQ(read_file(dir / "plan.json"), "OLD JSON\n");
    EXPECT_EQ(read_file(dir / "out" / "summary.json"), "OLD SUMMARY\n");
    EXPECT_EQ(read_file(dir / "out" / "track_fb.csv"), "OLD TRACK\n");
  }
}

TEST(BadScenarios, MissingFileIsBadInput) {
  TempDir capture("capture");
  TempDir dir("missing");
  const CommandResult r =
      run_command({FLATQUAD_PLAN_EXE, "does-not-exist.yaml"}, dir.path(), capture.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind("error: does-not-exist.yaml: cannot open", 0), 0u) << r.err;
  EXPECT_TRUE(list_dir(dir.path()).empty());
}

TEST(BadScenarios, UnknownFlagIsBadInput) {
  TempDir capture("capture");
  const CommandResult r =
      run_command({FLATQUAD_TRACK_EXE, "x.yaml", "--no-such-flag"}, capture.path(), capture.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
}

}  // namespace

// The scenario loader against the shared paper scenario builders, and the file formats: number
// round trips, plan.csv against analytic trajectories and the model, plan summaries reloading
// bit-exactly, CSV reconstruction, atomic writes under SIGTERM.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "atomic_file.hpp"
#include "flatquad/model/quadrotor_model.hpp"
#include "json_output.hpp"
#include "number_format.hpp"
#include "paper_scenarios.hpp"
#include "plan_io.hpp"
#include "run_command.hpp"
#include "scenario.hpp"
#include "yaml_view.hpp"

namespace {

namespace cli = flatquad::cli;
using flatquad::testing::list_dir;
using flatquad::testing::read_file;
using flatquad::testing::TempDir;
using flatquad::testing::write_file;

const std::string kScenarios = FLATQUAD_SCENARIO_DIR;

void expect_same_interval(const flatquad::Interval& a, const flatquad::Interval& b,
                          const std::string& what) {
  EXPECT_DOUBLE_EQ(a.min, b.min) << what;
  EXPECT_DOUBLE_EQ(a.max, b.max) << what;
}

// The loaded problem must equal the shared C++ builder field by field.
void expect_same_problem(const flatquad::PlanningProblem& a, const flatquad::PlanningProblem& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.vehicle.mass, b.vehicle.mass);
  EXPECT_EQ(a.vehicle.inertia_x, b.vehicle.inertia_x);
  EXPECT_EQ(a.vehicle.inertia_y, b.vehicle.inertia_y);
  EXPECT_EQ(a.vehicle.inertia_z, b.vehicle.inertia_z);
  EXPECT_EQ(a.vehicle.arm_length, b.vehicle.arm_length);
  EXPECT_EQ(a.vehicle.gravity, b.vehicle.gravity);
  EXPECT_EQ(a.t0, b.t0);
  EXPECT_EQ(a.horizon.free, b.horizon.free);
  EXPECT_EQ(a.horizon.duration, b.horizon.duration);
  if (b.horizon.free) {
    EXPECT_EQ(a.horizon.min, b.horizon.min);
    EXPECT_EQ(a.horizon.max, b.horizon.max);
  }
  EXPECT_EQ(a.cost.kind, b.cost.kind);
  EXPECT_EQ(a.cost.derivative_order, b.cost.derivative_order);
  EXPECT_EQ(a.cost.effort_weights, b.cost.effort_weights);
  EXPECT_EQ(a.spline.intervals, b.spline.intervals);
  EXPECT_EQ(a.spline.order, b.spline.order);
  EXPECT_EQ(a.spline.smoothness, b.spline.smoothness);
  EXPECT_EQ(a.collocation.points, b.collocation.points);
  EXPECT_EQ(a.collocation.nodes, b.collocation.nodes);
  for (const auto& [x, y] : {std::pair{&a.start, &b.start}, std::pair{&a.goal, &b.goal}}) {
    EXPECT_EQ(x->position, y->position);
    EXPECT_EQ(x->velocity, y->velocity);
    EXPECT_EQ(x->pitch, y->pitch);
    EXPECT_EQ(x->roll, y->roll);
    EXPECT_EQ(x->pitch_rate, y->pitch_rate);
    EXPECT_EQ(x->roll_rate, y->roll_rate);
  }
  EXPECT_EQ(a.bounds.position_min, b.bounds.position_min);
  EXPECT_EQ(a.bounds.position_max, b.bounds.position_max);
  expect_same_interval(a.bounds.pitch, b.bounds.pitch, "pitch");
  expect_same_interval(a.bounds.roll, b.bounds.roll, "roll");
  expect_same_interval(a.bounds.thrust, b.bounds.thrust, "thrust");
  expect_same_interval(a.bounds.pitch_torque, b.bounds.pitch_torque, "pitch torque");
  expect_same_interval(a.bounds.roll_torque, b.bounds.roll_torque, "roll torque");
  expect_same_interval(a.bounds.pitch_rate, b.bounds.pitch_rate, "pitch rate");
  expect_same_interval(a.bounds.roll_rate, b.bounds.roll_rate, "roll rate");
  EXPECT_EQ(a.bounds.max_speed, b.bounds.max_speed);
  EXPECT_EQ(a.bounds.min_lift_acceleration, b.bounds.min_lift_acceleration);
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    EXPECT_EQ(a.obstacles[i].name, b.obstacles[i].name);
    EXPECT_EQ(a.obstacles[i].center, b.obstacles[i].center);
    EXPECT_EQ(a.obstacles[i].semi_axes, b.obstacles[i].semi_axes);
    EXPECT_EQ(a.obstacles[i].exponents, b.obstacles[i].exponents);
  }
  EXPECT_EQ(a.safety_margin.value, b.safety_margin.value);
  EXPECT_EQ(a.safety_margin.kind, b.safety_margin.kind);
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.solver.name, b.solver.name);
  EXPECT_EQ(a.solver.tolerance, b.solver.tolerance);
}

TEST(ScenarioLoader, PaperSimulation1MatchesTheSharedBuilder) {
  const cli::Scenario s = cli::load_scenario_file(kScenarios + "/paper-sim1.yaml", {true, true});
  expect_same_problem(s.problem, flatquad::testing::paper_simulation_1());
  EXPECT_EQ(s.problem.solver.max_iterations, 500);
  // the track section as printed in Sec. 7.1
  const auto& t = s.track;
  EXPECT_EQ(t.controller.gains.x, (std::array<double, 4>{625, 500, 150, 20}));
  EXPECT_EQ(t.controller.gains.y, (std::array<double, 4>{625, 500, 150, 20}));
  EXPECT_EQ(t.controller.gains.z, (std::array<double, 2>{25, 10}));
  EXPECT_EQ(t.controller.robust.alpha, 0.4);
  EXPECT_EQ(t.controller.robust.epsilon, 0.1);
  EXPECT_EQ(t.controller.robust.q_scale, 1.0);
  EXPECT_EQ(t.plant.arm_length_error, 0.4);
  EXPECT_EQ(t.disturbance_expressions[0], "cos(2*t)+1");
  EXPECT_EQ(t.disturbance_expressions[2], "cos(2*t)+1");
  EXPECT_EQ(t.disturbance_expressions[3], "0");
  EXPECT_EQ(t.simulation.control_rate, 0.0);
  // the paper's four, and FB and FF with the disturbance observer at its defaults
  EXPECT_EQ(t.controllers.size(), 6u);
  EXPECT_EQ(t.controllers[4], flatquad::ControllerKind::kFeedbackObserver);
  EXPECT_EQ(t.observer.translational.order, flatquad::ObserverOptions{}.translational.order);
  EXPECT_EQ(t.simulation.hover_before, 0.0);
  const cli::Scenario h =
      cli::load_scenario_file(kScenarios + "/paper-sim1-hover.yaml", {true, true});
  flatquad::PlanningProblem renamed = h.problem;
  renamed.name = s.problem.name;
  expect_same_problem(renamed, s.problem);
  EXPECT_EQ(h.track.simulation.hover_before, 2.0);
}

TEST(ScenarioLoader, PaperSimulation2MatchesTheSharedBuilders) {
  const cli::Scenario time = cli::load_scenario_file(kScenarios + "/paper-sim2-min-time.yaml");
  expect_same_problem(time.problem, flatquad::testing::paper_simulation_2_min_time());
  const cli::Scenario effort = cli::load_scenario_file(kScenarios + "/paper-sim2-min-effort.yaml");
  expect_same_problem(effort.problem, flatquad::testing::paper_simulation_2_min_effort());
  for (const cli::Scenario* s : {&time, &effort}) {
    EXPECT_EQ(s->track.plant.arm_length_error, 0.5);
    EXPECT_EQ(s->track.controller.gains.x, (std::array<double, 4>{1e4, 4e3, 500, 40}));
    EXPECT_EQ(s->track.controller.gains.z, (std::array<double, 2>{100, 20}));
    EXPECT_GT(s->track.plant.noise.position, 0.0);
    EXPECT_NEAR(s->track.plant.noise.attitude, 0.1 * M_PI / 180.0, 1e-15);
  }
}

TEST(ScenarioLoader, EveryShippedScenarioLoads) {
  int count = 0;
  for (const auto& e : std::filesystem::directory_iterator(kScenarios)) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    const cli::Scenario s = cli::load_scenario_file(e.path().string(), {true, false});
    EXPECT_TRUE(s.has_plan);
    ++count;
  }
  EXPECT_GE(count, 6);
}

const char* kMinimal = R"(vehicle: {mass: 1.2, inertia: [0.01, 0.02, 0.03], arm_length: 0.25}
plan:
  horizon: 3
  cost: min_snap
  start: {position: [0, 0, 1], attitude_deg: [30, -20], rates_deg: [90, -45]}
  goal: {position: [1, 2, 1], velocity: [0.5, 0, 0], attitude: [0.1, 0.2], rates: [0.3, 0.4]}
  bounds:
    attitude_deg: {min: [-45, -60], max: [45, 60]}
    rates_deg: {max: [180, 360]}
  screening: {obstacle_distance: 2.5}
track:
  poles: {x: [-5, -5, -5, -5], y: [[-2, 1], [-3, 2]], z: [-5, -5]}
  controllers: [ff]
  plant:
    noise: {attitude_deg: 1, rates: 0.5}
    initial_offset: {position: [0.1, 0, 0], attitude_deg: [2, 0]}
)";

TEST(ScenarioLoader, DegreesBecomeRadiansAndDefaultsApply) {
  const cli::Scenario s = cli::load_scenario_text(kMinimal, "minimal.yaml", {true, true});
  const double deg = M_PI / 180.0;
  EXPECT_EQ(s.name, "minimal");  // from the file name
  EXPECT_EQ(s.problem.vehicle.gravity, 9.81);
  EXPECT_DOUBLE_EQ(s.problem.start.pitch, 30 * deg);
  EXPECT_DOUBLE_EQ(s.problem.start.roll, -20 * deg);
  EXPECT_DOUBLE_EQ(s.problem.start.pitch_rate, 90 * deg);
  EXPECT_DOUBLE_EQ(s.problem.start.roll_rate, -45 * deg);
  EXPECT_EQ(s.problem.goal.pitch, 0.1);  // radians as given
  EXPECT_EQ(s.problem.goal.roll_rate, 0.4);
  EXPECT_DOUBLE_EQ(s.problem.bounds.pitch.max, 45 * deg);
  EXPECT_DOUBLE_EQ(s.problem.bounds.roll.min, -60 * deg);
  EXPECT_DOUBLE_EQ(s.problem.bounds.roll_rate.max, 360 * deg);
  EXPECT_EQ(s.problem.bounds.roll_rate.min, -flatquad::kUnbounded);  // one-sided
  EXPECT_EQ(s.problem.cost.derivative_order, 4);
  EXPECT_EQ(s.planner.obstacle_screening_distance, 2.5);
  EXPECT_FALSE(s.planner.screen_lift);
  EXPECT_DOUBLE_EQ(s.track.plant.noise.attitude, 1 * deg);
  EXPECT_EQ(s.track.plant.noise.rates, 0.5);
  EXPECT_DOUBLE_EQ(s.track.plant.initial_offset[flatquad::state_index::kTheta], 2 * deg);
  EXPECT_EQ(s.track.plant.initial_offset[flatquad::state_index::kX], 0.1);
  // poles -> gains: (s + 5)^4 = s^4 + 20 s^3 + 150 s^2 + 500 s + 625 (the paper's gains)
  EXPECT_NEAR(s.track.controller.gains.x[0], 625, 1e-9);
  EXPECT_NEAR(s.track.controller.gains.x[1], 500, 1e-9);
  EXPECT_NEAR(s.track.controller.gains.x[2], 150, 1e-9);
  EXPECT_NEAR(s.track.controller.gains.x[3], 20, 1e-9);
  // (s^2 + 4 s + 5)(s^2 + 6 s + 13) = s^4 + 10 s^3 + 42 s^2 + 82 s + 65
  EXPECT_NEAR(s.track.controller.gains.y[0], 65, 1e-9);
  EXPECT_NEAR(s.track.controller.gains.y[1], 82, 1e-9);
  EXPECT_NEAR(s.track.controller.gains.y[2], 42, 1e-9);
  EXPECT_NEAR(s.track.controller.gains.y[3], 10, 1e-9);
  EXPECT_NEAR(s.track.controller.gains.z[0], 25, 1e-12);
  EXPECT_NEAR(s.track.controller.gains.z[1], 10, 1e-12);
  ASSERT_EQ(s.track.controllers.size(), 1u);
  EXPECT_EQ(s.track.controllers[0], flatquad::ControllerKind::kFeedforward);
}

TEST(ScenarioLoader, ErrorsNameFileLineAndKey) {
  std::string text = kMinimal;
  text.replace(text.find("horizon: 3"), 10, "horizon: -3");
  try {
    cli::load_scenario_text(text, "x.yaml", {true, true});
    FAIL() << "no error";
  } catch (const cli::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "x.yaml:3:12: plan.horizon: expected a number > 0, got -3");
    EXPECT_EQ(e.where().line, 3);
    EXPECT_EQ(e.where().column, 12);
  }
  // the track section is required only when asked for
  std::string no_track = kMinimal;
  no_track = no_track.substr(0, no_track.find("track:"));
  EXPECT_NO_THROW(cli::load_scenario_text(no_track, "x.yaml", {true, false}));
  EXPECT_THROW(cli::load_scenario_text(no_track, "x.yaml", {true, true}), cli::InputError);
}

/// Loading `text` (as x.yaml) fails with an InputError that names the file, `key` and, among
/// the expected values, `expected`.
void expect_input_error(const std::string& text, const std::string& key,
                        const std::string& expected) {
  try {
    cli::load_scenario_text(text, "x.yaml", {true, true});
    ADD_FAILURE() << "no error for " << key;
  } catch (const cli::InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("x.yaml:", 0), 0u) << what;
    EXPECT_NE(what.find(key), std::string::npos) << what;
    EXPECT_NE(what.find(expected), std::string::npos) << what;
  }
}

TEST(ScenarioLoader, SampledIntegratorKey) {
  const cli::Scenario d = cli::load_scenario_text(kMinimal, "minimal.yaml", {true, true});
  EXPECT_EQ(d.track.simulation.sampled_integrator, flatquad::SampledIntegrator::kDormandPrince);
  std::string text = kMinimal;
  text += "  integrator: {control_rate: 500, sampled_method: cvode}\n";
  const cli::Scenario c = cli::load_scenario_text(text, "x.yaml", {true, true});
  EXPECT_EQ(c.track.simulation.sampled_integrator, flatquad::SampledIntegrator::kCvode);
  EXPECT_EQ(c.track.simulation.control_rate, 500.0);
  text = kMinimal;
  text += "  integrator: {sampled_method: rk4}\n";
  expect_input_error(text, "track.integrator.sampled_method", "dormand_prince");
}

TEST(ScenarioLoader, IpoptLinearSolverAndMuOracleKeys) {
  const cli::Scenario d = cli::load_scenario_text(kMinimal, "minimal.yaml", {true, true});
  EXPECT_EQ(d.problem.solver.ipopt_linear_solver, "auto");
  for (const char* ls : {"auto", "dense", "mumps"}) {
    std::string text = kMinimal;
    text.replace(text.find("track:"), 0, std::string("  solver: {linear_solver: ") + ls + "}\n");
    const cli::Scenario s = cli::load_scenario_text(text, "x.yaml", {true, true});
    EXPECT_EQ(s.problem.solver.ipopt_linear_solver, ls);
  }
  std::string text = kMinimal;
  text.replace(text.find("track:"), 0, "  solver: {linear_solver: lapack}\n");
  expect_input_error(text, "plan.solver.linear_solver", "dense");
  // the barrier update oracle
  EXPECT_EQ(d.problem.solver.ipopt_mu_oracle, "quality-function");
  text = kMinimal;
  text.replace(text.find("track:"), 0, "  solver: {mu_oracle: probing}\n");
  EXPECT_EQ(cli::load_scenario_text(text, "x.yaml", {true, true}).problem.solver.ipopt_mu_oracle,
            "probing");
  text = kMinimal;
  text.replace(text.find("track:"), 0, "  solver: {mu_oracle: mehrotra}\n");
  expect_input_error(text, "plan.solver.mu_oracle", "quality-function");
}

// A cheap stand-in for the fuzzer: random byte edits, insertions, deletions and truncations of
// every shipped scenario must either load or be rejected with InputError, never anything else.
TEST(ScenarioLoader, RandomMutationsOnlyEverRaiseInputError) {
  std::mt19937 rng(2024);
  const std::string alphabet = "{}[],:-#&*!|>'\"\n\t 0123456789.eE+-naifx_";
  int rejected = 0, loaded = 0;
  for (const auto& e : std::filesystem::directory_iterator(kScenarios)) {
    if (e.path().extension() != ".yaml") continue;
    const std::string original = read_file(e.path());
    for (int trial = 0; trial < 300; ++trial) {
      std::string text = original;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < edits && !text.empty(); ++k) {
        const std::size_t pos = rng() % text.size();
        switch (rng() % 5) {
          case 0:
            text[pos] = alphabet[rng() % alphabet.size()];
            break;
          case 1:
            text.insert(pos, 1, alphabet[rng() % alphabet.size()]);
            break;
          case 2:
            text.erase(pos, 1 + rng() % 8);
            break;
          case 3:
            text.resize(pos);
            break;
          default:
            text[pos] = static_cast<char>(rng() % 256);
            break;
        }
      }
      try {
        cli::load_scenario_text(text, "mutant.yaml", {true, true});
        ++loaded;
      } catch (const cli::InputError& err) {
        const std::string what = err.what();
        EXPECT_EQ(what.rfind("mutant.yaml", 0), 0u) << what;
        EXPECT_EQ(what.find('\n'), std::string::npos) << what;
        ++rejected;
      } catch (const std::exception& other) {
        ADD_FAILURE() << "not an InputError: " << other.what() << "\n--- input:\n" << text;
      }
    }
  }
  EXPECT_GT(rejected, 0);
  EXPECT_GT(loaded, 0);
}

TEST(EditDistance, CountsEditsAndSuggestsOnlyCloseWords) {
  EXPECT_EQ(cli::edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(cli::edit_distance("", "abc"), 3u);
  EXPECT_EQ(cli::edit_distance("Spline", "spline"), 0u);
  EXPECT_EQ(cli::closest_match("splin", {"spline", "start", "goal"}), "spline");
  EXPECT_EQ(cli::closest_match("obstacle", {"obstacles", "bounds"}), "obstacles");
  EXPECT_EQ(cli::closest_match("xyzzy", {"spline", "start", "goal"}), "");
}

TEST(NumberFormat, RoundTripsEveryDoubleExactly) {
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<std::uint64_t> bits;
  int tested = 0;
  for (int i = 0; i < 20000; ++i) {
    std::uint64_t b = bits(rng);
    double v;
    std::memcpy(&v, &b, sizeof v);
    if (!std::isfinite(v)) continue;
    const std::string s = cli::format_number(v);
    const double back = std::strtod(s.c_str(), nullptr);
    EXPECT_EQ(back, v) << s;
    ++tested;
  }
  EXPECT_GT(tested, 19000);
  EXPECT_EQ(cli::format_number(0.1), "0.1");
  EXPECT_EQ(cli::format_number(-0.0), "0");
  EXPECT_EQ(cli::format_number(std::nan("")), "nan");
}

TEST(JsonText, ProducesJsonThatYamlCppReadsBack) {
  const cli::Json j = {{"text", "a \"quoted\" \\ line\nwith\ttabs"},
                       {"pi", M_PI},
                       {"none", std::nan("")},
                       {"list", cli::json_numbers({1.5, -2e-300, 3})},
                       {"empty", cli::Json::array()},
                       {"nested", {{"flag", true}}}};
  const YAML::Node n = YAML::Load(cli::json_text(j));
  EXPECT_EQ(n["text"].as<std::string>(), "a \"quoted\" \\ line\nwith\ttabs");
  EXPECT_EQ(n["pi"].as<double>(), M_PI);
  EXPECT_TRUE(n["none"].IsNull());
  EXPECT_EQ(n["list"][1].as<double>(), -2e-300);
  EXPECT_EQ(n["empty"].size(), 0u);
  EXPECT_TRUE(n["nested"]["flag"].as<bool>());
}

// The files' layout: two-space indentation, a member or an element per line, arrays of numbers on
// one line, shortest round-trip numbers ("2", not "2.0"), non-finite numbers as null, "{}" and
// "[]" when empty, a final newline.
TEST(JsonText, KeepsTheFilesLayout) {
  const cli::Json j = {{"a", 1},
                       {"x", 2.0},
                       {"list", cli::json_numbers({1.5, 2, INFINITY})},
                       {"objects", cli::Json::array({{{"k", nullptr}}, cli::Json::object()})},
                       {"empty", cli::Json::object()},
                       {"s", "t\u0001"}};
  EXPECT_EQ(cli::json_text(j),
            "{\n"
            "  \"a\": 1,\n"
            "  \"x\": 2,\n"
            "  \"list\": [1.5, 2, null],\n"
            "  \"objects\": [\n"
            "    {\n"
            "      \"k\": null\n"
            "    },\n"
            "    {}\n"
            "  ],\n"
            "  \"empty\": {},\n"
            "  \"s\": \"t\\u0001\"\n"
            "}\n");
}

// Every double reads back to itself through nlohmann's parser (the numbers are the shortest
// round-trip form), and the parsed document equals the written one, key order included.
TEST(JsonText, RoundTripsThroughNlohmannsParser) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> exponent(-300.0, 300.0), sign(-1.0, 1.0);
  cli::Json j = cli::Json::object();
  std::vector<double> values;
  for (int i = 0; i < 2000; ++i)
    values.push_back(std::copysign(std::pow(10.0, exponent(rng)), sign(rng)));
  j["values"] = cli::json_numbers(values);
  j["nested"] = {{"z", 1}, {"a", "text with \"quotes\" and \\ and \n"}};
  const cli::Json back = cli::Json::parse(cli::json_text(j));
  EXPECT_EQ(back, j);
  ASSERT_EQ(back["values"].size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i)
    EXPECT_EQ(back["values"][i].get<double>(), values[i]);
  EXPECT_EQ(back["nested"].begin().key(), "z");
}

// x = A q(s), q = 10 s^3 - 15 s^4 + 6 s^5, s = (t - t0) / T: a single Bezier piece of degree 5
// with control points A (0, 0, 0, 1, 1, 1), i.e. a B-spline with one interval, order 6.
struct Quintic {
  double t0 = 1.0, T = 2.0;
  Eigen::Vector3d from{0.5, -1.0, 2.0}, to{3.0, 1.0, 2.5};
  double q(double s, int k) const {
    const double c[6] = {0, 0, 0, 10, -15, 6};
    double v = 0;
    for (int i = k; i <= 5; ++i) {
      double f = 1;
      for (int m = 0; m < k; ++m) f *= i - m;
      v += c[i] * f * std::pow(s, i - k);
    }
    return v / std::pow(T, k);
  }
  double value(int axis, int k, double t) const {
    return (k == 0 ? from[axis] : 0.0) + (to[axis] - from[axis]) * q((t - t0) / T, k);
  }
  flatquad::FlatTrajectory trajectory() const {
    const auto kv = flatquad::KnotVector::clamped_uniform(1, 6, 5);
    std::array<Eigen::VectorXd, 3> cp;
    for (int a = 0; a < 3; ++a) {
      cp[static_cast<std::size_t>(a)].resize(6);
      cp[static_cast<std::size_t>(a)] << from[a], from[a], from[a], to[a], to[a], to[a];
    }
    return flatquad::FlatTrajectory(kv, cp, t0, t0 + T);
  }
};

std::vector<std::vector<double>> parse_csv(const std::string& text, std::string* header) {
  std::istringstream in(text);
  std::getline(in, *header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ls(line);
    std::string field;
    while (std::getline(ls, field, ',')) row.push_back(std::strtod(field.c_str(), nullptr));
    rows.push_back(row);
  }
  return rows;
}

TEST(PlanCsv, ColumnsValuesAndTheModelAgree) {
  const Quintic ref;
  const flatquad::FlatTrajectory traj = ref.trajectory();
  const flatquad::VehicleParameters vehicle;
  const std::string csv = cli::plan_csv([&](double t) { return traj.jet<4>(t); }, ref.t0,
                                        ref.t0 + ref.T, vehicle, 100.0);
  std::string header;
  const auto rows = parse_csv(csv, &header);
  EXPECT_EQ(header,
            "t,x,y,z,vx,vy,vz,ax,ay,az,jx,jy,jz,sx,sy,sz,theta,phi,theta_dot,phi_dot,u1,u2,u3");
  ASSERT_EQ(rows.size(), 201u);  // 100 Hz over 2 s, both ends
  EXPECT_EQ(rows.front()[0], 1.0);
  EXPECT_EQ(rows.back()[0], 3.0);
  const double M = vehicle.mass, g = vehicle.gravity;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    ASSERT_EQ(r.size(), 23u);
    const double t = r[0];
    for (int k = 0; k <= 4; ++k) {
      for (int a = 0; a < 3; ++a) {
        const double want = ref.value(a, k, t);
        EXPECT_NEAR(r[static_cast<std::size_t>(1 + 3 * k + a)], want, 1e-9 * (1 + std::abs(want)))
            << "t = " << t << " axis " << a << " derivative " << k;
      }
    }
    // translational model (7)-(9) with the CSV's attitude and thrust reproduces the accelerations
    const double th = r[16], ph = r[17], u1 = r[20];
    EXPECT_NEAR(u1 / M * std::sin(th) * std::cos(ph), r[7], 1e-9);
    EXPECT_NEAR(-u1 / M * std::sin(ph), r[8], 1e-9);
    EXPECT_NEAR(u1 / M * std::cos(th) * std::cos(ph) - g, r[9], 1e-9);
    // body rates are the time derivatives of the attitude (central differences)
    if (i > 0 && i + 1 < rows.size()) {
      const double dt = rows[i + 1][0] - rows[i - 1][0];
      EXPECT_NEAR((rows[i + 1][16] - rows[i - 1][16]) / dt, r[18], 2e-3);
      EXPECT_NEAR((rows[i + 1][17] - rows[i - 1][17]) / dt, r[19], 2e-3);
      // torques from the rate derivatives, (10)-(11): theta'' = (l / Iy) u2
      const double th_dd = (rows[i + 1][18] - rows[i - 1][18]) / dt;
      EXPECT_NEAR(th_dd * vehicle.inertia_y / vehicle.arm_length, r[21],
                  2e-3 * std::abs(r[21]) + 2e-5);
    }
  }
  // deterministic: the same text twice
  EXPECT_EQ(csv, cli::plan_csv([&](double t) { return traj.jet<4>(t); }, ref.t0, ref.t0 + ref.T,
                               vehicle, 100.0));
}

TEST(PlanCsv, SampleTimesIncludeBothEndsAtMostOneStepApart) {
  const auto t = cli::sample_times(0.0, 4.53, 100.0);
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_EQ(t.back(), 4.53);
  EXPECT_EQ(t.size(), 454u);
  for (std::size_t i = 1; i < t.size(); ++i) EXPECT_LE(t[i] - t[i - 1], 0.01 + 1e-15);
  EXPECT_EQ(cli::sample_times(0.0, 5.0, 100.0).size(), 501u);
}

TEST(PlanCsv, RebuildingFromSamplesReproducesAPolynomialEverywhere) {
  // A degree-9 polynomial lies in the C^4 degree-9 spline space, so the rebuild is exact.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  double c[3][10];
  for (auto& axis : c) {
    for (double& v : axis) v = u(rng);
  }
  auto value = [&](int a, int k, double t) {
    double s = 0;
    for (int i = k; i < 10; ++i) {
      double f = 1;
      for (int m = 0; m < k; ++m) f *= i - m;
      s += c[a][i] * f * std::pow(t, i - k);
    }
    return s;
  };
  cli::PlanSamples samples;
  for (int i = 0; i <= 40; ++i) {
    const double t = 0.5 + 0.025 * i;
    samples.t.push_back(t);
    flatquad::FlatJet J;
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k <= 4; ++k) J(a, k) = value(a, k, t);
    }
    samples.jets.push_back(J);
  }
  const flatquad::FlatTrajectory tr = cli::trajectory_from_samples(samples, "p.csv");
  for (int i = 0; i <= 400; ++i) {
    const double t = 0.5 + 0.0025 * i;
    const flatquad::FlatJet J = tr.jet<4>(t);
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k <= 4; ++k) {
        // rounding grows with the derivative order (the basis derivatives scale like N^k)
        const double want = value(a, k, t);
        EXPECT_NEAR(J(a, k), want, 1e-9 * std::pow(10.0, k) * (1 + std::abs(want)))
            << t << " " << k;
      }
    }
  }
}

TEST(PlanSummary, ReloadsTheSplineBitForBit) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 3.0);
  const auto kv = flatquad::KnotVector::clamped_uniform(3, 9, 6);
  std::array<Eigen::VectorXd, 3> cp;
  for (auto& v : cp) {
    v.resize(kv.num_control_points());
    for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = n(rng) * std::pow(10.0, n(rng));
  }
  flatquad::PlanResult r;
  r.status = flatquad::PlanStatus::kVerified;
  r.method = flatquad::PlanningMethod::kFlat;
  r.trajectory = flatquad::PlannedTrajectory(flatquad::FlatTrajectory(kv, cp, 0.25, 7.125));
  r.horizon = 6.875;
  r.verification.min_obstacle_clearance = std::numeric_limits<double>::infinity();
  cli::Scenario s;
  s.name = "random";
  s.file = "random.yaml";
  TempDir dir("summary");
  const auto path = (dir / "plan.json").string();
  cli::write_file_atomically(path, cli::plan_summary_json(s, r, {}));
  const cli::LoadedPlan loaded = cli::read_plan_file(path);
  EXPECT_EQ(loaded.status, "verified");
  EXPECT_EQ(loaded.trajectory.t0(), 0.25);
  EXPECT_EQ(loaded.trajectory.tf(), 7.125);
  EXPECT_EQ(loaded.trajectory.knots().knots(), kv.knots());
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(loaded.trajectory.control_points(a), cp[static_cast<std::size_t>(a)]) << a;
  }
  // a failed plan is refused
  r.status = flatquad::PlanStatus::kSolverFailed;
  cli::write_file_atomically(path, cli::plan_summary_json(s, r, {}));
  EXPECT_THROW(cli::read_plan_file(path), cli::InputError);
}

TEST(AtomicFile, CommitReplacesAndAbandonLeavesNothing) {
  TempDir dir("atomic");
  const auto path = (dir / "out.csv").string();
  write_file(path, "old\n");
  {
    cli::AtomicFile f(path);
    f.write("partial");
    EXPECT_EQ(read_file(path), "old\n");  // not visible before commit
  }                                       // abandoned
  EXPECT_EQ(read_file(path), "old\n");
  EXPECT_EQ(list_dir(dir.path()), std::vector<std::string>{"out.csv"});
  cli::write_file_atomically(path, "new\n");
  EXPECT_EQ(read_file(path), "new\n");
  EXPECT_EQ(list_dir(dir.path()), std::vector<std::string>{"out.csv"});
  EXPECT_THROW(cli::AtomicFile((dir / "no-such-dir" / "x").string()), flatquad::Error);
}

TEST(AtomicFile, SigtermInTheMiddleOfAWriteLeavesTheOldFileAndNoTemporary) {
  TempDir dir("atomic-signal");
  const auto path = (dir / "plan.csv").string();
  write_file(path, "old contents\n");
  const pid_t pid = ::fork();
  if (pid == 0) {
    cli::install_signal_cleanup();
    cli::AtomicFile f(path);
    for (int i = 0; i < 1000; ++i) f.write("half of a new file\n");
    ::raise(SIGTERM);  // dies here, between write and commit
    f.commit();
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_EQ(read_file(path), "old contents\n");
  EXPECT_EQ(list_dir(dir.path()), std::vector<std::string>{"plan.csv"});
}

}  // namespace

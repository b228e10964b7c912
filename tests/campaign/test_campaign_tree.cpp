// Key paths on the YAML tree and the emitter: parsing, setting into mappings and lists,
// refusals in words, and emitted text that the scenario loader reads back to the same scenario
// (quoted scalars stay strings).
#include <string>

#include <gtest/gtest.h>

#include "campaign_tree.hpp"
#include "run_command.hpp"
#include "scenario.hpp"

namespace {

using namespace flatquad::cli::campaign;

std::vector<PathStep> parse(const std::string& path) {
  std::string error;
  auto steps = parse_key_path(path, &error);
  EXPECT_EQ(error, "") << path;
  return steps;
}

std::string parse_error(const std::string& path) {
  std::string error;
  const auto steps = parse_key_path(path, &error);
  EXPECT_TRUE(steps.empty()) << path;
  EXPECT_NE(error, "") << path;
  return error;
}

TEST(CampaignKeyPath, ParsesKeysAndIndices) {
  const auto p = parse("plan.obstacles[3].center[0]");
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(p[0].key, "plan");
  EXPECT_EQ(p[1].key, "obstacles");
  EXPECT_TRUE(p[2].is_index);
  EXPECT_EQ(p[2].index, 3u);
  EXPECT_EQ(p[3].key, "center");
  EXPECT_EQ(p[4].index, 0u);
  EXPECT_EQ(key_path_text(p), "plan.obstacles[3].center[0]");
  EXPECT_EQ(key_path_text(parse("vehicle.mass")), "vehicle.mass");
  EXPECT_TRUE(is_path_prefix(parse("plan.obstacles"), p));
  EXPECT_TRUE(is_path_prefix(p, p));
  EXPECT_FALSE(is_path_prefix(parse("plan.obstacles[2]"), p));
  EXPECT_FALSE(is_path_prefix(parse("plan.obstacle"), p));
  for (const char* bad :
       {"", ".a", "a.", "a..b", "a[", "a[x]", "a[-1]", "a]", "a b", "[0]", "a[1]b", "a.b:c"}) {
    parse_error(bad);
  }
}

const char* kTree = R"yaml(
vehicle: {mass: 0.5, inertia: [0.002, 0.002, 0.004]}
plan:
  goal: {position: [5, 11, 0]}
  obstacles:
    - {name: "a", center: [1, 2, 3]}
  horizon: 5.0
track:
  plant: {disturbances: {x: "0.3", y: "cos(t)"}}
)yaml";

TEST(CampaignKeyPath, SetsIntoMappingsAndListsAndCreatesMissingKeys) {
  YAML::Node root = YAML::Load(kTree);
  set_at_path(root, parse("vehicle.mass"), plain_scalar("0.61"));
  set_at_path(root, parse("plan.goal.position[1]"), plain_scalar("-2.5"));
  set_at_path(root, parse("plan.obstacles[0].center[2]"), plain_scalar("7"));
  set_at_path(root, parse("track.plant.noise.seed"), plain_scalar("12"));  // noise: created
  EXPECT_EQ(root["vehicle"]["mass"].Scalar(), "0.61");
  EXPECT_EQ(root["plan"]["goal"]["position"][1].Scalar(), "-2.5");
  EXPECT_EQ(root["plan"]["goal"]["position"][0].Scalar(), "5");  // neighbours untouched
  EXPECT_EQ(root["plan"]["goal"]["position"].size(), 3u);
  EXPECT_EQ(root["plan"]["obstacles"][0]["center"][2].Scalar(), "7");
  EXPECT_EQ(root["track"]["plant"]["noise"]["seed"].Scalar(), "12");
  EXPECT_EQ(root["track"]["plant"]["disturbances"]["y"].Scalar(), "cos(t)");
  EXPECT_EQ(find_at_path(root, parse("plan.goal.position[1]")).Scalar(), "-2.5");
  EXPECT_FALSE(find_at_path(root, parse("plan.goal.velocity")).IsDefined());
}

TEST(CampaignKeyPath, RefusesPathsTheBaseCannotHold) {
  const YAML::Node root = YAML::Load(kTree);
  EXPECT_NE(path_problem(root, parse("plan.goal.position[3]")).find("past the end"),
            std::string::npos);
  EXPECT_NE(path_problem(root, parse("plan.goal.position[3]")).find("3 items"), std::string::npos);
  EXPECT_NE(path_problem(root, parse("plan.horizon.min")).find("scalar"), std::string::npos);
  EXPECT_NE(path_problem(root, parse("plan.goal[0]")).find("not a list"), std::string::npos);
  EXPECT_NE(path_problem(root, parse("plan.start.position[0]")).find("does not exist"),
            std::string::npos);
  EXPECT_NE(path_problem(root, parse("plan.obstacles.center")).find("a list"), std::string::npos);
  EXPECT_EQ(path_problem(root, parse("plan.start.position")), "");  // a new key: the loader decides
  YAML::Node copy = YAML::Clone(root);
  EXPECT_THROW(set_at_path(copy, parse("plan.goal.position[3]"), plain_scalar("1")),
               flatquad::Error);
}

// Every scalar of two trees equal, with the same quoting.
void expect_same_tree(const YAML::Node& a, const YAML::Node& b, const std::string& where) {
  ASSERT_EQ(a.Type(), b.Type()) << where;
  if (a.IsScalar()) {
    EXPECT_EQ(a.Scalar(), b.Scalar()) << where;
    EXPECT_EQ(a.Tag() == "!", b.Tag() == "!") << where << " " << a.Scalar();
  } else if (a.IsSequence()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    for (std::size_t i = 0; i < a.size(); ++i)
      expect_same_tree(a[i], b[i], where + "[" + std::to_string(i) + "]");
  } else if (a.IsMap()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    auto ib = b.begin();
    for (auto ia = a.begin(); ia != a.end(); ++ia, ++ib) {
      EXPECT_EQ(ia->first.Scalar(), ib->first.Scalar()) << where;
      expect_same_tree(ia->second, ib->second, where + "." + ia->first.Scalar());
    }
  }
}

TEST(CampaignEmit, EmittedTextReadsBackToTheSameTreeAndIsStable) {
  const std::string tricky = std::string(kTree) +
                             "extra: {quoted_number: \"0.5\", yes_string: 'yes', colon: \"a: b\", "
                             "empty: ~, multi: \"line 1\\nline 2\", hash: \"x # y\"}\n";
  const YAML::Node root = YAML::Load(tricky);
  const std::string once = emit_yaml(root);
  const YAML::Node back = YAML::Load(once);
  expect_same_tree(root, back, "");
  EXPECT_EQ(emit_yaml(back), once);  // idempotent
}

TEST(CampaignEmit, EveryShippedScenarioLoadsTheSameAfterEmission) {
  namespace fs = std::filesystem;
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(FLATQUAD_SOURCE_DIR) / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    const std::string text = flatquad::testing::read_file(e.path());
    const std::string emitted = emit_yaml(YAML::Load(text));
    flatquad::cli::LoadOptions options;
    options.require_plan = true;
    const auto a = flatquad::cli::load_scenario_text(text, "a.yaml", options);
    const auto b = flatquad::cli::load_scenario_text(emitted, "a.yaml", options);
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.problem.obstacles.size(), b.problem.obstacles.size()) << e.path();
    EXPECT_EQ(a.problem.horizon.duration, b.problem.horizon.duration) << e.path();
    EXPECT_EQ(a.problem.vehicle.mass, b.problem.vehicle.mass) << e.path();
    EXPECT_EQ(a.track.disturbance_expressions, b.track.disturbance_expressions) << e.path();
    expect_same_tree(YAML::Load(text), YAML::Load(emitted), e.path().string());
    ++n;
  }
  EXPECT_GE(n, 5);
}

}  // namespace

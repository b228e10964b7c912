// flatquad-track with track.replan (docs/replanning.md): the moving-obstacle scenario flies clear
// of the obstacle where it truly is while the plan made once collides; replans.csv and the
// summary's "replan" object; bad track.replan and obstacle motion keys exit 2 naming the key.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "run_command.hpp"

namespace {

using flatquad::testing::read_file;
using flatquad::testing::run_command;
using flatquad::testing::TempDir;
using flatquad::testing::write_file;

const std::string kScenarioDir = FLATQUAD_SCENARIO_DIR;

TEST(ReplanningCli, MovingObstacleFliesClearWhereThePlanMadeOnceCollides) {
  TempDir dir("replan");
  const auto r = run_command({FLATQUAD_TRACK_EXE, kScenarioDir + "/moving-obstacle.yaml", "-o",
                              (dir / "out").string(), "--controller", "fb_dob,rff", "--quiet"},
                             dir.path(), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const YAML::Node s = YAML::LoadFile((dir / "out" / "summary.json").string());
  const YAML::Node rp = s["replan"];
  ASSERT_TRUE(rp.IsMap());
  EXPECT_EQ(rp["rate"].as<double>(), 20.0);
  EXPECT_GT(rp["accepted"].as<int>(), 10);
  EXPECT_EQ(rp["updates"].as<int>(), rp["solved"].as<int>() + rp["kept"].as<int>());
  EXPECT_EQ(rp["solved"].as<int>(), rp["accepted"].as<int>() + rp["rejected"].as<int>());
  EXPECT_TRUE(rp["frozen_plan"]["collides"].as<bool>());
  EXPECT_LT(rp["frozen_plan"]["clearance"].as<double>(), 0.0);
  EXPECT_LE(rp["latency_p50_seconds"].as<double>(), rp["latency_p99_seconds"].as<double>());
  for (const auto& c : s["controllers"]) {
    EXPECT_EQ(c["status"].as<std::string>(), "ok") << c["name"].as<std::string>();
    EXPECT_GT(c["clearance"]["min_distance"].as<double>(), 0.0);
  }
  // replans.csv: the header and one row per replan (the first plan included)
  std::istringstream csv(read_file(dir / "out" / "replans.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line,
            "t,splice_t,status,accepted,kept,horizon,iterations,solve_seconds,wall_seconds,cost,"
            "planned_clearance,known_obstacles,solves,rows,predicted_rows,fallback");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, rp["updates"].as<int>() + 1);
}

struct Bad {
  std::string from, to, key;
};

const std::string kPath =
    "path: {x: \"0.7283*(t-2.5) + 0.04139*(t-2.5)^2\", y: \"-0.3311*(t-2.5) + "
    "0.09104*(t-2.5)^2\"}";

TEST(ReplanningCli, BadKeysExitTwoNamingTheKey) {
  const std::string base = read_file(kScenarioDir + "/moving-obstacle.yaml");
  const std::vector<Bad> cases{
      {"replan: {rate: 20,", "replan: {rate: 0,", "track.replan.rate"},
      {"replan: {rate: 20,", "replan: {rate: -5,", "track.replan.rate"},
      {"replan: {rate: 20,", "replan: {rate: 20, horizon: 0,", "track.replan.horizon"},
      {"replan: {rate: 20,", "replan: {rate: 20, horizon: -1,", "track.replan.horizon"},
      {"replan: {rate: 20,", "replan: {rate: 20, sensing_radius: -1,",
       "track.replan.sensing_radius"},
      {"replan: {rate: 20,", "replan: {rate: 20, latency: -0.1,", "track.replan.latency"},
      {"replan: {rate: 20,", "replan: {rate: 20, sensing: 2,", "track.replan.sensing"},
      {"replan: {rate: 20,", "replan: {rate: 20, fallback: snopt,", "track.replan.fallback"},
      {kPath, "velocity: [.nan, 0, 0]", "plan.obstacles[0].motion.velocity[0]"},
      {kPath, "velocity: [1, .inf, 0]", "plan.obstacles[0].motion.velocity[1]"},
      {kPath, "velocity: [1, 2]", "plan.obstacles[0].motion.velocity"},
      {kPath, "path: {x: \"0.7283*(t-2.5\"}", "plan.obstacles[0].motion.path.x"},
      {kPath, "path: {y: \"s*2\"}", "plan.obstacles[0].motion.path.y"},
      {kPath, "path: {x: \"1\", w: \"2\"}", "plan.obstacles[0].motion.path.w"},
      {"      motion:\n        " + kPath, "      motion: {velocity: [1, 0, 0], path: {x: \"t\"}}",
       "plan.obstacles[0].motion"},
  };
  for (const Bad& c : cases) {
    const std::size_t pos = base.find(c.from);
    ASSERT_NE(pos, std::string::npos) << c.from;
    std::string text = base;
    text.replace(pos, c.from.size(), c.to);
    TempDir dir("badreplan");
    write_file(dir / "s.yaml", text);
    const auto r =
        run_command({FLATQUAD_TRACK_EXE, (dir / "s.yaml").string(), "-o", (dir / "out").string()},
                    dir.path(), dir.path());
    EXPECT_EQ(r.exit_code, 2) << c.key << ": " << r.err;
    EXPECT_NE(r.err.find(c.key), std::string::npos) << c.key << ": " << r.err;
    EXPECT_NE(r.err.find("s.yaml:"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out")) << c.key;
  }
}

}  // namespace

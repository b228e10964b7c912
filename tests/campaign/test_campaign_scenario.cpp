// flatquad-campaign scenario: one run of a campaign written as a scenario file reproduces that
// run's row when flatquad-plan or flatquad-track runs it (the cells other than timings, to the
// last digit): a plan campaign over random scenes with two solvers, and a track campaign with
// sampled vehicle values and random disturbance parameters, whose reference is exported too.
// The parameters are written into the expressions as numbers; that substitution evaluates to the
// same bits as the named constants. Bad requests exit with 2.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "campaign_scenario.hpp"
#include "campaign_test_support.hpp"
#include "flatquad/simulation/disturbance_expression.hpp"
#include "number_format.hpp"

namespace {

using namespace flatquad::testing;
namespace cp = flatquad::cli::campaign;
namespace fs = std::filesystem;

CommandResult tool(const fs::path& dir, const std::string& exe, std::vector<std::string> args) {
  fs::create_directories(dir / "capture");
  args.insert(args.begin(), exe);
  return run_command(args, dir, dir / "capture");
}

double number(const std::string& cell) { return std::stod(cell); }

TEST(CampaignScenario, SubstitutedConstantsEvaluateToTheSameBits) {
  const flatquad::ExpressionConstants k{
      {"A", 0.1234567890123456789}, {"w", 2.0 / 3.0}, {"p", -1.0e-7 / 3.0}, {"A2", 1e300 / 7.0}};
  // Names that contain or are contained in a constant's name, numbers with exponents (whose
  // letter is not a name), pi and e, functions.
  const std::vector<std::string> expressions{"A*cos(w*t + p) + A",
                                             "A2*1e-300 - A",
                                             "sin(w*t)*1.5e+0*A + e*pi",
                                             "-A*t^2 + 2E3*p",
                                             "(A>0.1) ? w : p",
                                             "Ab + A",
                                             "_A + A"};
  EXPECT_EQ(cp::substitute_constants("A*cos(w*t + p) + A2", k),
            "(" + flatquad::cli::format_number(k[0].value) + ")*cos((" +
                flatquad::cli::format_number(k[1].value) + ")*t + (" +
                flatquad::cli::format_number(k[2].value) + ")) + (" +
                flatquad::cli::format_number(k[3].value) + ")");
  EXPECT_EQ(cp::substitute_constants("2e3*t + 1.5E-2 + .5e1", k), "2e3*t + 1.5E-2 + .5e1");
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> time(-10.0, 10.0);
  for (const std::string& text : expressions) {
    if (text.find("Ab") != std::string::npos || text.find("_A") != std::string::npos) {
      // Ab and _A are not constants: left alone, so the expression stays invalid the same way.
      EXPECT_NE(cp::substitute_constants(text, k).find(text.substr(0, 2)), std::string::npos);
      continue;
    }
    const flatquad::DisturbanceExpression named(text, "x", k);
    const flatquad::DisturbanceExpression literal(cp::substitute_constants(text, k), "x");
    for (int i = 0; i < 50; ++i) {
      const double t = time(rng);
      const double a = named(t), b = literal(t);
      EXPECT_TRUE(a == b || (std::isnan(a) && std::isnan(b)))
          << text << " -> " << cp::substitute_constants(text, k) << " at t = " << t;
    }
  }
}

TEST(CampaignScenario, APlanRunExportedReproducesItsRowWithBothSolvers) {
  TempDir tmp("campaign-export-plan");
  write_file(tmp / "c.yaml",
             "name: scenes\nbase: " + short_scenario() +
                 "\nmode: plan\nruns: 6\nseed: 5\nsolvers: [ipopt, nlopt]\n"
                 "sample:\n  plan.goal.position[1]: {uniform: [0.8, 1.2]}\n"
                 "scene: {kind: random_forest, count: 2, radius: [0.1, 0.2],\n"
                 "        area: {min: [0.5, -0.5], max: [1.5, 1.5]}, keep_out: 0.3,\n"
                 "        min_gap: 0.2, height: 4, max_attempts: 400}\n");
  CommandResult r = campaign(tmp.path(), {"c.yaml", "-o", "out", "-q", "--no-plots"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto t = cp::parse_csv(read_file(tmp / "out" / "runs.csv"), "runs.csv");
  int compared = 0;
  for (const auto& row : t.rows) {
    if (row[column(t, "run_status")] != "ok") continue;
    const std::string run = row[0];
    const std::string file = "run" + run + ".yaml";
    // From the resolved campaign of the output directory, as a user would after the fact.
    r = campaign(tmp.path(), {"scenario", "out/campaign.yaml", "--run", run, "-o", file});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string text = read_file(tmp / file);
    EXPECT_NE(text.find("# flatquad-campaign scenario: run " + run + " of 6"), std::string::npos);
    EXPECT_NE(text.find("name: scenes-run-" + run), std::string::npos);
    for (const char* solver : {"ipopt", "nlopt"}) {
      const std::string s = solver;
      const std::string json = "run" + run + "-" + s + ".json";
      r = tool(tmp.path(), FLATQUAD_PLAN_EXE,
               {file, "-o", "run.csv", "--summary", json, "--solver", s, "-q"});
      const std::string status = row[column(t, s + ".status")];
      ASSERT_EQ(r.exit_code, status == "verified" ? 0 : 1) << status << "\n" << r.err;
      const YAML::Node j = YAML::LoadFile((tmp / json).string());
      EXPECT_EQ(j["status"].as<std::string>(), status) << run << " " << s;
      EXPECT_EQ(j["solver"]["total_iterations"].as<std::string>(),
                row[column(t, s + ".iterations")])
          << run << " " << s;
      EXPECT_EQ(j["solver"]["solves"].as<std::string>(), row[column(t, s + ".solves")]);
      if (status == "verified") {
        EXPECT_EQ(j["objective"].as<double>(), number(row[column(t, s + ".cost")]))
            << run << " " << s;
        EXPECT_EQ(j["horizon"].as<double>(), number(row[column(t, s + ".horizon")]));
        ++compared;
      }
    }
  }
  EXPECT_GE(compared, 4);
}

TEST(CampaignScenario, ATrackRunExportedWithItsReferenceReproducesItsRow) {
  TempDir tmp("campaign-export-track");
  write_file(tmp / "c.yaml",
             "name: dist\nbase: " + short_scenario() +
                 "\nmode: track\nruns: 4\nseed: 11\n"
                 "set: {track.plant.disturbances.x: \"A*cos(w*t) + 0.05\","
                 " track.plant.disturbances.theta: \"0.01*A\"}\n"
                 "parameters:\n  A: {uniform: [0, 0.4]}\n  w: {uniform: [1, 3]}\n"
                 "sample:\n"
                 "  vehicle.mass: {normal: {mean: 0.5, std: 0.04}, truncate: [0.42, 0.6]}\n"
                 "  track.plant.arm_length_error: {choice: [0, 0.1, 0.2]}\n"
                 "  track.robust.beta: {lognormal: {mu: -1, sigma: 0.5}}\n");
  CommandResult r = campaign(tmp.path(), {"c.yaml", "-o", "out", "-q", "--no-plots"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = campaign(tmp.path(), {"scenario", "c.yaml", "--reference", "-o", "reference.yaml"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(read_file(tmp / "reference.yaml").find("A = 0.2"), std::string::npos);
  r = tool(tmp.path(), FLATQUAD_PLAN_EXE,
           {"reference.yaml", "-o", "ref.csv", "--summary", "reference.json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto t = cp::parse_csv(read_file(tmp / "out" / "runs.csv"), "runs.csv");
  ASSERT_EQ(t.rows.size(), 4u);
  for (const auto& row : t.rows) {
    const std::string run = row[0];
    const std::string file = "run" + run + ".yaml";
    r = campaign(tmp.path(), {"scenario", "c.yaml", "--run", run});  // stdout
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // The parameters are numbers in the expressions: no name of the campaign is left.
    EXPECT_NE(r.out.find("The campaign's parameters are written into"), std::string::npos);
    write_file(tmp / file, r.out);
    const std::string dir = "track" + run;
    r = tool(tmp.path(), FLATQUAD_TRACK_EXE, {file, "--plan", "reference.json", "-o", dir, "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const YAML::Node j = YAML::LoadFile((tmp / dir / "summary.json").string());
    const YAML::Node controllers = j["controllers"];
    ASSERT_EQ(controllers.size(), 2u);
    for (const auto& c : controllers) {
      const std::string k = c["name"].as<std::string>();
      EXPECT_EQ(c["status"].as<std::string>(), row[column(t, k + ".status")]);
      EXPECT_EQ(c["metrics"]["rms_error_3d"].as<double>(), number(row[column(t, k + ".rms_3d")]))
          << "run " << run << " " << k;
      EXPECT_EQ(c["metrics"]["max_error_3d"].as<double>(), number(row[column(t, k + ".max_3d")]))
          << "run " << run << " " << k;
      EXPECT_EQ(c["metrics"]["rms_velocity_error"].as<double>(),
                number(row[column(t, k + ".rms_velocity")]));
    }
  }
}

TEST(CampaignScenario, BadRequestsExitWithTwo) {
  TempDir tmp("campaign-export-bad");
  write_file(tmp / "plan.yaml", "base: " + short_scenario() + "\nmode: plan\nruns: 3\n");
  const struct {
    std::vector<std::string> args;
    std::string expected;
  } cases[] = {
      {{"scenario", "plan.yaml", "--run", "3"}, "--run: expected an integer in [0, 2], got '3'"},
      {{"scenario", "plan.yaml", "--run", "-1"}, "--run: expected an integer in [0, 2]"},
      {{"scenario", "plan.yaml", "--run", "x"}, "--run"},
      {{"scenario", "plan.yaml"}, "expected one of --run I and --reference"},
      {{"scenario", "plan.yaml", "--run", "1", "--reference"}, "expected one of --run I"},
      {{"scenario", "plan.yaml", "--reference"}, "--reference: the campaign's mode is plan"},
      {{"scenario", "missing.yaml", "--run", "0"}, "missing.yaml"},
  };
  for (const auto& c : cases) {
    const CommandResult r = campaign(tmp.path(), c.args);
    EXPECT_EQ(r.exit_code, 2) << c.expected << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  // --runs moves the range, as it moves the campaign.
  EXPECT_EQ(campaign(tmp.path(), {"scenario", "plan.yaml", "--runs", "10", "--run", "9"}).exit_code,
            0);
}

}  // namespace

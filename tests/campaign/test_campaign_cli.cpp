// flatquad-campaign as a user runs it: every class of bad input exits with 2 and names the file,
// line:column and key, writing nothing; the determinism properties (--jobs 1 and 2, one shard
// and N merged, a longer campaign's first runs, a campaign re-run from its resolved file); merge
// refusing foreign, overlapping and incomplete shards; failures of runs recorded, not fatal.
#include <algorithm>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "campaign_test_support.hpp"

namespace {

using namespace flatquad::testing;
namespace fs = std::filesystem;

// A campaign over the short scenario with `body` appended (mode, sample, ...).
std::string campaign_text(const std::string& body, const std::string& mode = "track",
                          int runs = 40) {
  return "name: test\nbase: " + short_scenario() + "\nmode: " + mode +
         "\nruns: " + std::to_string(runs) + "\nseed: 11\n" + body;
}

const char* kSampled = R"(set: {track.plant.disturbances.x: "A*cos(w*t) + 0.05"}
parameters:
  A: {uniform: [0, 0.4]}
  w: {uniform: [1, 3]}
sample:
  vehicle.mass: {normal: {mean: 0.5, std: 0.04}, truncate: [0.42, 0.6]}
  track.plant.arm_length_error: {choice: [0, 0.1, 0.2]}
  track.robust.beta: {lognormal: {mu: -1, sigma: 0.5}}
)";

struct BadCase {
  std::string name;
  std::string text;                   // campaign file
  std::vector<std::string> args;      // after the file and -o
  std::vector<std::string> expected;  // substrings of stderr
};

TEST(CampaignCli, BadInputExitsWithTwoAndNamesTheKey) {
  TempDir tmp("campaign-bad");
  write_file(tmp / "bad-base.yaml", read_file(short_scenario()) + "\n");
  {
    // The base with a bad vehicle mass on line 4.
    std::string b = read_file(short_scenario());
    b = std::regex_replace(b, std::regex("mass: 0.5"), "mass: -0.5");
    write_file(tmp / "bad-base.yaml", b);
  }
  const std::vector<BadCase> cases{
      {"unknown key path",
       campaign_text("sample:\n  vehicle.masss: {uniform: [0.4, 0.6]}\n"),
       {},
       {"campaign.yaml:7:", "sample.vehicle.masss", "unknown key", "did you mean 'mass'"}},
      {"index past the end",
       campaign_text("sample:\n  plan.goal.position[3]: {uniform: [0, 1]}\n", "plan_and_track"),
       {},
       {"campaign.yaml:7:", "sample.plan.goal.position[3]", "past the end"}},
      {"key below a scalar",
       campaign_text("sample:\n  vehicle.mass.x: {uniform: [0, 1]}\n"),
       {},
       {"sample.vehicle.mass.x", "scalar"}},
      {"bad key path syntax",
       campaign_text("sample:\n  vehicle..mass: {uniform: [0, 1]}\n"),
       {},
       {"sample.vehicle..mass", "invalid key path"}},
      {"std < 0",
       campaign_text("sample:\n  vehicle.mass: {normal: {mean: 0.5, std: -0.1}}\n"),
       {},
       {"campaign.yaml:7:", "sample.vehicle.mass.normal.std", "standard deviation >= 0", "-0.1"}},
      {"sigma < 0",
       campaign_text("sample:\n  vehicle.mass: {lognormal: {mu: 0, sigma: -1}}\n"),
       {},
       {"sample.vehicle.mass.lognormal.sigma", ">= 0"}},
      {"uniform lo > hi",
       campaign_text("sample:\n  vehicle.mass: {uniform: [0.6, 0.4]}\n"),
       {},
       {"sample.vehicle.mass.uniform[1]", "upper bound >= the lower bound 0.6"}},
      {"truncate lo > hi",
       campaign_text("sample:\n  vehicle.mass: {normal: {mean: 0.5, std: 1}, truncate: [1, 0]}\n"),
       {},
       {"sample.vehicle.mass.truncate[1]", "upper bound >= the lower bound 1"}},
      {"truncate of probability 0",
       campaign_text(
           "sample:\n  vehicle.mass: {normal: {mean: 0.5, std: 0.01}, truncate: [2, 3]}\n"),
       {},
       {"sample.vehicle.mass.truncate", "probability 0"}},
      {"empty choice",
       campaign_text("sample:\n  vehicle.mass: {choice: []}\n"),
       {},
       {"sample.vehicle.mass.choice", "expected a list of 1 to", "an empty list"}},
      {"two distributions",
       campaign_text("sample:\n  vehicle.mass: {uniform: [0, 1], choice: [1]}\n"),
       {},
       {"sample.vehicle.mass", "expected one distribution"}},
      {"unknown distribution",
       campaign_text("sample:\n  vehicle.mass: {gauss: [0, 1]}\n"),
       {},
       {"sample.vehicle.mass.gauss", "unknown key"}},
      {"a choice the loader refuses",
       campaign_text("sample:\n  vehicle.mass: {choice: [0.5, heavy]}\n"),
       {},
       {"campaign.yaml:7:", "sample.vehicle.mass", "heavy", "expected a number"}},
      {"runs 0", campaign_text("", "track", 0), {}, {"campaign.yaml:4:", "runs", "[1, "}},
      {"runs < 0", campaign_text("", "track", -3), {}, {"runs", "-3"}},
      {"--runs 0", campaign_text(""), {"--runs", "0"}, {"--runs", "got '0'"}},
      {"--shard K = N", campaign_text(""), {"--shard", "3/3"}, {"--shard", "K/N", "'3/3'"}},
      {"--shard N = 0", campaign_text(""), {"--shard", "0/0"}, {"--shard", "'0/0'"}},
      {"--shard words", campaign_text(""), {"--shard", "a/b"}, {"--shard", "'a/b'"}},
      {"--shard no slash", campaign_text(""), {"--shard", "2"}, {"--shard", "'2'"}},
      {"--shard negative", campaign_text(""), {"--shard", "-1/2"}, {"--shard"}},
      {"--shard three parts", campaign_text(""), {"--shard", "1/2/3"}, {"--shard"}},
      {"--jobs 0", campaign_text(""), {"--jobs", "0"}, {"--jobs"}},
      {"--seed -1", campaign_text(""), {"--seed", "-1"}, {"--seed"}},
      {"seed: words", campaign_text("") + "", {}, {}},  // placeholder replaced below
      {"parameter t",
       campaign_text("parameters:\n  t: {uniform: [0, 1]}\n"),
       {},
       {"campaign.yaml:7:", "parameters.t", "shadows", "time"}},
      {"parameter pi",
       campaign_text("parameters:\n  pi: {uniform: [0, 1]}\n"),
       {},
       {"parameters.pi", "shadows"}},
      {"parameter e",
       campaign_text("parameters:\n  e: {uniform: [0, 1]}\n"),
       {},
       {"parameters.e", "shadows"}},
      {"parameter sin",
       campaign_text("parameters:\n  sin: {uniform: [0, 1]}\n"),
       {},
       {"parameters.sin", "built-in function"}},
      {"parameter not a name",
       campaign_text("parameters:\n  2x: {uniform: [0, 1]}\n"),
       {},
       {"parameters.2x", "starts with a letter"}},
      {"parameter choice",
       campaign_text("parameters:\n  A: {choice: [1, 2]}\n"),
       {},
       {"parameters.A.choice", "must be a number"}},
      {"an expression with an unknown name",
       campaign_text("set: {track.plant.disturbances.x: \"B*cos(t)\"}\nparameters:\n  A: {uniform: "
                     "[0, 1]}\n"),
       {},
       {"campaign.yaml:6:", "set.track.plant.disturbances.x", "\"B\"", "t, pi, e and A"}},
      {"parameters in mode plan",
       campaign_text("parameters:\n  A: {uniform: [0, 1]}\n", "plan"),
       {},
       {"parameters", "mode plan"}},
      {"a plan key in mode track",
       campaign_text("sample:\n  plan.goal.position[0]: {uniform: [1, 2]}\n"),
       {},
       {"sample.plan.goal.position[0]", "mode track"}},
      {"a track key in mode plan",
       campaign_text("sample:\n  track.robust.beta: {uniform: [1, 2]}\n", "plan"),
       {},
       {"sample.track.robust.beta", "mode plan"}},
      {"sampled controllers",
       campaign_text("sample:\n  track.controllers: {choice: [fb]}\n"),
       {},
       {"sample.track.controllers", "not sampled"}},
      {"overlapping keys",
       campaign_text("sample:\n  plan.goal.position: {choice: [1]}\n  plan.goal.position[1]: "
                     "{uniform: [0, 1]}\n",
                     "plan"),
       {},
       {"sample.plan.goal.position[1]", "overlaps"}},
      {"unknown top-level key",
       campaign_text("sampel: {}\n"),
       {},
       {"sampel", "did you mean 'sample'"}},
      {"unknown set key",
       campaign_text("set: {vehicle.colour: red}\n"),
       {},
       {"set.vehicle.colour", "unknown key"}},
      {"missing base",
       "base: nowhere.yaml\nmode: track\nruns: 3\n",
       {},
       {"campaign.yaml:1:", "base", "nowhere.yaml"}},
      {"base with an error",
       "base: bad-base.yaml\nmode: track\nruns: 3\n",
       {},
       {"bad-base.yaml:", "vehicle.mass", "expected a number > 0"}},
      {"inline base with an error",
       "mode: track\nruns: 3\nbase:\n  vehicle: {mass: 0.5, inertia: [1, 1, 1], arm_length: 0.2}\n"
       "  plan: {horizon: -1}\n",
       {},
       {"campaign.yaml:5:", "base.plan", "missing required key 'cost'"}},
      {"scene in mode track",
       campaign_text("scene: {kind: random_forest, count: 3, radius: [0.1, 0.2], area: {min: [0, "
                     "0], max: [1, 1]}}\n"),
       {},
       {"scene", "mode track"}},
      {"scene kind",
       campaign_text("scene: {kind: forest}\n", "plan"),
       {},
       {"scene.kind", "random_forest"}},
      {"solvers in mode track", campaign_text("solvers: [ipopt]\n"), {}, {"solvers", "mode track"}},
      {"duplicate solver",
       campaign_text("solvers: [ipopt, ipopt]\n", "plan"),
       {},
       {"solvers[1]", "duplicate"}},
      {"no mode", "base: " + short_scenario() + "\nruns: 3\n", {}, {"missing required key 'mode'"}},
      {"empty file", "", {}, {"campaign.yaml:1:1", "empty"}},
      {"not YAML", "base: [\n", {}, {"campaign.yaml:"}},
  };
  for (BadCase c : cases) {
    if (c.name == "seed: words") {
      c.text = "name: x\nbase: " + short_scenario() + "\nmode: track\nruns: 3\nseed: many\n";
      c.expected = {"campaign.yaml:5:", "seed", "many"};
    }
    SCOPED_TRACE(c.name);
    write_file(tmp / "campaign.yaml", c.text);
    std::vector<std::string> args{"campaign.yaml", "-o", "out"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const CommandResult r = campaign(tmp.path(), args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // one line
    for (const auto& e : c.expected)
      EXPECT_NE(r.err.find(e), std::string::npos) << e << "\n" << r.err;
    EXPECT_FALSE(fs::exists(tmp / "out")) << "nothing may be written for bad input";
    ::testing::Test::RecordProperty(c.name, r.err);
  }
}

TEST(CampaignCli, AnExistingOutputNeedsResumeAndResumeNeedsTheSameCampaign) {
  TempDir tmp("campaign-resume");
  write_file(tmp / "c.yaml", campaign_text(kSampled, "track", 10));
  ASSERT_EQ(campaign(tmp.path(), {"c.yaml", "-o", "out", "-q", "--no-plots"}).exit_code, 0);
  const std::string csv = read_file(tmp / "out" / "runs.csv");
  CommandResult r = campaign(tmp.path(), {"c.yaml", "-o", "out", "-q", "--no-plots"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--resume"), std::string::npos) << r.err;
  r = campaign(tmp.path(), {"c.yaml", "-o", "out", "--seed", "12", "--resume", "-q", "--no-plots"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("hash"), std::string::npos) << r.err;
  r = campaign(tmp.path(),
               {"c.yaml", "-o", "out", "--shard", "0/2", "--resume", "-q", "--no-plots"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("shard 0/1"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(tmp / "out" / "runs.csv"), csv);  // refused: untouched
  // Resuming a finished campaign does nothing but rewrite the same results.
  r = campaign(tmp.path(), {"c.yaml", "-o", "out", "--resume", "-q", "--no-plots"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_file(tmp / "out" / "runs.csv"), csv);
}

TEST(CampaignCli, JobsShardsAndTheResolvedFileGiveTheSameResults) {
  TempDir tmp("campaign-determinism");
  write_file(tmp / "c.yaml", campaign_text(kSampled, "track", 24));
  const auto run = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> args{"c.yaml", "-q", "--no-plots"};
    args.insert(args.end(), extra.begin(), extra.end());
    const CommandResult r = campaign(tmp.path(), args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
  };
  run({"-o", "j1", "--jobs", "1"});
  run({"-o", "j2", "--jobs", "2"});
  for (int k = 0; k < 3; ++k)
    run({"-o", "s" + std::to_string(k), "--shard", std::to_string(k) + "/3"});
  CommandResult m =
      campaign(tmp.path(), {"merge", "s0", "s1", "s2", "-o", "merged", "-q", "--no-plots"});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  // Shards merged in any order give the same directory.
  m = campaign(tmp.path(), {"merge", "s2", "s0", "s1", "-o", "merged2", "-q", "--no-plots"});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const std::string csv = csv_without_timings(tmp / "j1" / "runs.csv");
  const std::string summary = summary_without_timings(tmp / "j1" / "summary.json");
  for (const char* d : {"j2", "merged", "merged2"}) {
    EXPECT_EQ(csv_without_timings(tmp / d / "runs.csv"), csv) << d;
    EXPECT_EQ(summary_without_timings(tmp / d / "summary.json"), summary) << d;
    EXPECT_EQ(read_file(tmp / d / "campaign.yaml"), read_file(tmp / "j1" / "campaign.yaml")) << d;
    EXPECT_EQ(read_file(tmp / d / "state.json"), read_file(tmp / "j1" / "state.json")) << d;
  }
  // Sorted by run index, 24 rows, every run ok for both controllers.
  const auto table =
      flatquad::cli::campaign::parse_csv(read_file(tmp / "j1" / "runs.csv"), "runs.csv");
  ASSERT_EQ(table.rows.size(), 24u);
  const auto fb =
      std::find(table.header.begin(), table.header.end(), "fb.status") - table.header.begin();
  const auto rff =
      std::find(table.header.begin(), table.header.end(), "rff.status") - table.header.begin();
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    EXPECT_EQ(table.rows[i][0], std::to_string(i));
    EXPECT_EQ(table.rows[i][static_cast<std::size_t>(fb)], "ok");
    EXPECT_EQ(table.rows[i][static_cast<std::size_t>(rff)], "ok");
  }
  // The shards' own summaries say which shard they are.
  EXPECT_NE(read_file(tmp / "s1" / "summary.json").find("\"shard\": \"1/3\""), std::string::npos);

  // The resolved campaign.yaml is a campaign file with the same hash and the same runs.
  fs::copy_file(tmp / "j1" / "campaign.yaml", tmp / "resolved.yaml");
  const CommandResult again =
      campaign(tmp.path(), {"resolved.yaml", "-o", "from-resolved", "-q", "--no-plots"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(read_file(tmp / "from-resolved" / "campaign.yaml"),
            read_file(tmp / "j1" / "campaign.yaml"));
  EXPECT_EQ(csv_without_timings(tmp / "from-resolved" / "runs.csv"), csv);

  // Run i depends on (seed, i) only: the first 10 rows of a 24-run campaign are a 10-run one's.
  run({"-o", "twenty", "--runs", "10"});
  const std::string twenty = csv_without_timings(tmp / "twenty" / "runs.csv");
  EXPECT_EQ(csv.substr(0, twenty.size()), twenty);
  EXPECT_NE(read_file(tmp / "twenty" / "campaign.yaml"), read_file(tmp / "j1" / "campaign.yaml"));
}

TEST(CampaignCli, AddingASampledKeyLeavesTheOtherDrawsAlone) {
  TempDir tmp("campaign-streams");
  write_file(tmp / "a.yaml", campaign_text(kSampled, "track", 10));
  write_file(tmp / "b.yaml", campaign_text(std::string(kSampled) +
                                               "  track.robust.epsilon: {uniform: [0.05, 0.2]}\n",
                                           "track", 10));
  ASSERT_EQ(campaign(tmp.path(), {"a.yaml", "-o", "a", "-q", "--no-plots"}).exit_code, 0);
  ASSERT_EQ(campaign(tmp.path(), {"b.yaml", "-o", "b", "-q", "--no-plots"}).exit_code, 0);
  const auto ta = flatquad::cli::campaign::parse_csv(read_file(tmp / "a" / "runs.csv"), "a");
  const auto tb = flatquad::cli::campaign::parse_csv(read_file(tmp / "b" / "runs.csv"), "b");
  for (const std::string col :
       {"seed", "vehicle.mass", "track.plant.arm_length_error", "track.robust.beta", "parameters.A",
        "parameters.w", "track.plant.noise.seed"}) {
    const auto ia = std::find(ta.header.begin(), ta.header.end(), col) - ta.header.begin();
    const auto ib = std::find(tb.header.begin(), tb.header.end(), col) - tb.header.begin();
    ASSERT_LT(static_cast<std::size_t>(ia), ta.header.size()) << col;
    ASSERT_LT(static_cast<std::size_t>(ib), tb.header.size()) << col;
    for (std::size_t r = 0; r < ta.rows.size(); ++r) {
      EXPECT_EQ(ta.rows[r][static_cast<std::size_t>(ia)], tb.rows[r][static_cast<std::size_t>(ib)])
          << col;
    }
  }
}

TEST(CampaignCli, MergeRefusesForeignOverlappingAndIncompleteShards) {
  TempDir tmp("campaign-merge");
  write_file(tmp / "c.yaml", campaign_text(kSampled, "track", 12));
  const auto shard = [&](const std::string& dir, const std::string& k, const std::string& seed) {
    const CommandResult r = campaign(
        tmp.path(), {"c.yaml", "-o", dir, "--shard", k, "--seed", seed, "-q", "--no-plots"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  };
  shard("a0", "0/2", "11");
  shard("a1", "1/2", "11");
  shard("b1", "1/2", "12");
  const auto merge = [&](const std::vector<std::string>& dirs) {
    std::vector<std::string> args{"merge"};
    args.insert(args.end(), dirs.begin(), dirs.end());
    for (const char* a : {"-o", "m", "-q", "--no-plots"}) args.emplace_back(a);
    return campaign(tmp.path(), args);
  };
  CommandResult r = merge({"a0", "b1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("different campaigns"), std::string::npos) << r.err;
  r = merge({"a0", "a0", "a1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("overlapping shards: run 0"), std::string::npos) << r.err;
  r = merge({"a0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing runs: runs 6-11"), std::string::npos) << r.err;
  r = merge({"a0", "nowhere"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("'nowhere'"), std::string::npos) << r.err;
  // An edited campaign.yaml no longer has the hash it records.
  fs::create_directories(tmp / "edited");
  for (const char* f : {"campaign.yaml", "state.json", "runs.csv"})
    fs::copy_file(tmp / "a0" / f, tmp / "edited" / f);
  std::string yaml = read_file(tmp / "edited" / "campaign.yaml");
  yaml = std::regex_replace(yaml, std::regex("arm_length: 0.2"), "arm_length: 0.25");
  write_file(tmp / "edited" / "campaign.yaml", yaml);
  r = merge({"edited", "a1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not the hash of its content"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "m"));
  r = merge({"a0", "a1"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(CampaignCli, FailedRunsAreRecordedNotFatal) {
  TempDir tmp("campaign-failures");
  // Planning with 1 iteration fails; masses below 0 are refused by the loader; tiny divergence
  // limits stop the tracking.
  write_file(tmp / "c.yaml", campaign_text("sample:\n"
                                           "  plan.solver.max_iterations: {choice: [1, 300]}\n"
                                           "  vehicle.mass: {normal: {mean: 0.5, std: 0.3}}\n"
                                           "  track.divergence_limit: {choice: [0.0001, 100]}\n",
                                           "plan_and_track", 40));
  const CommandResult r = campaign(tmp.path(), {"c.yaml", "-o", "out", "--no-plots"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto t =
      flatquad::cli::campaign::parse_csv(read_file(tmp / "out" / "runs.csv"), "runs.csv");
  int invalid = 0, solver_failed = 0, no_plan = 0, diverged = 0, ok = 0;
  for (const auto& row : t.rows) {
    const std::string status = row[column(t, "run_status")];
    if (status == "invalid scenario") {
      ++invalid;
      EXPECT_NE(row[column(t, "run_message")].find("vehicle.mass: expected a number > 0"),
                std::string::npos);
      EXPECT_LE(std::stod(row[column(t, "vehicle.mass")]), 0.0);
      continue;
    }
    ASSERT_EQ(status, "ok");
    const std::string plan = row[column(t, "ipopt.status")];
    if (row[column(t, "plan.solver.max_iterations")] == "1") {
      EXPECT_EQ(plan, "solver failed");
      EXPECT_NE(row[column(t, "ipopt.failure")].find("solver failed"), std::string::npos);
      EXPECT_EQ(row[column(t, "fb.status")], "no plan");
      ++solver_failed;
      ++no_plan;
      continue;
    }
    EXPECT_EQ(plan, "verified");
    EXPECT_EQ(row[column(t, "ipopt.verified")], "1");
    if (row[column(t, "track.divergence_limit")] == "0.0001") {
      EXPECT_EQ(row[column(t, "rff.status")], "diverged");
      EXPECT_NE(row[column(t, "rff.failure")], "");
      ++diverged;
    } else {
      EXPECT_EQ(row[column(t, "rff.status")], "ok");
      ++ok;
    }
  }
  EXPECT_GT(invalid, 0);
  EXPECT_GT(solver_failed, 0);
  EXPECT_GT(diverged, 0);
  EXPECT_GT(ok, 0);
  const std::string summary = read_file(tmp / "out" / "summary.json");
  EXPECT_NE(summary.find("\"cause\": \"invalid scenario\""), std::string::npos);
  EXPECT_NE(summary.find("\"cause\": \"solver failed\""), std::string::npos);
  EXPECT_NE(summary.find("\"cause\": \"diverged\""), std::string::npos);
  (void)no_plan;
}

TEST(CampaignCli, AReferenceThatCannotBePlannedExitsWithOneAndWritesNothing) {
  TempDir tmp("campaign-reference");
  write_file(tmp / "c.yaml", campaign_text("set: {plan.solver.max_iterations: 1}\n", "track", 5));
  const CommandResult r = campaign(tmp.path(), {"c.yaml", "-o", "out", "--no-plots"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("planning the reference of mode track failed: solver failed"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(tmp / "out"));
}

TEST(CampaignCli, ScenesArePlannedAndIncompleteScenesRecorded) {
  TempDir tmp("campaign-scene");
  write_file(tmp / "c.yaml",
             campaign_text("solvers: [ipopt, nlopt]\n"
                           "scene: {kind: random_forest, count: 2, radius: [0.1, 0.2],\n"
                           "        area: {min: [0.5, -0.5], max: [1.5, 1.5]}, keep_out: 0.3,\n"
                           "        min_gap: 0.2, height: 4, max_attempts: 40}\n",
                           "plan", 12));
  const CommandResult r = campaign(tmp.path(), {"c.yaml", "-o", "out", "-q", "--no-plots"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto t =
      flatquad::cli::campaign::parse_csv(read_file(tmp / "out" / "runs.csv"), "runs.csv");
  int planned = 0;
  for (const auto& row : t.rows) {
    const std::string status = row[column(t, "run_status")];
    if (status == "scene incomplete") {
      EXPECT_NE(row[column(t, "run_message")].find("of 2 obstacles in 40 attempts"),
                std::string::npos);
      continue;
    }
    ASSERT_EQ(status, "ok") << row[column(t, "run_message")];
    EXPECT_EQ(row[column(t, "scene.obstacles")], "2");
    for (const char* s : {"ipopt", "nlopt"}) {
      const std::string st = row[column(t, std::string(s) + ".status")];
      if (st == "verified") {
        // The verified plan keeps its distance from the generated trunks.
        EXPECT_GE(std::stod(row[column(t, std::string(s) + ".min_clearance")]), 0.05 - 1e-3);
        ++planned;
      }
    }
  }
  EXPECT_GT(planned, 0);
}

}  // namespace

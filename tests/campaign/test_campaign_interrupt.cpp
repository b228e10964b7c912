// Interrupting flatquad-campaign: SIGINT stops it with complete rows only and a resumable
// state; a second SIGINT abandons the runs in progress and still leaves complete rows and no
// temporary files; SIGKILL and a cut-off last line are recovered by --resume too. Every resumed
// directory equals an uninterrupted run apart from the timings; merge names an unfinished shard.
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "campaign_test_support.hpp"

namespace {

using namespace flatquad::testing;
namespace fs = std::filesystem;

constexpr int kRuns = 1000;

std::string campaign_file() {
  return "name: interrupt\nbase: " + short_scenario() +
         "\nmode: track\nruns: " + std::to_string(kRuns) +
         "\nseed: 3\nsample:\n  vehicle.mass: {uniform: [0.45, 0.55]}\n"
         "  track.plant.arm_length_error: {uniform: [0, 0.3]}\n";
}

std::size_t lines_in(const fs::path& p) {
  const std::string s = read_file(p);
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

// Starts the campaign, waits until runs.csv holds `rows` rows, sends `signals` (one after the
// other, `gap` apart), and returns how it ended.
CommandResult interrupt(const TempDir& tmp, const std::string& out, std::size_t rows,
                        const std::vector<int>& signals, std::chrono::milliseconds gap) {
  fs::create_directories(tmp / ("capture-" + out));
  const pid_t pid =
      start_command({campaign_exe(), "c.yaml", "-o", out, "--jobs", "2", "--no-plots"}, tmp.path(),
                    tmp / ("capture-" + out));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(tmp / out / "runs.csv") && lines_in(tmp / out / "runs.csv") >= rows + 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  for (int sig : signals) {
    ::kill(pid, sig);
    std::this_thread::sleep_for(gap);
  }
  return wait_command(pid, tmp / ("capture-" + out));
}

// runs.csv holds only complete rows of the right width; returns their number.
std::size_t check_complete_rows(const fs::path& file) {
  const std::string text = read_file(file);
  EXPECT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "a cut-off last line";
  const auto table = flatquad::cli::campaign::parse_csv(text, file.string());
  EXPECT_EQ(table.complete_bytes, text.size());
  for (const auto& row : table.rows) EXPECT_EQ(row.size(), table.header.size());
  return table.rows.size();
}

void expect_no_temporary_files(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
}

class CampaignInterrupt : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir("campaign-interrupt");
    write_file(*tmp_ / "c.yaml", campaign_file());
    const CommandResult r =
        campaign(tmp_->path(), {"c.yaml", "-o", "reference", "-q", "--no-plots"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    reference_csv_ = csv_without_timings(*tmp_ / "reference" / "runs.csv");
    reference_summary_ = summary_without_timings(*tmp_ / "reference" / "summary.json");
  }
  static void TearDownTestSuite() { delete tmp_; }

  static void resume_and_compare(const std::string& out) {
    const CommandResult r =
        campaign(tmp_->path(), {"c.yaml", "-o", out, "--resume", "-q", "--no-plots"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(csv_without_timings(*tmp_ / out / "runs.csv"), reference_csv_);
    EXPECT_EQ(summary_without_timings(*tmp_ / out / "summary.json"), reference_summary_);
    EXPECT_EQ(read_file(*tmp_ / out / "state.json"), read_file(*tmp_ / "reference" / "state.json"));
  }

  static TempDir* tmp_;
  static std::string reference_csv_, reference_summary_;
};

TempDir* CampaignInterrupt::tmp_ = nullptr;
std::string CampaignInterrupt::reference_csv_, CampaignInterrupt::reference_summary_;

TEST_F(CampaignInterrupt, SigintLeavesCompleteRowsAndAResumableState) {
  const CommandResult r = interrupt(*tmp_, "a", 30, {SIGINT}, std::chrono::milliseconds(0));
  EXPECT_EQ(r.signal, SIGINT) << r.err;  // dies of the signal, as a shell expects
  EXPECT_NE(r.err.find("interrupted"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--resume"), std::string::npos) << r.err;
  const std::size_t rows = check_complete_rows(*tmp_ / "a" / "runs.csv");
  EXPECT_GE(rows, 30u);
  ASSERT_LT(rows, static_cast<std::size_t>(kRuns)) << "finished before the signal: not a test";
  const std::string state = read_file(*tmp_ / "a" / "state.json");
  EXPECT_NE(state.find("\"status\": \"interrupted\""), std::string::npos) << state;
  EXPECT_NE(state.find("\"runs_done\": " + std::to_string(rows)), std::string::npos) << state;
  EXPECT_FALSE(fs::exists(*tmp_ / "a" / "summary.json"));  // only a finished campaign has one
  expect_no_temporary_files(*tmp_ / "a");
  resume_and_compare("a");
}

TEST_F(CampaignInterrupt, ASecondSigintAbandonsTheRunsInProgressCleanly) {
  const CommandResult r = interrupt(*tmp_, "b", 30, {SIGINT, SIGINT}, std::chrono::milliseconds(1));
  EXPECT_EQ(r.signal, SIGINT) << r.err;
  const std::size_t rows = check_complete_rows(*tmp_ / "b" / "runs.csv");
  ASSERT_LT(rows, static_cast<std::size_t>(kRuns));
  expect_no_temporary_files(*tmp_ / "b");
  resume_and_compare("b");
}

TEST_F(CampaignInterrupt, SigkillAndACutOffLineAreRecoveredByResume) {
  const CommandResult r = interrupt(*tmp_, "c", 30, {SIGKILL}, std::chrono::milliseconds(0));
  EXPECT_EQ(r.signal, SIGKILL);
  ASSERT_LT(check_complete_rows(*tmp_ / "c" / "runs.csv"), static_cast<std::size_t>(kRuns));
  // What a crash in the middle of a write would leave: part of a row without its newline.
  const std::string text = read_file(*tmp_ / "c" / "runs.csv");
  write_file(*tmp_ / "c" / "runs.csv", text + "1499,123,0.5");
  resume_and_compare("c");
}

TEST_F(CampaignInterrupt, MergeNamesAnUnfinishedShard) {
  fs::create_directories(*tmp_ / "capture-s");
  // Shard 0/2 interrupted, shard 1/2 complete.
  const pid_t pid = start_command(
      {campaign_exe(), "c.yaml", "-o", "s0", "--shard", "0/2", "--jobs", "2", "--no-plots", "-q"},
      tmp_->path(), *tmp_ / "capture-s");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline &&
         !(fs::exists(*tmp_ / "s0" / "runs.csv") && lines_in(*tmp_ / "s0" / "runs.csv") > 20)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(pid, SIGTERM);  // Slurm's way of stopping a job: handled like SIGINT
  const CommandResult stopped = wait_command(pid, *tmp_ / "capture-s");
  EXPECT_EQ(stopped.signal, SIGTERM) << stopped.err;
  ASSERT_EQ(campaign(tmp_->path(), {"c.yaml", "-o", "s1", "--shard", "1/2", "-q", "--no-plots"})
                .exit_code,
            0);
  const CommandResult m = campaign(tmp_->path(), {"merge", "s0", "s1", "-o", "m", "--no-plots"});
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.err.find("missing runs"), std::string::npos) << m.err;
  EXPECT_NE(m.err.find("'s0' is interrupted"), std::string::npos) << m.err;
  ASSERT_EQ(campaign(tmp_->path(),
                     {"c.yaml", "-o", "s0", "--shard", "0/2", "--resume", "-q", "--no-plots"})
                .exit_code,
            0);
  ASSERT_EQ(campaign(tmp_->path(), {"merge", "s0", "s1", "-o", "m", "-q", "--no-plots"}).exit_code,
            0);
  EXPECT_EQ(csv_without_timings(*tmp_ / "m" / "runs.csv"), reference_csv_);
  EXPECT_EQ(summary_without_timings(*tmp_ / "m" / "summary.json"), reference_summary_);
}

}  // namespace

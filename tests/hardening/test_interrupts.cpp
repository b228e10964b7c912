// Interrupted runs (issue 7): SIGINT or SIGTERM sent to flatquad-plan and flatquad-track while
// they compute, and while they write their (large) outputs, leave each output either as it was
// before (OLD) or exactly as an uninterrupted run writes it (NEW), never part of one, and no
// temporary file behind. The process dies by the signal (exit status 128 + n in a shell).
//
// Two kinds of timing: signals at delays spread over the whole run, and signals sent the moment
// the n-th temporary output file appears in the directory, which lands them inside a write.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "run_command.hpp"

namespace {

using flatquad::testing::list_dir;
using flatquad::testing::read_file;
using flatquad::testing::start_command;
using flatquad::testing::TempDir;
using flatquad::testing::wait_command;
using flatquad::testing::without_timings;
using flatquad::testing::write_file;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const std::string kScenarios = FLATQUAD_SCENARIO_DIR;

struct Tool {
  std::string label;
  std::vector<std::string> argv;     // run in the test directory
  std::vector<std::string> outputs;  // relative paths
  std::string scenario_text;         // written to s.yaml when not empty
  std::size_t large_outputs = 0;     // the first outputs written are the large CSVs
};

/// The plan of paper Simulation 1 sampled at 20 kHz: a 35 MB CSV and its summary.
Tool plan_tool() {
  return {"flatquad-plan",
          {FLATQUAD_PLAN_EXE, kScenarios + "/paper-sim1.yaml", "-o", "plan.csv", "--summary",
           "plan.json", "--rate", "20000", "--quiet"},
          {"plan.csv", "plan.json"},
          "",
          1};
}

/// Four controllers tracking the nominal plan for 40 s at 1 kHz: four CSVs of about 15 MB.
Tool track_tool() {
  std::string text = read_file(kScenarios + "/nominal-tracking.yaml");
  const std::string from = "output_rate: 100, control_rate: continuous}";
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos);
  if (pos != std::string::npos) {
    text.replace(pos, from.size(), "output_rate: 1000, control_rate: continuous, duration: 40}");
  }
  return {"flatquad-track",
          {FLATQUAD_TRACK_EXE, "s.yaml", "-o", "out", "--quiet"},
          {"out/summary.json", "out/track_fb.csv", "out/track_ff.csv", "out/track_rfb.csv",
           "out/track_rff.csv"},
          text,
          4};
}

/// A fresh directory with OLD versions of every output.
void prepare(const TempDir& dir, const Tool& tool) {
  fs::create_directory(dir / "out");
  if (!tool.scenario_text.empty()) write_file(dir / "s.yaml", tool.scenario_text);
  for (const auto& o : tool.outputs) write_file(dir / o, "OLD " + o + "\n");
}

bool is_temporary(const std::string& name) { return name.find(".tmp-") != std::string::npos; }

std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& sub : {dir, dir / "out"}) {
    if (!fs::is_directory(sub)) continue;
    for (const auto& name : list_dir(sub)) {
      if (is_temporary(name)) found.push_back(name);
    }
  }
  return found;
}

class Interrupts : public ::testing::TestWithParam<int> {
 protected:
  Tool tool() const { return GetParam() == 0 ? plan_tool() : track_tool(); }

  /// Uninterrupted runs: the NEW outputs and how long the fastest of three took (the signals'
  /// delays are fractions of it: a slow reference run on a loaded machine would otherwise put
  /// most signals after the end of the runs that follow).
  void reference_run(const Tool& t) {
    seconds_ = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i) {
      TempDir dir("interrupt-reference");
      TempDir capture("capture");
      prepare(dir, t);
      const auto start = Clock::now();
      const auto r =
          wait_command(start_command(t.argv, dir.path(), capture.path()), capture.path());
      seconds_ = std::min(seconds_, std::chrono::duration<double>(Clock::now() - start).count());
      ASSERT_EQ(r.exit_code, 0) << r.err;
      for (const auto& o : t.outputs) new_[o] = read_file(dir / o);
    }
  }

  /// Every output is OLD or NEW; returns how many are NEW.
  int check_outputs(const TempDir& dir, const Tool& t) {
    int fresh = 0;
    for (const auto& o : t.outputs) {
      const std::string text = read_file(dir / o);
      const bool old = text == "OLD " + o + "\n";
      const bool complete = o.find(".json") != std::string::npos
                                ? without_timings(text) == without_timings(new_[o])
                                : text == new_[o];
      EXPECT_TRUE(old || complete) << o << " is neither the old file nor the new one ("
                                   << text.size() << " bytes, expected " << new_[o].size() << ")";
      fresh += complete ? 1 : 0;
    }
    EXPECT_TRUE(temporaries(dir.path()).empty())
        << "temporary file left: " << temporaries(dir.path()).front();
    return fresh;
  }

  void expect_died_by(const flatquad::testing::CommandResult& r, int sig) {
    // the signal may also come after a normal exit when the run was quicker than the delay
    EXPECT_TRUE(r.signal == sig || (r.signal == 0 && r.exit_code == 0))
        << "signal " << r.signal << ", exit " << r.exit_code << ": " << r.err;
  }

  double seconds_ = 0.0;
  std::map<std::string, std::string> new_;
};

TEST_P(Interrupts, SignalsAtAnyTimeLeaveTheOldOrTheNewOutputs) {
  const Tool t = tool();
  ASSERT_NO_FATAL_FAILURE(reference_run(t));
  constexpr int kRuns = 12;
  int killed = 0, all_old = 0;
  for (int k = 0; k < kRuns; ++k) {
    const int sig = k % 2 == 0 ? SIGINT : SIGTERM;
    const double delay = seconds_ * 1.1 * (k + 0.5) / kRuns;
    SCOPED_TRACE(t.label + ": signal " + std::to_string(sig) + " after " + std::to_string(delay) +
                 " s of about " + std::to_string(seconds_) + " s");
    TempDir dir("interrupt");
    TempDir capture("capture");
    prepare(dir, t);
    const pid_t pid = start_command(t.argv, dir.path(), capture.path());
    std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    ::kill(pid, sig);
    const auto r = wait_command(pid, capture.path());
    expect_died_by(r, sig);
    killed += r.signal == sig ? 1 : 0;
    all_old += check_outputs(dir, t) == 0 ? 1 : 0;
  }
  EXPECT_GE(killed, kRuns / 2);  // most signals arrived while it ran
  EXPECT_GE(all_old, 1);
}

TEST_P(Interrupts, SignalsDuringTheWriteLeaveTheOldOrTheNewOutputs) {
  const Tool t = tool();
  ASSERT_NO_FATAL_FAILURE(reference_run(t));
  // n-th temporary file seen: the signal lands while output n is being written (after n - 1
  // outputs were committed). Only the large CSVs take long enough to be seen reliably; the
  // small summaries are written after them.
  int during_write = 0;
  for (std::size_t n = 1; n <= t.large_outputs; ++n) {
    for (const int sig : {SIGINT, SIGTERM}) {
      SCOPED_TRACE(t.label + ": signal " + std::to_string(sig) + " at temporary file " +
                   std::to_string(n));
      TempDir dir("interrupt-write");
      TempDir capture("capture");
      prepare(dir, t);
      const pid_t pid = start_command(t.argv, dir.path(), capture.path());
      std::vector<std::string> seen;
      bool sent = false;
      const auto give_up = Clock::now() + std::chrono::seconds(120);
      while (!sent && Clock::now() < give_up) {
        int status = 0;
        if (::waitpid(pid, &status, WNOHANG) == pid) {
          // finished before we saw it: only possible when the file was too quick to catch
          ADD_FAILURE() << "the run ended before temporary file " << n << " was seen";
          return;
        }
        for (const auto& name : temporaries(dir.path())) {
          if (std::find(seen.begin(), seen.end(), name) == seen.end()) seen.push_back(name);
        }
        if (seen.size() >= n) {
          ::kill(pid, sig);
          sent = true;
        }
      }
      ASSERT_TRUE(sent);
      const auto r = wait_command(pid, capture.path());
      expect_died_by(r, sig);
      const int fresh = check_outputs(dir, t);
      // the outputs committed before the n-th started are new (outputs are written in order)
      EXPECT_GE(fresh, static_cast<int>(n) - 1);
      during_write += r.signal == sig ? 1 : 0;
    }
  }
  EXPECT_GE(during_write, 1);
}

INSTANTIATE_TEST_SUITE_P(Tools, Interrupts, ::testing::Values(0, 1),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return std::string(info.param == 0 ? "Plan" : "Track");
                         });

}  // namespace

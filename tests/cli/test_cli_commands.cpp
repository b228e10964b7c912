// The real executables end to end: flatquad-plan's outputs and exit codes, the exact round trip
// plan.json -> flatquad-track, determinism, failures (solver, iteration limit, controller guard)
// with exit code 1, and an interrupted run that leaves the old outputs intact.
#include <gtest/gtest.h>

#include <signal.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "run_command.hpp"

namespace {

using flatquad::testing::CommandResult;
using flatquad::testing::list_dir;
using flatquad::testing::read_file;
using flatquad::testing::run_command;
using flatquad::testing::TempDir;
using flatquad::testing::write_file;
namespace fs = std::filesystem;

const std::string kPlan = FLATQUAD_PLAN_EXE;
const std::string kTrack = FLATQUAD_TRACK_EXE;
const std::string kNominal = std::string(FLATQUAD_SCENARIO_DIR) + "/nominal-tracking.yaml";

struct Csv {
  std::string header;
  std::vector<std::vector<double>> rows;
  std::size_t column(const std::string& name) const {
    std::stringstream s(header);
    std::string field;
    for (std::size_t i = 0; std::getline(s, field, ','); ++i) {
      if (field == name) return i;
    }
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Csv read_csv(const fs::path& p) {
  Csv csv;
  std::istringstream in(read_file(p));
  std::getline(in, csv.header);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ls(line);
    std::string field;
    while (std::getline(ls, field, ',')) row.push_back(std::strtod(field.c_str(), nullptr));
    csv.rows.push_back(row);
  }
  return csv;
}

// The nominal scenario with `from` replaced by `to`, written to dir/name.
std::string variant(const TempDir& dir, const std::string& name, const std::string& from,
                    const std::string& to) {
  std::string text = read_file(kNominal);
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  write_file(dir / name, text);
  return (dir / name).string();
}

class Commands : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("commands");
    capture_ = new TempDir("capture");
    first_ = run_command({kPlan, kNominal, "-o", "plan.csv", "--summary", "plan.json"},
                         dir_->path(), capture_->path());
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete capture_;
  }
  CommandResult run(const std::vector<std::string>& argv) {
    return run_command(argv, dir_->path(), capture_->path());
  }
  static TempDir* dir_;
  static TempDir* capture_;
  static CommandResult first_;
};
TempDir* Commands::dir_ = nullptr;
TempDir* Commands::capture_ = nullptr;
CommandResult Commands::first_;

TEST_F(Commands, PlanSucceedsAndWritesTheDocumentedCsv) {
  ASSERT_EQ(first_.exit_code, 0) << first_.out << first_.err;
  EXPECT_TRUE(first_.err.empty()) << first_.err;
  EXPECT_NE(first_.out.find("status        verified"), std::string::npos) << first_.out;
  const Csv csv = read_csv(dir_->path() / "plan.csv");
  EXPECT_EQ(csv.header,
            "t,x,y,z,vx,vy,vz,ax,ay,az,jx,jy,jz,sx,sy,sz,theta,phi,theta_dot,phi_dot,u1,u2,u3");
  ASSERT_EQ(csv.rows.size(), 401u);  // 4 s at 100 Hz, both ends
  const auto& first = csv.rows.front();
  const auto& last = csv.rows.back();
  EXPECT_EQ(first[0], 0.0);
  EXPECT_EQ(last[0], 4.0);
  // boundary states of the scenario: at rest, level, at (0, 0, 1) and (3, 2, 2). Level attitude
  // with zero body rates means x'' = y'' = 0 and x''' = y''' = 0 at both ends (pitch and roll
  // are atan2(x'', z'' + g) and atan2(-y'', ...)); z'' and z''' stay free.
  const double start[3] = {0, 0, 1}, goal[3] = {3, 2, 2};
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(first[1 + a], start[a], 1e-8);
    EXPECT_NEAR(last[1 + a], goal[a], 1e-8);
    EXPECT_NEAR(first[4 + a], 0.0, 1e-8);  // velocity
    EXPECT_NEAR(last[4 + a], 0.0, 1e-8);
    for (int k = 2; k <= 3 && a < 2; ++k) {
      EXPECT_NEAR(first[1 + 3 * k + a], 0.0, 1e-7) << "derivative " << k;
      EXPECT_NEAR(last[1 + 3 * k + a], 0.0, 1e-7) << "derivative " << k;
    }
  }
  for (std::size_t c = 16; c < 20; ++c) {
    EXPECT_NEAR(first[c], 0.0, 1e-7);
    EXPECT_NEAR(last[c], 0.0, 1e-7);
  }
  EXPECT_NEAR(first[20], 0.5 * (9.81 + first[9]), 1e-9);  // thrust M (g + z'') when level
  // the bounds of the scenario hold on every row: attitude within 30 deg, box
  for (const auto& r : csv.rows) {
    EXPECT_LE(std::abs(r[16]), 30.0 * M_PI / 180.0 + 1e-9);
    EXPECT_LE(std::abs(r[17]), 30.0 * M_PI / 180.0 + 1e-9);
    EXPECT_GE(r[3], 0.0);
  }
  const YAML::Node summary = YAML::LoadFile((dir_->path() / "plan.json").string());
  EXPECT_EQ(summary["status"].as<std::string>(), "verified");
  EXPECT_EQ(summary["csv"]["rows"].as<int>(), 401);
  EXPECT_EQ(summary["trajectory"]["intervals"].as<int>(), 4);
  EXPECT_EQ(summary["trajectory"]["order"].as<int>(), 8);
  EXPECT_EQ(summary["trajectory"]["control_points"]["x"].size(), 4u * 3u + 5u);
}

TEST_F(Commands, PlanOutputIsByteIdenticalOnARerun) {
  ASSERT_EQ(first_.exit_code, 0);
  const CommandResult again = run({kPlan, kNominal, "-o", "again.csv", "--quiet"});
  EXPECT_EQ(again.exit_code, 0);
  EXPECT_TRUE(again.out.empty()) << again.out;  // --quiet
  EXPECT_EQ(read_file(dir_->path() / "again.csv"), read_file(dir_->path() / "plan.csv"));
}

TEST_F(Commands, TrackReloadsThePlanExactlyAndTracksTheNominalPlant) {
  ASSERT_EQ(first_.exit_code, 0);
  const CommandResult from_file = run({kTrack, kNominal, "--plan", "plan.json", "-o", "out1"});
  ASSERT_EQ(from_file.exit_code, 0) << from_file.out << from_file.err;
  EXPECT_EQ(
      list_dir(dir_->path() / "out1"),
      (std::vector<std::string>{"summary.json", "track_fb.csv", "track_fb_dob.csv", "track_ff.csv",
                                "track_ff_dob.csv", "track_rfb.csv", "track_rff.csv"}));
  const Csv plan = read_csv(dir_->path() / "plan.csv");
  for (const char* name : {"fb", "ff", "rfb", "rff", "fb_dob", "ff_dob"}) {
    SCOPED_TRACE(name);
    const Csv track = read_csv(dir_->path() / "out1" / ("track_" + std::string(name) + ".csv"));
    const bool dob = std::string(name).find("dob") != std::string::npos;
    EXPECT_EQ(track.header,
              std::string("t,x_ref,y_ref,z_ref,x,y,z,vx,vy,vz,theta,phi,theta_dot,phi_dot,u1,u2,"
                          "u3,ex,ey,ez") +
                  (dob ? ",dx_hat,dy_hat,dz_hat,dtheta_hat,dphi_hat" : ""));
    ASSERT_EQ(track.rows.size(), plan.rows.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < track.rows.size(); ++i) {
      const auto& r = track.rows[i];
      EXPECT_NEAR(r[0], plan.rows[i][0], 1e-12);
      for (int a = 0; a < 3; ++a) {
        // the reference is the planned spline itself
        EXPECT_NEAR(r[1 + a], plan.rows[i][1 + a], 1e-12);
        // nominal plant, zero initial error: the exact linearization tracks to the integrator's
        // tolerance; e is x - x_ref
        EXPECT_NEAR(r[17 + a], r[4 + a] - r[1 + a], 1e-12);
        worst = std::max(worst, std::abs(r[17 + a]));
      }
    }
    EXPECT_LT(worst, 1e-5);
  }
  const YAML::Node summary = YAML::LoadFile((dir_->path() / "out1" / "summary.json").string());
  EXPECT_EQ(summary["status"].as<std::string>(), "ok");
  ASSERT_EQ(summary["controllers"].size(), 6u);
  for (const auto& c : summary["controllers"]) {
    EXPECT_EQ(c["status"].as<std::string>(), "ok");
    EXPECT_LT(c["metrics"]["max_error_3d"].as<double>(), 1e-5);
    EXPECT_GT(c["integrator"]["steps"].as<long>(), 0);
  }
  // the stdout table has one row per controller
  for (const char* name : {"fb ", "ff ", "rfb ", "rff ", "fb_dob ", "ff_dob "}) {
    EXPECT_NE(from_file.out.find(std::string("\n") + name), std::string::npos) << from_file.out;
  }

  // Planning in-process gives byte-identical tracking outputs: the reload was exact.
  const CommandResult in_process = run({kTrack, kNominal, "-o", "out2", "--quiet"});
  ASSERT_EQ(in_process.exit_code, 0) << in_process.err;
  for (const char* f : {"track_fb.csv", "track_ff.csv", "track_rfb.csv", "track_rff.csv",
                        "track_fb_dob.csv", "track_ff_dob.csv"}) {
    EXPECT_EQ(read_file(dir_->path() / "out2" / f), read_file(dir_->path() / "out1" / f)) << f;
  }
  // and the track summary reloads as a plan too
  const CommandResult from_summary =
      run({kTrack, kNominal, "--plan", "out2/summary.json", "-o", "out3", "--controller", "rff"});
  ASSERT_EQ(from_summary.exit_code, 0) << from_summary.err;
  EXPECT_EQ(list_dir(dir_->path() / "out3"),
            (std::vector<std::string>{"summary.json", "track_rff.csv"}));
  EXPECT_EQ(read_file(dir_->path() / "out3" / "track_rff.csv"),
            read_file(dir_->path() / "out1" / "track_rff.csv"));
}

TEST_F(Commands, ObserverControllersWriteTheirEstimatesAndEveryRunItsClearance) {
  // The nominal plan, flown by fb_dob and fb under a constant side force, with a sphere placed on
  // the planned path after planning (so the flight must collide with it).
  ASSERT_EQ(first_.exit_code, 0);
  const std::string obstacle =
      "  obstacles:\n    - {name: ball, center: [1.5, 1.0, 1.5], semi_axes: [0.3, 0.3, 0.3], "
      "exponents: [2, 2, 2]}\n  solver:";
  std::string text = read_file(kNominal);
  auto replace = [&](const std::string& from, const std::string& to) {
    const auto pos = text.find(from);
    ASSERT_NE(pos, std::string::npos) << from;
    text.replace(pos, from.size(), to);
  };
  replace("  solver:", obstacle);
  replace("disturbances: {x: \"0\"", "disturbances: {x: \"0.25\"");
  replace("  controllers: [fb, ff, rfb, rff, fb_dob, ff_dob]", "  controllers: [fb, fb_dob]");
  write_file(dir_->path() / "ball.yaml", text);
  const CommandResult r = run({kTrack, "ball.yaml", "--plan", "plan.json", "-o", "ball"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;  // a collision alone is reported, not a failure
  EXPECT_NE(r.err.find("warning: fb_dob: the flown path entered ball"), std::string::npos) << r.err;
  const Csv dob = read_csv(dir_->path() / "ball" / "track_fb_dob.csv");
  EXPECT_EQ(dob.header,
            "t,x_ref,y_ref,z_ref,x,y,z,vx,vy,vz,theta,phi,theta_dot,phi_dot,u1,u2,u3,ex,ey,ez,"
            "dx_hat,dy_hat,dz_hat,dtheta_hat,dphi_hat");
  EXPECT_EQ(read_csv(dir_->path() / "ball" / "track_fb.csv").header.find("dx_hat"),
            std::string::npos);
  // the estimate of the 0.25 N side force, in newtons, once converged
  EXPECT_NEAR(dob.rows.back()[dob.column("dx_hat")], 0.25, 1e-6);
  EXPECT_NEAR(dob.rows.back()[dob.column("dy_hat")], 0.0, 1e-6);
  const YAML::Node summary = YAML::LoadFile((dir_->path() / "ball" / "summary.json").string());
  for (const auto& c : summary["controllers"]) {
    SCOPED_TRACE(c["name"].as<std::string>());
    EXPECT_EQ(c["status"].as<std::string>(), "collided");
    EXPECT_TRUE(c["ok"].as<bool>());
    const YAML::Node cl = c["clearance"];
    EXPECT_TRUE(cl["collided"].as<bool>());
    EXPECT_EQ(cl["obstacle"].as<std::string>(), "ball");
    // the sphere's depth: 0.3 m minus the flown path's closest distance to its centre
    const Csv csv =
        read_csv(dir_->path() / "ball" / ("track_" + c["name"].as<std::string>() + ".csv"));
    double closest = 1e9;
    for (const auto& row : csv.rows) {
      closest = std::min(closest, std::hypot(row[4] - 1.5, row[5] - 1.0, row[6] - 1.5));
    }
    // half a sample spacing at most (about 1 cm at 100 Hz), and never more than at a sample
    EXPECT_NEAR(cl["min_distance"].as<double>(), closest - 0.3, 6e-3);
    EXPECT_LE(cl["min_distance"].as<double>(), closest - 0.3 + 1e-12);
    EXPECT_EQ(cl["obstacles"].size(), 1u);
    EXPECT_EQ(cl["box_violation"]["max"].as<double>(), 0.0);
  }
  // fail_on_collision turns the collision into exit code 1, with the outputs written
  replace("  controllers: [fb, fb_dob]", "  controllers: [fb, fb_dob]\n  fail_on_collision: true");
  write_file(dir_->path() / "ball-fail.yaml", text);
  const CommandResult f = run({kTrack, "ball-fail.yaml", "--plan", "plan.json", "-o", "ball2"});
  EXPECT_EQ(f.exit_code, 1) << f.out << f.err;
  EXPECT_NE(f.err.find("track.fail_on_collision is set"), std::string::npos) << f.err;
  EXPECT_TRUE(fs::exists(dir_->path() / "ball2" / "summary.json"));
}

TEST_F(Commands, TrackFromThePlanCsvIsCloseButWarns) {
  ASSERT_EQ(first_.exit_code, 0);
  const CommandResult r =
      run({kTrack, kNominal, "--plan", "plan.csv", "-o", "outcsv", "--controller", "fb"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning:"), std::string::npos);
  const Csv a = read_csv(dir_->path() / "outcsv" / "track_fb.csv");
  const Csv plan = read_csv(dir_->path() / "plan.csv");
  ASSERT_EQ(a.rows.size(), plan.rows.size());
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(a.rows[i][1 + k], plan.rows[i][1 + k], 1e-9);
  }
}

TEST_F(Commands, NloptBackendIsSelectedByTheFlag) {
  const CommandResult r = run({kPlan, kNominal, "-o", "nlopt.csv", "--summary", "nlopt.json",
                               "--solver", "nlopt", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const YAML::Node s = YAML::LoadFile((dir_->path() / "nlopt.json").string());
  EXPECT_EQ(s["solver"]["requested"].as<std::string>(), "nlopt");
  EXPECT_NE(s["solver"]["name"].as<std::string>().find("nlopt"), std::string::npos);
  const YAML::Node ipopt = YAML::LoadFile((dir_->path() / "plan.json").string());
  // a convex problem: both backends find its unique optimum
  EXPECT_NEAR(s["objective"].as<double>(), ipopt["objective"].as<double>(),
              1e-6 * std::abs(ipopt["objective"].as<double>()));
}

TEST(CommandFailures, InfeasibleScenarioExitsOneWithTheSolverStatusAndNoPlan) {
  TempDir dir("infeasible");
  TempDir capture("capture");
  // thrust capped below the weight (0.5 kg x 9.81 = 4.9 N): no trajectory can hover
  const std::string path =
      variant(dir, "weak.yaml", "    attitude_deg: {min: [-30, -30], max: [30, 30]}\n",
              "    attitude_deg: {min: [-30, -30], max: [30, 30]}\n    thrust: {max: 2.0}\n");
  const CommandResult r =
      run_command({kPlan, path, "-o", "plan.csv", "--save-failed"}, dir.path(), capture.path());
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("planning failed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("solver failed"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "plan.csv"));
  EXPECT_TRUE(fs::exists(dir / "plan.failed.csv"));  // clearly marked, separate
  EXPECT_NE(r.err.find("NOT a valid plan"), std::string::npos);
  // flatquad-track cannot track it either
  const CommandResult t = run_command({kTrack, path, "-o", "out"}, dir.path(), capture.path());
  EXPECT_EQ(t.exit_code, 1);
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(CommandFailures, IterationLimitExitsOneInWords) {
  TempDir dir("iterations");
  TempDir capture("capture");
  const std::string path = variant(dir, "short.yaml", "max_iterations: 200", "max_iterations: 1");
  const CommandResult r = run_command({kPlan, path, "-o", "plan.csv"}, dir.path(), capture.path());
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("iteration"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "plan.csv"));
}

TEST(CommandFailures, ControllerGuardStopsTheRunWithTimeStateAndCause) {
  TempDir dir("guard");
  TempDir capture("capture");
  // 3 m/s upwards at the start: v3 = z''_d - K32 e3' - K31 e3 = -30 m/s^2 < -g, so the thrust
  // would have to point down (g + v3 <= 0)
  const std::string path = variant(dir, "kick.yaml", "    arm_length_error: 0.0\n",
                                   "    arm_length_error: 0.0\n"
                                   "    initial_offset: {velocity: [0, 0, 3]}\n");
  const CommandResult r =
      run_command({kTrack, path, "-o", "out", "--controller", "fb"}, dir.path(), capture.path());
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("fb: tracking failed at t = 0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("g + v3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("state ["), std::string::npos) << r.err;
  const YAML::Node s = YAML::LoadFile((dir / "out" / "summary.json").string());
  EXPECT_EQ(s["status"].as<std::string>(), "failed");
  EXPECT_EQ(s["controllers"][0]["status"].as<std::string>(), "controller domain guard");
}

TEST(CommandFailures, InterruptedRunLeavesTheOldOutputsAndNoTemporaries) {
  TempDir dir("interrupt");
  TempDir capture("capture");
  // a long flight (a 200 s plan, sampled at 20 kHz: minutes of work on any machine) so that the
  // signal surely arrives while the simulation runs
  const std::string path = variant(dir, "long.yaml", "horizon: 4.0", "horizon: 200.0");
  {
    std::string text = read_file(path);
    const std::string from = "control_rate: continuous";
    const auto pos = text.find(from);
    ASSERT_NE(pos, std::string::npos);
    text.replace(pos, from.size(), "control_rate: 20000");
    write_file(path, text);
  }
  fs::create_directory(dir / "out");
  write_file(dir / "out" / "summary.json", "OLD\n");
  write_file(dir / "out" / "track_fb.csv", "OLD\n");
  const pid_t pid =
      flatquad::testing::start_command({kTrack, path, "-o", "out"}, dir.path(), capture.path());
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  ::kill(pid, SIGINT);
  const CommandResult r = flatquad::testing::wait_command(pid, capture.path());
  EXPECT_EQ(r.signal, SIGINT) << r.exit_code << r.err;
  EXPECT_EQ(read_file(dir / "out" / "summary.json"), "OLD\n");
  EXPECT_EQ(read_file(dir / "out" / "track_fb.csv"), "OLD\n");
  EXPECT_EQ(list_dir(dir / "out"), (std::vector<std::string>{"summary.json", "track_fb.csv"}));
}

TEST(CommandLine, HelpExitsZero) {
  TempDir capture("capture");
  for (const std::string& exe : {kPlan, kTrack}) {
    const CommandResult r = run_command({exe, "--help"}, capture.path(), capture.path());
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << r.out;
  }
}

}  // namespace

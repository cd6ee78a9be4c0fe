// `bcm smooth` on a short simulated exhibition log: the outputs and the
// summary, then bad input (docs/slammot.md).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bcm/core/line_reader.h"
#include "bcm/estimation/pose2.h"
#include "bcm/evaluation/slam/trajectory_io.h"

#include "testing/run_tool.h"
#include "testing/test_data.h"

namespace bcm {
namespace {

const std::string kTool = BCM_TOOL_PATH;

TEST(SmoothCli, WritesTrajectoryTracksMapAndSummary) {
  const std::string dir = testing::TempDir() + "/smooth_cli";
  const auto sim = testing::RunTool(
      kTool, "simulate --builtin exhibition --seed 2 --duration 30 --out '" + dir + "/sim'");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const auto run = testing::RunTool(
      kTool, "smooth --log '" + dir + "/sim/log.jsonl' --out '" + dir + "/out' --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["scans"], 301);
  EXPECT_EQ(j["mode"], "online");
  EXPECT_EQ(j["map_frame"], "first ground-truth pose");
  EXPECT_LT(j["robot_ate_m"].get<double>(), 0.1);
  for (const char* f :
       {"trajectory.tum", "tracks.csv", "map.pgm", "map.yaml", "map.png", "summary.json"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir + "/out/" + f)) << f;
  }
  std::ifstream tracks(dir + "/out/tracks.csv");
  std::string header;
  std::getline(tracks, header);
  EXPECT_EQ(header.rfind("t,id,x,y,", 0), 0u) << header;
}

// An odometry pose of 1e19 m just before a scan crashed the voxel map (its
// cell index overflowed): now the reader refuses it, naming the line.
TEST(SmoothCli, OdometryBeyondTheCoordinateLimitIsRefusedNamingTheLine) {
  const std::string dir = testing::TempDir() + "/smooth_cli_far";
  const auto sim = testing::RunTool(
      kTool, "simulate --builtin exhibition --seed 2 --duration 2 --out '" + dir + "/sim'");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  std::ifstream in(dir + "/sim/log.jsonl");
  std::ostringstream out;
  std::string line;
  std::size_t number = 0, changed = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto at = line.find("\"x_m\":");
    if (changed == 0 && number > 5 && line.find("\"type\":\"odom\"") != std::string::npos &&
        at != std::string::npos) {
      line = line.substr(0, at) + "\"x_m\":1e19" + line.substr(line.find(',', at));
      changed = number;
    }
    out << line << "\n";
  }
  ASSERT_GT(changed, 0u);
  const std::string far = dir + "/far.jsonl";
  std::ofstream(far) << out.str();
  const auto run = testing::RunTool(kTool, "smooth --log '" + far + "' --out '" + dir + "/out'");
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("far.jsonl:" + std::to_string(changed)), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("coordinate limit"), std::string::npos) << run.err;
}

TEST(SmoothCli, MapCovarianceFlagReachesTheMapper) {
  // The point-to-line covariance of the map matches (docs/slam.md, "The
  // matcher's covariance") gives a different, still accurate, trajectory
  // of the tracking frame (the voxel map's robot).
  const std::string dir = testing::TempDir() + "/smooth_cli_cov";
  const auto sim = testing::RunTool(
      kTool, "simulate --builtin exhibition --seed 2 --duration 20 --out '" + dir + "/sim'");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  std::string trajectory[2];
  const char* choice[2] = {"cost-hessian", "point-to-line"};
  for (int k = 0; k < 2; ++k) {
    const std::string out = dir + "/out-" + choice[k];
    const auto run = testing::RunTool(kTool,
                                      "smooth --log '" + dir + "/sim/log.jsonl' --out '" + out +
                                          "' --no-people --json --static-map voxel "
                                          "--map-covariance " +
                                          choice[k]);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_LT(nlohmann::json::parse(run.out)["robot_ate_m"].get<double>(), 0.1) << choice[k];
    std::ifstream in(out + "/trajectory.tum");
    std::ostringstream text;
    text << in.rdbuf();
    trajectory[k] = text.str();
  }
  ASSERT_FALSE(trajectory[0].empty());
  EXPECT_NE(trajectory[0], trajectory[1]);
}

// Relative to the first pose (the two tools anchor the map frame apart:
// bcm slam at its first scan, bcm smooth at the first ground-truth pose).
std::vector<estimation::Pose2> FromFirst(const std::string& path) {
  const evaluation::TumTrajectory t = evaluation::ReadTumTrajectory(path);
  std::vector<estimation::Pose2> out;
  for (const estimation::Pose2& T : t.T_world_base) {
    out.push_back(t.T_world_base.front().between(T));
  }
  return out;
}

double LargestGap(const std::vector<estimation::Pose2>& a,
                  const std::vector<estimation::Pose2>& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    const estimation::Pose2 d = a[i].between(b[i]);
    worst = std::max({worst, d.translation().norm(), std::abs(d.theta())});
  }
  return worst;
}

TEST(SmoothCli, WithoutPeopleTheTrajectoryIsBcmSlams) {
  const std::string dir = testing::TempDir() + "/smooth_cli_slam";
  const std::string log = dir + "/sim/log.jsonl";
  const auto sim = testing::RunTool(
      kTool, "simulate --builtin exhibition --seed 2 --duration 30 --out '" + dir + "/sim'");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  auto run = testing::RunTool(kTool, "slam --log '" + log + "' --out '" + dir + "/slam'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto slam = FromFirst(dir + "/slam/trajectory.tum");
  for (const char* map : {"pose-graph", "voxel"}) {
    run = testing::RunTool(kTool,
                           "smooth --log '" + log + "' --out '" + dir + "/" + map +
                               "' --no-people --mode batch --static-map " + map + " --json");
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_EQ(nlohmann::json::parse(run.out)["static_map"], map);
  }
  const auto graph = FromFirst(dir + "/pose-graph/trajectory.tum");
  ASSERT_EQ(graph.size(), slam.size());
  EXPECT_LT(LargestGap(graph, slam), 1e-3);
  // The voxel map's robot is another estimate.
  EXPECT_GT(LargestGap(FromFirst(dir + "/voxel/trajectory.tum"), slam), 1e-3);
}

TEST(SmoothCli, SaveMapWritesAMapBcmSlamLocalisesIn) {
  const std::string dir = testing::TempDir() + "/smooth_cli_map";
  const std::string log = dir + "/sim/log.jsonl";
  const auto sim = testing::RunTool(
      kTool, "simulate --builtin exhibition --seed 2 --duration 20 --out '" + dir + "/sim'");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const std::string map = dir + "/exhibition.bcmmap";
  auto run = testing::RunTool(
      kTool, "smooth --log '" + log + "' --out '" + dir + "/out' --save-map '" + map + "' --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_GT(j["keyframes"].get<int>(), 5);
  EXPECT_EQ(j["outputs"].back(), map);
  ASSERT_TRUE(std::filesystem::is_regular_file(map));
  run = testing::RunTool(
      kTool, "slam --log '" + log + "' --out '" + dir + "/loc' --load-map '" + map + "' --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json loc = nlohmann::json::parse(run.out);
  EXPECT_EQ(loc["mode"], "localization");
  EXPECT_GE(loc["tracked"].get<int>(), 195) << run.out;  // of 201 scans

  run = testing::RunTool(kTool,
                         "smooth --log '" + log + "' --out '" + dir +
                             "/voxel' --static-map voxel --save-map '" + dir + "/v.bcmmap'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--save-map needs --static-map pose-graph"), std::string::npos) << run.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/v.bcmmap"));
  run = testing::RunTool(kTool,
                         "smooth --log '" + log + "' --out '" + dir + "/bad' --static-map octree");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--static-map 'octree': must be pose-graph or voxel"), std::string::npos)
      << run.err;
}

TEST(SmoothCli, BadInputExitsWithUsageErrors) {
  const std::string dir = testing::TempDir() + "/smooth_cli_bad";
  auto run =
      testing::RunTool(kTool, "smooth --log '" + dir + "/missing.jsonl' --out '" + dir + "'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("missing.jsonl"), std::string::npos) << run.err;
  const std::string log = testing::WriteTempFile("smooth_bad.jsonl", "not json\n");
  run = testing::RunTool(kTool, "smooth --log '" + log + "' --out '" + dir + "'");
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("smooth_bad.jsonl"), std::string::npos) << run.err;
  run = testing::RunTool(kTool, "smooth --log '" + log + "' --out '" + dir + "' --mode sideways");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--mode 'sideways'"), std::string::npos) << run.err;
  run = testing::RunTool(kTool, "smooth --log '" + log + "' --out '" + dir + "' --tracker magic");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--tracker 'magic'"), std::string::npos) << run.err;
  run = testing::RunTool(kTool, "smooth --log '" + log + "' --out '" + dir + "' --solver magic");
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("--solver 'magic': must be builtin or ceres"), std::string::npos)
      << run.err;
  run = testing::RunTool(
      kTool, "smooth --log '" + log + "' --out '" + dir + "' --confirmed-max-coast 0.1");
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("confirmed_max_coast_s 0.1 must be finite and >= tentative_max_coast_s"),
            std::string::npos)
      << run.err;
  run =
      testing::RunTool(kTool, "smooth --log '" + log + "' --out '" + dir + "' --assignment greedy");
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("--assignment 'greedy': must be gate-cost or most-pairs"),
            std::string::npos)
      << run.err;
  run = testing::RunTool(kTool,
                         "smooth --log '" + log + "' --out '" + dir + "' --map-covariance icp");
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("--map-covariance 'icp': must be cost-hessian or point-to-line"),
            std::string::npos)
      << run.err;
}

// --profile: one CSV row per scan step with its wall and CPU time and the
// resident memory, and per-bin figures in summary.json.
TEST(SmoothCli, ProfileWritesOneRowPerScanAndBinsInTheSummary) {
  const std::string dir = testing::TempDir() + "/smooth_cli_profile";
  const auto sim = testing::RunTool(
      kTool, "simulate --builtin exhibition --seed 3 --duration 12 --out '" + dir + "/sim'");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const auto run =
      testing::RunTool(kTool,
                       "smooth --log '" + dir + "/sim/log.jsonl' --out '" + dir +
                           "/out' --json --profile '" + dir + "/out/profile.csv' --profile-bin 5");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  const int scans = j["scans"].get<int>();
  ASSERT_EQ(scans, 121);
  std::ifstream csv(dir + "/out/profile.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "t,step_ms,step_cpu_ms,rss_mb,outputs_mb,static_voxels,voxels,track_rows");
  int rows = 0;
  double last_t = -1.0;
  while (std::getline(csv, line)) {
    std::stringstream fields(line);
    std::vector<double> v;
    std::string f;
    while (std::getline(fields, f, ',')) v.push_back(std::stod(f));
    ASSERT_EQ(v.size(), 8u) << line;
    EXPECT_GT(v[0], last_t) << line;  // scan times increase
    last_t = v[0];
    EXPECT_GE(v[1], 0.0) << line;
    EXPECT_GE(v[2], 0.0) << line;
    EXPECT_GT(v[3], 1.0) << line;   // a process holds more than 1 MB
    EXPECT_LT(v[4], v[3]) << line;  // the outputs are part of it
    ++rows;
  }
  EXPECT_EQ(rows, scans);
  const nlohmann::json& p = j["profile"];
  EXPECT_EQ(p["steps"].get<int>(), scans);
  EXPECT_LE(p["step_ms_median"].get<double>(), p["step_ms_max"].get<double>());
  // 12 s of scans in 5 s bins: 0-5, 5-10, 10-12.
  ASSERT_EQ(p["bins"].size(), 3u);
  int binned = 0;
  for (const auto& b : p["bins"]) {
    binned += b["steps"].get<int>();
    EXPECT_LE(b["rss_mb_min"].get<double>(), b["rss_mb_max"].get<double>());
  }
  EXPECT_EQ(binned, scans);
  EXPECT_EQ(p["bins"][0]["steps"].get<int>(), 50);
  EXPECT_GT(j["cpu_s"].get<double>(), 0.0);
}

TEST(SmoothCli, BadProfileArgumentsExitWithUsageErrors) {
  const std::string dir = testing::TempDir() + "/smooth_cli_profile_bad";
  const std::string log = testing::WriteTempFile("smooth_profile_bad.jsonl", "not json\n");
  auto run = testing::RunTool(kTool,
                              "smooth --log '" + log + "' --out '" + dir + "' --profile '" + dir +
                                  "/no/such/folder/p.csv'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("no/such/folder"), std::string::npos) << run.err;
  run = testing::RunTool(kTool, "smooth --log '" + log + "' --out '" + dir + "' --profile-bin 0");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--profile-bin 0"), std::string::npos) << run.err;
}

// The first `scans` FLASER lines of a shared CARMEN log (plain or gzip'd)
// with the ODOM and other lines before them, in a temporary file named
// .txt (the format is told by the content).
std::string CarmenHead(const std::string& relative, int scans, const std::string& name) {
  LineReader in(testing::SharedData(relative));
  std::string line, content;
  int kept = 0;
  while (kept < scans && in.Next(&line)) {
    content += line + "\n";
    if (line.rfind("FLASER ", 0) == 0) ++kept;
  }
  return testing::WriteTempFile(name, content);
}

// The first `lines` lines of a shared text file, in a temporary file.
std::string Head(const std::string& relative, int lines, const std::string& name) {
  std::ifstream in(testing::SharedData(relative));
  std::string line, content;
  for (int i = 0; i < lines && std::getline(in, line); ++i) content += line + "\n";
  return testing::WriteTempFile(name, content);
}

std::size_t DataLines(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) n += !line.empty() && line[0] != '#';
  return n;
}

// The largest distance between two poses of a TUM trajectory (m).
double Extent(const std::string& path) {
  const std::vector<estimation::Pose2> p = evaluation::ReadTumTrajectory(path).T_world_base;
  double extent = 0.0;
  for (const auto& a : p)
    extent = std::max(extent, (a.translation() - p.front().translation()).norm());
  return extent;
}

// `bcm smooth --json` on `log` into `out`: its summary.
void SmoothJson(const std::string& log, const std::string& out, nlohmann::json* j) {
  const auto run = testing::RunTool(kTool, "smooth --log '" + log + "' --out '" + out + "' --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  *j = nlohmann::json::parse(run.out);
}

TEST(SmoothCli, ACarmenLogGivesTrajectoryTracksAndMap) {
  // The first 300 scans of the Radish ACES log (gzip'd, renamed .txt).
  const std::string log = CarmenHead("slam/radish/aces-corrected.log.gz", 300, "aces_head.txt");
  const std::string out = testing::TempDir() + "/smooth_carmen";
  nlohmann::json j;
  ASSERT_NO_FATAL_FAILURE(SmoothJson(log, out, &j));
  EXPECT_EQ(j["format"], "carmen");
  EXPECT_EQ(j["sensors"], "laser, odometry; no camera");
  EXPECT_EQ(j["map_frame"], "origin");  // the reference pose is not ground truth here
  EXPECT_FALSE(j.contains("robot_ate_m"));
  EXPECT_EQ(j["scans"], 300);
  EXPECT_GT(j["keyframes"].get<int>(), 5);
  EXPECT_EQ(DataLines(out + "/trajectory.tum"), 300u);
  EXPECT_GT(Extent(out + "/trajectory.tum"), 5.0);  // the robot drove along the corridors
  std::ifstream tracks(out + "/tracks.csv");
  std::string header;
  std::getline(tracks, header);
  EXPECT_EQ(header.rfind("t,id,x,y,", 0), 0u) << header;
  EXPECT_GT(j["scans_matched"].get<int>(), 150);
  // Scored against the log's reference poses (read by the evaluation
  // only): raw odometry scores 0.67 m on these scans, bcm smooth 0.14 m
  // (2026-12-25, docs/results/2026-12-25-pipeline.md).
  const auto eval = testing::RunTool(
      kTool,
      "eval slam --trajectory '" + out + "/trajectory.tum' --reference '" + log + "' --json");
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  EXPECT_LT(nlohmann::json::parse(eval.out)["trans_mean_m"].get<double>(), 0.3) << eval.out;
  for (const char* f : {"map.pgm", "map.yaml", "map.png", "summary.json"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(out + "/" + f)) << f;
  }
}

TEST(SmoothCli, TheLegTrackerDemoStaysStillAndTracksThePeopleWalkingPast) {
  // The first 600 scans (60 s) of the still sensor of the leg_tracker demo.
  const std::string log =
      Head("people/leg_tracker/demo_stationary_simple_environment_scans.txt", 601, "demo_head.log");
  const std::string out = testing::TempDir() + "/smooth_legs";
  nlohmann::json j;
  ASSERT_NO_FATAL_FAILURE(SmoothJson(log, out, &j));
  EXPECT_EQ(j["format"], "leg-tracker-scans");
  EXPECT_EQ(j["sensors"], "laser; no odometry (sensor held still), no camera");
  EXPECT_EQ(j["scans"], 600);
  EXPECT_EQ(DataLines(out + "/trajectory.tum"), 600u);
  EXPECT_LT(Extent(out + "/trajectory.tum"), 0.1);
  EXPECT_GE(j["tracks"].get<int>(), 1);
  EXPECT_GT(DataLines(out + "/tracks.csv"), 50u);  // header + rows
  EXPECT_TRUE(std::filesystem::is_regular_file(out + "/map.png"));
}

TEST(SmoothCli, AFileOfAnotherKindIsRefusedNamingWhatItSaw) {
  const std::string out = testing::TempDir() + "/smooth_other";
  const std::string csv = testing::WriteTempFile("people.log", "t,x,y\n0.0,1.0,2.0\n");
  for (const char* command : {"smooth", "slam"}) {
    auto run =
        testing::RunTool(kTool, std::string(command) + " --log '" + csv + "' --out '" + out + "'");
    EXPECT_EQ(run.exit_code, 2) << command;
    EXPECT_NE(run.err.find("people.log:1"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("begins 't,x,y'"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("CARMEN"), std::string::npos) << run.err;
    EXPECT_EQ(run.err.find("not valid JSON"), std::string::npos) << run.err;
  }
  const std::string png = testing::SharedData("people/eth_ucy/ETH/seq_eth/map.png");
  auto run = testing::RunTool(kTool, "smooth --log '" + png + "' --out '" + out + "'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("begins '?PNG"), std::string::npos) << run.err;
  const std::string empty = testing::WriteTempFile("empty.jsonl", "");
  run = testing::RunTool(kTool, "smooth --log '" + empty + "' --out '" + out + "'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("the log is empty"), std::string::npos) << run.err;
}

}  // namespace
}  // namespace bcm

// `bcm slam` and `bcm eval slam` end to end on the first 120 scans of the
// Intel log: the outputs (a pose for every scan, stamped with its own time to
// the microsecond; the ROS map files; the PNG), the JSON summaries, and exit
// code 2 with a clear message for bad input.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "testing/run_tool.h"
#include "testing/test_data.h"

namespace bcm {
namespace {

using testing::ToolRun;

ToolRun RunTool(const std::string& args) { return testing::RunTool(BCM_TOOL_PATH, args); }

// The first `scans` FLASER lines of the Intel log, in a temporary file.
std::string IntelHead(int scans) {
  std::ifstream in(testing::SharedData("slam/intel/intel_910_flaser_abs_time.log"));
  std::string line, content;
  int kept = 0;
  while (kept < scans && std::getline(in, line)) {
    if (line.rfind("FLASER ", 0) != 0) continue;
    content += line + "\n";
    ++kept;
  }
  return testing::WriteTempFile("intel_head.log", content);
}

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

TEST(SlamCli, WritesEveryScanPoseAndTheMapsAndScoresAgainstTheReference) {
  const std::string log = IntelHead(120);
  const std::string out = testing::TempDir() + "/slam_out";
  const ToolRun r = RunTool("slam --log '" + log + "' --out '" + out + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("scans"), 120);
  EXPECT_EQ(j.at("format"), "carmen");
  // Every scan a keyframe, a revisit of another one, or tracked between them.
  const int keyframes = j.at("keyframes").get<int>();
  EXPECT_EQ(keyframes + j.at("revisits").get<int>() + j.at("tracked").get<int>(), 120);
  EXPECT_EQ(j.at("matches_accepted").get<int>() + j.at("matches_rejected").get<int>(),
            keyframes - 1);
  EXPECT_EQ(j.at("odometry"), "log");
  EXPECT_GE(j.at("update_ms_p99").get<double>(), j.at("update_ms_median").get<double>());
  EXPECT_GT(j.at("real_time_factor").get<double>(), 0.0);
  EXPECT_LE(j.at("matches_recovered").get<int>(), j.at("matches_accepted").get<int>());
  // Local anchors: every 2nd scan from scan 10 on tries two (docs/slam.md).
  EXPECT_GT(j.at("anchors_accepted").get<int>(), 0);
  EXPECT_LE(j.at("anchors_accepted").get<int>() + j.at("anchors_rejected").get<int>(), 2 * 60);
  EXPECT_GT(j.at("wall_s").get<double>(), 0.0);
  EXPECT_GT(j.at("map").at("occupied_cells").get<int>(), 100);

  // trajectory.tum: a header comment, then 120 poses stamped with the scans'
  // own times (the 9th token of each FLASER... line after the 180 ranges).
  const std::vector<std::string> traj = Lines(out + "/trajectory.tum");
  ASSERT_EQ(traj.size(), 121u);
  const std::vector<std::string> flaser = Lines(log);
  for (int i : {0, 57, 119}) {
    std::istringstream f(flaser[i]);
    std::string tok;
    for (int k = 0; k < 2 + 180 + 6; ++k) f >> tok;
    double t_scan = 0;
    f >> t_scan;
    std::istringstream p(traj[i + 1]);
    double t_pose = 0;
    p >> t_pose;
    EXPECT_NEAR(t_pose, t_scan, 1e-6) << traj[i + 1];
  }
  const std::vector<std::string> yaml = Lines(out + "/map.yaml");
  ASSERT_GE(yaml.size(), 6u);
  EXPECT_EQ(yaml[0], "image: map.pgm");
  EXPECT_EQ(Lines(out + "/map.pgm").at(0), "P5");
  std::ifstream png(out + "/map.png", std::ios::binary);
  char magic[4] = {};
  png.read(magic, 4);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");

  const ToolRun e = RunTool("eval slam --trajectory '" + out + "/trajectory.tum' --reference '" +
                            log + "' --json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const nlohmann::json s = nlohmann::json::parse(e.out);
  EXPECT_GT(s.at("n").get<int>(), 100);
  EXPECT_LT(s.at("trans_mean_m").get<double>(), 0.1);
  EXPECT_LT(s.at("rot_mean_deg").get<double>(), 2.0);
  for (const char* key : {"trans_std_m", "rot_std_deg"}) EXPECT_TRUE(s.contains(key)) << key;

  // The Intel relations: only those within the first 120 scans match.
  const ToolRun rel = RunTool("eval slam --trajectory '" + out + "/trajectory.tum' --relations '" +
                              testing::SharedData("slam/intel/intel.relations") + "' --json");
  ASSERT_EQ(rel.exit_code, 0) << rel.err;
  const nlohmann::json rj = nlohmann::json::parse(rel.out);
  EXPECT_GT(rj.at("unmatched").get<int>(), 0);
}

TEST(SlamCli, BadInputExitsTwoWithAClearMessage) {
  const std::string out = testing::TempDir() + "/slam_bad";
  ToolRun r = RunTool("slam --log /nonexistent/intel.log --out '" + out + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent/intel.log"), std::string::npos) << r.err;

  // A beam count that changes mid-log: the reader names the line.
  std::string content;
  {
    std::ifstream in(IntelHead(3));
    std::string line;
    int k = 0;
    while (std::getline(in, line)) {
      if (++k == 2) line.replace(0, 10, "FLASER 179");
      content += line + "\n";
    }
  }
  const std::string bad = testing::WriteTempFile("intel_bad.log", content);
  r = RunTool("slam --log '" + bad + "' --out '" + out + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("intel_bad.log:2"), std::string::npos) << r.err;

  const std::string log = IntelHead(40);
  const std::string good_out = testing::TempDir() + "/slam_small";
  ASSERT_EQ(RunTool("slam --log '" + log + "' --out '" + good_out + "'").exit_code, 0);
  const std::string traj = "--trajectory '" + good_out + "/trajectory.tum'";
  r = RunTool("eval slam " + traj + " --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("exactly one of --relations, --reference and --truth"), std::string::npos)
      << r.err;
  // --truth needs a project log with truth records.
  r = RunTool("eval slam " + traj + " --truth '" + log + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(log), std::string::npos) << r.err;
  r = RunTool("slam --log '" + log + "' --out '" + good_out + "' --odometry wheels");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--odometry 'wheels' must be 'log' or 'none'"), std::string::npos) << r.err;
  r = RunTool("slam --log '" + log + "' --out '" + good_out + "' --keyframe-distance -1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("keyframe_min_distance_m"), std::string::npos) << r.err;
  // A relations file whose times match no pose.
  const std::string rel = testing::WriteTempFile("far.relations", "1.0 2.0 0.1 0 0 0 0 0\n");
  r = RunTool("eval slam " + traj + " --relations '" + rel + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("none of its 1 relations"), std::string::npos) << r.err;
  // A reference log with a different number of scans.
  r = RunTool("eval slam " + traj + " --reference '" + IntelHead(41) + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("has 40 poses but the reference log"), std::string::npos) << r.err;
}

// A simulated exhibition log: the trajectory scored against the simulator's
// truth (ATE), with the log's odometry and without it (laser only).
TEST(SlamCli, ScoresASimulatedLogAgainstItsTruthWithAndWithoutOdometry) {
  const std::string sim = testing::TempDir() + "/slam_sim";
  ASSERT_EQ(RunTool("simulate --builtin exhibition --duration 30 --out '" + sim + "'").exit_code,
            0);
  for (const char* odometry : {"log", "none"}) {
    const std::string out = sim + "/slam_" + odometry;
    const ToolRun r = RunTool("slam --log '" + sim + "/log.jsonl' --out '" + out + "' --odometry " +
                              odometry + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("odometry"), odometry);
    EXPECT_EQ(j.at("scans"), 301);
    // 10 Hz, a keyframe every 0.2 m or 0.2 rad of the robot's path.
    EXPECT_LT(j.at("keyframes").get<int>(), 100) << r.out;
    const ToolRun e = RunTool("eval slam --trajectory '" + out + "/trajectory.tum' --truth '" +
                              sim + "/log.jsonl' --json");
    ASSERT_EQ(e.exit_code, 0) << e.err;
    const nlohmann::json a = nlohmann::json::parse(e.out);
    EXPECT_EQ(a.at("n"), 301);
    EXPECT_EQ(a.at("unmatched"), 0);
    // Measured 0.005-0.012 m on 60-600 s logs (docs/slam.md).
    EXPECT_LT(a.at("ate_rmse_m").get<double>(), 0.03) << odometry;
  }
}

// A map saved by one run, loaded by the next: localisation in it (the map
// not changed), and a map that is truncated, or from another laser,
// refused with exit 2 before anything is written.
TEST(SlamCli, SavesAMapAndLocalisesInItLater) {
  const std::string log = IntelHead(150);
  const std::string dir = testing::TempDir() + "/slam_map";
  const std::string map = dir + "/intel.bcmmap";
  ToolRun r = RunTool("slam --log '" + log + "' --out '" + dir + "' --save-map '" + map + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string loc = dir + "/loc";
  r = RunTool("slam --log '" + log + "' --out '" + loc + "' --load-map '" + map + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("mode"), "localization");
  EXPECT_EQ(j.at("scans"), 150);
  // Tracked scan after scan once placed; scan 0 may be refused (Intel's
  // first room has a twin a few metres away: ambiguous).
  EXPECT_GE(j.at("tracked").get<int>() + j.at("relocalized").get<int>(), 145) << r.out;
  EXPECT_GE(j.at("relocalized").get<int>(), 1);
  const std::vector<std::string> traj = Lines(loc + "/trajectory.tum");
  EXPECT_EQ(traj.size(),
            1u + j.at("tracked").get<std::size_t>() + j.at("relocalized").get<std::size_t>());
  // The localised poses are where the mapping run put the same scans: the
  // map's frame is that run's.
  std::map<std::string, std::pair<double, double>> mapped;
  for (const std::string& line : Lines(dir + "/trajectory.tum")) {
    std::istringstream f(line);
    std::string t;
    double x = 0, y = 0;
    if (line[0] != '#' && (f >> t >> x >> y)) mapped[t] = {x, y};
  }
  std::size_t near = 0, compared = 0;
  for (const std::string& line : traj) {
    std::istringstream f(line);
    std::string t;
    double x = 0, y = 0;
    if (line[0] == '#' || !(f >> t >> x >> y)) continue;
    ASSERT_EQ(mapped.count(t), 1u) << t;
    ++compared;
    near += std::hypot(x - mapped[t].first, y - mapped[t].second) < 0.05 ? 1 : 0;
  }
  EXPECT_GE(near, compared - compared / 20) << near << " of " << compared;

  // Truncated: refused naming the file, nothing written.
  std::string bytes;
  {
    std::ifstream in(map, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::string cut = testing::WriteTempFile("cut.bcmmap", bytes.substr(0, bytes.size() / 2));
  const std::string none = dir + "/none";
  r = RunTool("slam --log '" + log + "' --out '" + none + "' --load-map '" + cut + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cut.bcmmap"), std::string::npos) << r.err;
  EXPECT_FALSE(std::ifstream(none + "/trajectory.tum").good());
  // Another laser (179 beams): refused naming both beam counts.
  std::string other;
  {
    std::ifstream in(IntelHead(5));
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream f(line);
      std::vector<std::string> tok;
      std::string t;
      while (f >> t) tok.push_back(t);
      tok[1] = "179";
      tok.erase(tok.begin() + 2);  // one range fewer
      std::string out;
      for (const std::string& x : tok) out += x + " ";
      other += out + "\n";
    }
  }
  const std::string other_log = testing::WriteTempFile("other_laser.log", other);
  r = RunTool("slam --log '" + other_log + "' --out '" + none + "' --load-map '" + map + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("179"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("180"), std::string::npos) << r.err;
  EXPECT_FALSE(std::ifstream(none + "/trajectory.tum").good());
  r = RunTool("slam --log '" + log + "' --out '" + none + "' --load-map '" + map +
              "' --save-map x.bcmmap");
  EXPECT_EQ(r.exit_code, 2);
}

// The still sensor of the leg_tracker demo (its first 300 scans, a scans
// file with no odometry): read by its content, mapped with the laser alone.
TEST(SlamCli, ReadsALegTrackerScansFileWithoutOdometry) {
  std::ifstream in(
      testing::SharedData("people/leg_tracker/demo_stationary_simple_environment_scans.txt"));
  std::string line, content;
  for (int i = 0; i < 301 && std::getline(in, line); ++i) content += line + "\n";
  const std::string log = testing::WriteTempFile("demo_head.dat", content);
  const std::string out = testing::TempDir() + "/slam_legs";
  const ToolRun r = RunTool("slam --log '" + log + "' --out '" + out + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("format"), "leg-tracker-scans");
  EXPECT_EQ(j.at("sensors"), "laser; no odometry, no camera");
  EXPECT_EQ(j.at("odometry"), "none");
  EXPECT_EQ(j.at("scans"), 300);
  EXPECT_LE(j.at("keyframes").get<int>(), 3);
  const std::vector<std::string> poses = Lines(out + "/trajectory.tum");
  ASSERT_EQ(poses.size(), 301u);  // a header comment, then one pose per scan
  for (std::size_t i = 1; i < poses.size(); ++i) {
    std::istringstream f(poses[i]);
    double t = 0.0, x = 0.0, y = 0.0;
    f >> t >> x >> y;
    ASSERT_LT(std::hypot(x, y), 0.05) << poses[i];
  }
}

}  // namespace
}  // namespace bcm

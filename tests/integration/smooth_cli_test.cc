// `bcm smooth` on a short simulated exhibition log: the outputs and the
// summary, then bad input (docs/slammot.md).
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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
}

}  // namespace
}  // namespace bcm

// `bcm eval mot` end to end on two small CSVs: the JSON keys in order and
// values computed by hand, the table, and exit code 2 with a clear message
// for bad input.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bcm/evaluation/mot/track_csv.h"
#include "bcm/simulation/simulator.h"

#include "testing/run_tool.h"
#include "testing/test_data.h"

namespace bcm {
namespace {

using testing::ToolRun;

ToolRun RunTool(const std::string& args) { return testing::RunTool(BCM_TOOL_PATH, args); }

// Two people 3 m apart over t = 0.0 .. 0.5 s (10 Hz, 12 points), written by
// the simulator's writer; the tracks, written by WriteTracksCsv 0.2 ms off
// the ground-truth times (matched within the 1 ms tolerance), swap them
// after t = 0.1 s. By hand (as in tests/evaluation/mot/mot_evaluation_test.cc,
// SwappedPeople...): 12 matches, 2 ID switches, MOTA = 1 - 2/12;
// IDTP = 8, IDF1 = 16/24; DetA 1, AssA 0.4, HOTA = sqrt(0.4).
std::string GroundTruth() {
  std::vector<simulation::ObservedPerson> people;
  for (int k = 0; k < 6; ++k) {
    people.push_back({0.1 * k, 1, {0.0, 0.0}, 10});
    people.push_back({0.1 * k, 2, {0.0, 3.0}, 10});
  }
  const std::string path = testing::TempDir() + "/people_gt.csv";
  simulation::WriteObservationsCsv(people, path);
  return path;
}

std::string SwappedTracks() {
  std::vector<estimation::TrackState> states;
  for (int k = 0; k < 6; ++k) {
    const bool swapped = k >= 2;
    estimation::TrackState s;
    s.t = 0.1 * k + 2e-4;
    s.covariance_map = 0.01 * Eigen::Matrix2d::Identity();
    s.id = 10;
    s.p_map = {0.0, swapped ? 3.0 : 0.0};
    states.push_back(s);
    s.id = 20;
    s.p_map = {0.0, swapped ? 0.0 : 3.0};
    states.push_back(s);
  }
  const std::string path = testing::TempDir() + "/tracks.csv";
  evaluation::WriteTracksCsv(path, states);
  return path;
}

TEST(MotCli, PrintsTheMetricsAsJsonInTheDocumentedOrder) {
  const std::string gt = GroundTruth(), tracks = SwappedTracks();
  const ToolRun r = RunTool("eval mot --gt '" + gt + "' --tracks '" + tracks + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(r.out);
  std::vector<std::string> keys;
  for (const auto& item : j.items()) keys.push_back(item.key());
  ASSERT_GE(keys.size(), 6u);
  EXPECT_EQ(
      std::vector<std::string>(keys.begin(), keys.begin() + 6),
      (std::vector<std::string>{"mota", "motp_m", "idf1", "hota", "id_switches", "gt_tracks"}));
  EXPECT_NEAR(j.at("mota").get<double>(), 1.0 - 2.0 / 12.0, 1e-9);
  EXPECT_NEAR(j.at("motp_m").get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(j.at("idf1").get<double>(), 2.0 / 3.0, 1e-9);
  EXPECT_NEAR(j.at("hota").get<double>(), std::sqrt(0.4), 1e-9);
  EXPECT_NEAR(j.at("deta").get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(j.at("assa").get<double>(), 0.4, 1e-9);
  EXPECT_EQ(j.at("id_switches"), 2);
  EXPECT_EQ(j.at("gt_tracks"), 2);
  EXPECT_EQ(j.at("fp"), 0);
  EXPECT_EQ(j.at("fn"), 0);
  EXPECT_EQ(j.at("frames"), 6);
  EXPECT_EQ(j.at("hota_per_alpha").size(), 19u);
}

TEST(MotCli, ThresholdOptionAndReadableTable) {
  const std::string gt = GroundTruth(), tracks = SwappedTracks();
  // With a 4 m threshold the 3 m cross pairs match too; MOTA is unchanged
  // (every point is matched either way) but the text table lists it.
  const ToolRun r = RunTool("eval mot --gt '" + gt + "' --tracks '" + tracks + "' --threshold 4");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("MOTA"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("threshold 4.000 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ID switches"), std::string::npos) << r.out;
  // With the kept correspondences inside 4 m, no switch happens.
  const ToolRun j =
      RunTool("eval mot --gt '" + gt + "' --tracks '" + tracks + "' --threshold 4 --json");
  ASSERT_EQ(j.exit_code, 0) << j.err;
  EXPECT_EQ(nlohmann::json::parse(j.out).at("id_switches"), 0);
}

TEST(MotCli, BadInputExitsTwoWithTheReason) {
  const std::string gt = GroundTruth(), tracks = SwappedTracks();
  ToolRun r =
      RunTool("eval mot --gt '" + testing::TempDir() + "/missing.csv' --tracks '" + tracks + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.csv"), std::string::npos) << r.err;
  const std::string bad = testing::WriteTempFile("bad.csv", "t,id,x,y\n0,1,zero,0\n");
  r = RunTool("eval mot --gt '" + gt + "' --tracks '" + bad + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.csv:2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("zero"), std::string::npos) << r.err;
  r = RunTool("eval mot --gt '" + gt + "' --tracks '" + tracks + "' --threshold -1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("threshold_m"), std::string::npos) << r.err;
  const std::string header_only = testing::WriteTempFile("header_only.csv", "t,id,x,y\n");
  r = RunTool("eval mot --gt '" + header_only + "' --tracks '" + tracks + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no row"), std::string::npos) << r.err;
  // A track at a time with no ground truth: refused, or a false positive on request.
  const std::string late = testing::WriteTempFile("late.csv", "t,id,x,y\n0,10,0,0\n7.5,10,0,0\n");
  r = RunTool("eval mot --gt '" + gt + "' --tracks '" + late + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("7.500000"), std::string::npos) << r.err;
  r = RunTool("eval mot --gt '" + gt + "' --tracks '" + late +
              "' --unmatched-track-times false-positives --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out).at("hyp_only_frames"), 1);
  EXPECT_EQ(nlohmann::json::parse(r.out).at("fp"), 1);
  r = RunTool("eval mot --gt '" + gt + "' --tracks '" + late + "' --unmatched-track-times drop");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("'drop'"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace bcm

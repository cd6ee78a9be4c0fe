// `bcm map eval | query | render` end to end: the exhibition experiment
// (evaluation/include/bcm/evaluation/map/map_experiment.h) for 30 simulated minutes of seed 1 (a
// few seconds of wall time), its JSON figures against the bounds, then a query and a render
// of the map it saved, over a hand-written ROS occupancy map; bad input exits 2 with a message
// naming the problem.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bcm/core/image.h"

#include "testing/run_tool.h"
#include "testing/test_data.h"

namespace bcm {
namespace {

using testing::ToolRun;

ToolRun RunTool(const std::string& args) { return testing::RunTool(BCM_TOOL_PATH, args); }

// A 7 m x 7 m map at 0.1 m with the west wall (x in [0, 0.1]) occupied.
std::string OccupancyYaml() {
  std::string pgm = "P5\n70 70\n255\n";
  for (int row = 0; row < 70; ++row) {
    for (int col = 0; col < 70; ++col) pgm.push_back(col == 0 ? '\0' : static_cast<char>(254));
  }
  testing::WriteTempFile("map_cli_occupancy.pgm", pgm);
  return testing::WriteTempFile("map_cli_occupancy.yaml",
                                "image: map_cli_occupancy.pgm\nresolution: 0.1\n"
                                "origin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                                "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
}

TEST(MapCli, EvalQueryAndRenderTheExhibitionMap) {
  const std::string map = testing::TempDir() + "/map_cli.bcmmap";
  const ToolRun eval = RunTool(
      "map eval --builtin exhibition --seed 1 --minutes 30 --json --save-map '" + map + "'");
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  const auto j = nlohmann::ordered_json::parse(eval.out);
  // The documented keys first, in order.
  const std::vector<std::string> keys = {"normal_judged_normal",
                                         "abnormal_judged_abnormal",
                                         "most_likely",
                                         "relearn_s",
                                         "false_alarms_after_relearn"};
  auto it = j.begin();
  for (const auto& k : keys) {
    ASSERT_NE(it, j.end());
    EXPECT_EQ(it.key(), k);
    ++it;
  }
  EXPECT_EQ(j["most_likely"]["table"], "pick_up");
  EXPECT_EQ(j["most_likely"]["posters"], "stand");
  EXPECT_EQ(j["most_likely"]["bench"], "sit");
  // The bounds (seed 1 measured 1.000 and 1.000, docs/cognitive-map.md).
  EXPECT_GE(j["normal_judged_normal"].get<double>(), 0.95);
  EXPECT_LE(j["normal_judged_normal"].get<double>(), 1.0);
  EXPECT_GE(j["abnormal_judged_abnormal"].get<double>(), 0.90);
  EXPECT_LE(j["abnormal_judged_abnormal"].get<double>(), 1.0);
  EXPECT_GT(j["normal_intervals"].get<int>(), 300);
  EXPECT_EQ(j["abnormal_intervals"].get<int>(), 80);  // 30 + 20 + 30 s of scripted acts
  // Every scripted act (punching included: through the hand features) is
  // caught to its end: it is recorded provisional, so it cannot make
  // itself normal while it lasts.
  for (const auto& [label, counts] : j["abnormal_by_visitor"].items()) {
    EXPECT_GE(counts["judged_abnormal"].get<double>(), 0.9 * counts["intervals"].get<double>())
        << label;
  }
  EXPECT_GE(j["relearn_s"].get<double>(), 0.0);
  // Re-learnt within the change window (600 s) plus one 300 s window of
  // the measurement (seed 1 measured 600 s).
  EXPECT_LE(j["relearn_s"].get<double>(), 900.0);
  EXPECT_LT(j["false_alarms_after_relearn"].get<double>(), 0.05);

  // The bench zone (6.45, 5.0) in the first world: the saved map (after the
  // move) still has most of its evidence as sitting.
  const ToolRun q = RunTool("map query --map '" + map + "' --x 6.45 --y 5.0 --json");
  ASSERT_EQ(q.exit_code, 0) << q.err;
  const auto jq = nlohmann::ordered_json::parse(q.out);
  EXPECT_EQ(jq["most_likely"], "sit");
  EXPECT_TRUE(jq["seen"].get<bool>());
  double sum = 0.0;
  for (const auto& [name, ci] : jq["behavior"].items()) {
    EXPECT_LE(ci["lower"].get<double>(), ci["mean"].get<double>()) << name;
    EXPECT_LE(ci["mean"].get<double>(), ci["upper"].get<double>()) << name;
    sum += ci["mean"].get<double>();
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  ASSERT_FALSE(jq["frequency_ratio"].is_null());
  EXPECT_GT(jq["frequency_ratio"]["sit"].get<double>(), 0.5);
  ASSERT_FALSE(jq["nearby"].empty());
  // The tour path (2.3, 3.0): seen, nobody recorded.
  const auto path = nlohmann::ordered_json::parse(
      RunTool("map query --map '" + map + "' --x 2.3 --y 3.0 --json").out);
  EXPECT_TRUE(path["seen_but_empty"].get<bool>());
  EXPECT_LT(path["occupancy"]["upper"].get<double>(), 0.01);

  const std::string out = testing::TempDir() + "/map_cli_render";
  const ToolRun r = RunTool("map render --map '" + map + "' --occupancy '" + OccupancyYaml() +
                            "' --out '" + out + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto jr = nlohmann::ordered_json::parse(r.out);
  EXPECT_EQ(jr["outputs"].size(), 7u);  // 3 layers, total, 3 normality maps
  for (const std::string name : {"stand", "sit", "pick_up", "total", "normality_sit"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + name + ".png")) << name;
  }
  // The occupied west wall column is drawn dark at the grid's left edge.
  const Image total = ReadPng(out + "/total.png");
  EXPECT_EQ(total.At(57, 200), (Rgb{60, 60, 60}));
}

TEST(MapCli, BadInputExitsTwoWithAMessage) {
  const ToolRun missing = RunTool("map query --map /nonexistent.bcmmap --x 1 --y 1");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("/nonexistent.bcmmap"), std::string::npos) << missing.err;

  const std::string map = testing::TempDir() + "/map_cli_short.bcmmap";
  ASSERT_EQ(RunTool("map eval --minutes 1 --save-map '" + map + "'").exit_code, 0);
  const ToolRun outside = RunTool("map query --map '" + map + "' --x 50 --y 1");
  EXPECT_EQ(outside.exit_code, 2);
  EXPECT_NE(outside.err.find("outside"), std::string::npos) << outside.err;

  const std::string yaml =
      testing::WriteTempFile("map_cli_bad.yaml", "image: x.pgm\nresolution: -1\n");
  const ToolRun bad = RunTool("map render --map '" + map + "' --occupancy '" + yaml + "' --out '" +
                              testing::TempDir() + "/map_cli_bad'");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("resolution"), std::string::npos) << bad.err;

  const ToolRun scenario = RunTool("map eval --builtin nowhere");
  EXPECT_EQ(scenario.exit_code, 2);
  EXPECT_NE(scenario.err.find("nowhere"), std::string::npos) << scenario.err;
}

}  // namespace
}  // namespace bcm

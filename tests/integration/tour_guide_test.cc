// The tour guide end to end (examples/tour_guide, docs/tour-guide.md): a
// short run of the whole pipeline on the builtin exhibition (simulator ->
// SLAMMOT -> cognitive map -> policy -> robot), its JSON figures, its
// report; bad usage exits non-zero with a message.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "testing/run_tool.h"
#include "testing/test_data.h"

namespace bcm {
namespace {

using testing::ToolRun;

ToolRun RunTourGuide(const std::string& args) {
  return testing::RunTool(BCM_TOUR_GUIDE_PATH, args);
}

TEST(TourGuide, ShortRunRespondsToTheScriptedObstruction) {
  const std::string out = testing::TempDir() + "/tour_guide_short";
  const ToolRun run = RunTourGuide(TOUR_GUIDE_TEST_ARGS " --seed 1 --json --out '" + out + "'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::ordered_json::parse(run.out);
  // Exactly the documented keys, in order.
  const std::vector<std::string> keys = {"seed",
                                         "sim_time_s",
                                         "wall_time_s",
                                         "cpu_time_s",
                                         "peak_memory_mb",
                                         "obstructions",
                                         "responded",
                                         "response_delay_s",
                                         "speech_delay_s",
                                         "false_responses",
                                         "abnormal_responses",
                                         "returned_to_post",
                                         "collisions"};
  ASSERT_EQ(j.size(), keys.size()) << run.out;
  auto it = j.begin();
  for (const auto& k : keys) {
    ASSERT_NE(it, j.end());
    EXPECT_EQ(it.key(), k);
    ++it;
  }
  EXPECT_EQ(j["seed"].get<int>(), 1);
  EXPECT_GT(j["sim_time_s"].get<double>(), j["wall_time_s"].get<double>());
  // The work runs on one thread (a library's helper thread adds a little):
  // its CPU time is not far above the wall time, and the start-up training
  // alone takes a second.
  EXPECT_GT(j["cpu_time_s"].get<double>(), 0.5);
  EXPECT_LE(j["cpu_time_s"].get<double>(), 1.1 * j["wall_time_s"].get<double>() + 0.5);
  // The builtin has one scripted obstructor; the robot asks it to move and
  // goes back, never colliding.
  EXPECT_EQ(j["obstructions"].get<int>(), 1);
  EXPECT_EQ(j["responded"].get<int>(), j["obstructions"].get<int>());
  EXPECT_EQ(j["collisions"].get<int>(), 0);
  EXPECT_GE(j["returned_to_post"].get<int>(), 1);
  // The delays from the visitor reaching its spot: to the response (the
  // robot leaves its tour for it) within the 10 s, and to the Say
  // on arrival at the approach pose, after the drive (docs/tour-guide.md).
  ASSERT_EQ(j["response_delay_s"].size(), 1u);
  ASSERT_EQ(j["speech_delay_s"].size(), 1u);
  const double response = j["response_delay_s"][0].get<double>();
  const double speech = j["speech_delay_s"][0].get<double>();
  EXPECT_GT(response, 0.0);
  EXPECT_LT(response, 10.0);
  EXPECT_GT(speech, response);
  EXPECT_LT(speech, 20.0);
  // No normal visitor is spoken to (seed 1 of this short run; over 20 seeds
  // of the full run docs/tour-guide.md counts 0.27 false responses an hour).
  EXPECT_EQ(j["false_responses"].get<int>(), 0);

  // The report: the figures, the timeline with the Say to the obstructor,
  // and the behavior map PNGs.
  std::ifstream in(out + "/report.md");
  ASSERT_TRUE(in.good());
  std::stringstream report;
  report << in.rdbuf();
  const std::string text = report.str();
  std::size_t asked = 0;
  for (std::size_t at = text.find("asked to leave"); at != std::string::npos;
       at = text.find("asked to leave", at + 1)) {
    ++asked;
    // The line of the Say names the true person: the builtin's obstructor is
    // scripted visitor 4.
    const std::size_t line = text.rfind('\n', at);
    EXPECT_NE(text.substr(line, at - line).find("-> person 4,"), std::string::npos)
        << text.substr(line, at - line);
  }
  EXPECT_EQ(asked, 1u);
  // Every false response counted is a Say in the timeline marked as one.
  std::size_t marked = 0;
  for (std::size_t at = text.find("false response)"); at != std::string::npos;
       at = text.find("false response)", at + 1))
    ++marked;
  EXPECT_EQ(marked, j["false_responses"].get<std::size_t>());
  std::size_t abnormal = 0;
  for (std::size_t at = text.find("scripted abnormal visitor, not an obstructor)");
       at != std::string::npos;
       at = text.find("scripted abnormal visitor, not an obstructor)", at + 1))
    ++abnormal;
  EXPECT_EQ(abnormal, j["abnormal_responses"].get<std::size_t>());
  // Per stage, wall and CPU seconds: SLAMMOT's CPU time is most of the
  // run's and at most all of it.
  const std::string row = "| SLAMMOT (incl. body behavior) | ";
  const std::size_t at_row = text.find(row);
  ASSERT_NE(at_row, std::string::npos);
  double stage_wall = 0.0, stage_cpu = 0.0;
  char bar = 0;
  std::istringstream cells(text.substr(at_row + row.size()));
  cells >> stage_wall >> bar >> stage_cpu;
  EXPECT_EQ(bar, '|');
  EXPECT_GT(stage_cpu, 0.2 * j["cpu_time_s"].get<double>());
  EXPECT_LE(stage_cpu, j["cpu_time_s"].get<double>());
  EXPECT_LE(stage_cpu, stage_wall + 0.05);
  // The GRU-DHN trained at start-up ran on the camera skeletons.
  EXPECT_NE(report.str().find("Body behavior: GRU-DHN trained at start-up"), std::string::npos);
  EXPECT_EQ(report.str().find(" 0 windows classified"), std::string::npos);
  EXPECT_NE(report.str().find("Peak resident memory"), std::string::npos);
  // The policy planned on the pipeline's own map, rebuilt as it grew; the
  // hand stage ran (the default).
  const std::size_t updates_at = text.find("| static obstacles (");
  ASSERT_NE(updates_at, std::string::npos);
  EXPECT_GT(std::stoi(text.substr(updates_at + 20)), 0);
  EXPECT_NE(text.find("hand features on"), std::string::npos);
  for (const std::string name : {"total", "stand", "normality_stand"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + name + ".png")) << name;
  }
}

#ifdef BCM_TOOL_PATH
// --log: the same stages on a recorded log (a short simulated exhibition),
// open loop: every command is reported as not executed.
TEST(TourGuide, RecordedLogRunsOpenLoop) {
  const std::string dir = testing::TempDir() + "/tour_guide_log";
  const ToolRun sim = testing::RunTool(
      BCM_TOOL_PATH, "simulate --builtin exhibition --seed 3 --duration 240 --out '" + dir + "'");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const std::string out = dir + "/report";
  const ToolRun run = RunTourGuide("--log '" + dir + "/log.jsonl' --learn-minutes 2 --out '" + out +
                                   "' --body-train-scale 0.2 --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  EXPECT_NEAR(j["log_time_s"].get<double>(), 240.0, 0.5);
  EXPECT_EQ(j["learn_s"].get<double>(), 120.0);
  EXPECT_GE(j["confirmed_tracks"].get<int>(), 1);
  EXPECT_GE(j["camera_seen_tracks"].get<int>(), 1);
  std::ifstream in(out + "/report.md");
  ASSERT_TRUE(in.good());
  std::stringstream report;
  report << in.rdbuf();
  const std::string text = report.str();
  EXPECT_NE(text.find("open loop"), std::string::npos);
  std::size_t reported = 0;
  for (std::size_t at = text.find("command (not executed)"); at != std::string::npos;
       at = text.find("command (not executed)", at + 1))
    ++reported;
  EXPECT_EQ(reported, j["commands"].get<std::size_t>());
  EXPECT_TRUE(std::filesystem::exists(out + "/total.png"));

  const ToolRun missing = RunTourGuide("--log /nonexistent/log.jsonl --json");
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("/nonexistent/log.jsonl"), std::string::npos) << missing.err;
}
#endif

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The report from its body behavior section on: what the run did, without
// the times.
std::string ReportAfterTheTimes(const std::string& out) {
  const std::string text = ReadText(out + "/report.md");
  const std::size_t at = text.find("## Body behavior in the loop");
  return at == std::string::npos ? std::string() : text.substr(at);
}

// --write-options writes the options a run used; --options with that file
// runs the same (the same options written back, byte for byte, the same
// figures and report); the example file changes what it names only.
TEST(TourGuide, WrittenOptionsLoadedBackRunTheSame) {
  const std::string dir = testing::TempDir();
  const std::string common = "--learn-minutes 1 --body-train-scale 0.01 --json";
  const std::string args = common + " --use-seconds 30";
  const ToolRun first =
      RunTourGuide(args + " --out '" + dir + "/a' --write-options '" + dir + "/a.json'");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const ToolRun again = RunTourGuide(args + " --out '" + dir + "/b' --options '" + dir +
                                     "/a.json' --write-options '" + dir + "/b.json'");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const std::string written = ReadText(dir + "/a.json");
  ASSERT_NE(written.find("\"decision_period_s\""), std::string::npos) << written;
  EXPECT_EQ(ReadText(dir + "/b.json"), written);
  auto figures = [](const std::string& out) {
    auto j = nlohmann::json::parse(out);
    for (const char* key : {"wall_time_s", "cpu_time_s", "peak_memory_mb"}) j.erase(key);
    return j;
  };
  EXPECT_EQ(figures(again.out), figures(first.out));
  const std::string report = ReportAfterTheTimes(dir + "/a");
  ASSERT_FALSE(report.empty());
  EXPECT_EQ(ReportAfterTheTimes(dir + "/b"), report);

  // examples/tour_guide/options.json on top of the options built from the world.
  const ToolRun example = RunTourGuide(
      common + " --use-seconds 1 --out '" + dir +
      "/c' --options '" BCM_TOUR_GUIDE_OPTIONS "' --write-options '" + dir + "/c.json'");
  ASSERT_EQ(example.exit_code, 0) << example.err;
  nlohmann::json expected = nlohmann::json::parse(written);
  expected.merge_patch(nlohmann::json::parse(ReadText(BCM_TOUR_GUIDE_OPTIONS)));
  const nlohmann::json applied = nlohmann::json::parse(ReadText(dir + "/c.json"));
  EXPECT_NE(applied, nlohmann::json::parse(written));
  EXPECT_EQ(applied, expected);
}

TEST(TourGuide, AnOptionsFileWithAnUnknownKeyIsRefused) {
  const std::string bad =
      testing::WriteTempFile("options.json", "{\n  \"slammot\": {\n    \"trackng\": {}\n  }\n}\n");
  const ToolRun run = RunTourGuide("--learn-minutes 0 --use-seconds 1 --options '" + bad + "'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find(bad + ":3: field 'slammot.trackng': unknown key 'trackng'"),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("tracking"), std::string::npos) << run.err;
}

TEST(TourGuide, BadUsageExitsNonZeroWithAMessage) {
  const ToolRun missing = RunTourGuide("--scenario /nonexistent/scenario.json --json");
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("/nonexistent/scenario.json"), std::string::npos) << missing.err;
  EXPECT_TRUE(missing.out.empty());

  const std::string bad = testing::WriteTempFile("tour_guide_bad.json", "{\"nmae\": \"x\"}");
  const ToolRun unknown = RunTourGuide("--scenario '" + bad + "' --json");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("nmae"), std::string::npos) << unknown.err;

  const ToolRun negative = RunTourGuide("--learn-minutes -1");
  EXPECT_NE(negative.exit_code, 0);
  EXPECT_NE(negative.err.find("learn-minutes"), std::string::npos) << negative.err;
}

}  // namespace
}  // namespace bcm

// `bcm hand eval` end to end on the real MSR Action3D skeletons: the JSON
// of the hand-5 evaluation (the keys, sizes and consistency of its figures)
// and exit code 2 with a clear message for bad usage.
#include <cstdio>
#include <numeric>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "testing/run_tool.h"
#include "testing/test_data.h"

namespace bcm {
namespace {

using testing::ToolRun;

// Runs `bcm <args>` (args already shell-quoted where needed).
ToolRun RunTool(const std::string& args) { return testing::RunTool(BCM_TOOL_PATH, args); }

std::string Data() { return "--data '" + testing::SharedData("skeletons/msr_action3d") + "'"; }

TEST(HandCli, Hand5JsonHasTheFiguresAndTheyAgree) {
  const ToolRun r =
      RunTool("hand eval " + Data() + " --set hand-5 --train s01,s03,s05 --test s07,s09 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.at("labels").size(), 5u);
  EXPECT_EQ(j.at("labels")[0], "a01");
  ASSERT_EQ(j.at("feature_fscore").size(), 22u);
  ASSERT_EQ(j.at("confusion").size(), 5u);
  const auto intervals = j.at("intervals").get<std::size_t>();
  EXPECT_EQ(intervals, 249u);
  std::size_t diagonal = 0, total = 0;
  for (std::size_t i = 0; i < 5; ++i) {
    ASSERT_EQ(j["confusion"][i].size(), 5u);
    for (std::size_t k = 0; k < 5; ++k) {
      const auto c = j["confusion"][i][k].get<std::size_t>();
      total += c;
      if (i == k) diagonal += c;
    }
    total += j["unidentified"][i].get<std::size_t>();
  }
  EXPECT_EQ(total, intervals);
  EXPECT_NEAR(j.at("accuracy").get<double>(), static_cast<double>(diagonal) / intervals, 1e-12);
  // docs/hand-behavior.md: the defaults are design D, 0.695 (173/249) per
  // interval and 0.800 (24/30) per sequence.
  EXPECT_EQ(diagonal, 173u);
  EXPECT_NEAR(j.at("sequence_accuracy").get<double>(), 24.0 / 30.0, 1e-12);
  EXPECT_EQ(j.at("scales"), "pair-quantile");
  EXPECT_EQ(j.at("density_method"), "fscore");
  EXPECT_EQ(j.at("density_sum").get<double>(), 3.0);
  EXPECT_EQ(j.at("adaptive_scale").get<double>(), 0.0);
  EXPECT_EQ(j.at("speeds").size(), 0u);
  for (const auto& f : j["feature_fscore"]) {
    EXPECT_GT(f.get<double>(), 0.0);
    EXPECT_LE(f.get<double>(), 1.0);
  }
  // The D flags spelt out give the same run.
  const ToolRun d = RunTool("hand eval " + Data() +
                            " --set hand-5 --train s01,s03,s05 --test s07,s09 --json"
                            " --scales pair-quantile --densities fscore --density-sum 3"
                            " --adaptive-scale 0 --speeds none");
  ASSERT_EQ(d.exit_code, 0) << d.err;
  const nlohmann::json jd = nlohmann::json::parse(d.out);
  EXPECT_EQ(jd.at("confusion"), j.at("confusion"));
  EXPECT_EQ(jd.at("densities"), j.at("densities"));
  EXPECT_EQ(jd.at("feature_scales"), j.at("feature_scales"));
}

TEST(HandCli, LosoDesignFromTheFlags) {
  const ToolRun r = RunTool("hand eval " + Data() +
                            " --set hand-5 --train s01,s03,s05 --test s07,s09 --json"
                            " --scales within-class --densities loso --density-sum 2"
                            " --adaptive-scale 2 --speeds 0.8,1.25");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  // docs/hand-behavior.md: 0.522 (130/249), 0.667 (20/30).
  EXPECT_NEAR(j.at("accuracy").get<double>(), 130.0 / 249.0, 1e-12);
  EXPECT_NEAR(j.at("sequence_accuracy").get<double>(), 20.0 / 30.0, 1e-12);
  EXPECT_EQ(j.at("density_method"), "loso");
  EXPECT_EQ(j.at("speeds"), nlohmann::json::parse("[0.8, 1.25]"));
  ASSERT_EQ(j.at("feature_loso_accuracy").size(), 22u);
  double sum = 0.0;
  for (const auto& g : j["densities"]) sum += g.get<double>();
  EXPECT_NEAR(sum, 2.0, 1e-9);
}

TEST(HandCli, ChoquetAndReadableTable) {
  const ToolRun r =
      RunTool("hand eval " + Data() + " --set hand-5 --train s01,s03 --test s05 --fusion choquet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("fusion choquet"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("confusion"), std::string::npos) << r.out;
}

TEST(HandCli, BadUsageExitsTwoWithAMessage) {
  struct Case {
    std::string args, expect;
  };
  for (const Case& c : {Case{"--set hand-6", "hand-6"},
                        Case{"--train s02 --test s07", "s02"},
                        Case{"--train '' --test s07", "--train is empty"},
                        Case{"--speeds 0.8,x", "--speeds"},
                        Case{"--densities median", "median"},
                        Case{"--scales widest", "widest"},
                        Case{"--adaptive-scale -1", "adaptive_scale_multiplier"},
                        Case{"--train s01 --test s01", "both"},
                        Case{"--train s1x --test s07", "s1x"},
                        Case{"--fusion mean", "mean"}}) {
    const ToolRun r = RunTool("hand eval " + Data() + " " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  const ToolRun r = RunTool("hand eval --data /nonexistent/folder");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent/folder"), std::string::npos) << r.err;
}

TEST(HandCli, ReferenceClassifierJsonAndBadUsage) {
  const ToolRun r = RunTool("hand reference " + Data() +
                            " --set hand-5 --train s01,s03,s05 --test s07,s09 --classifier lda "
                            "--shrinkage 0.1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("intervals").get<std::size_t>(), 249u);
  EXPECT_EQ(j.at("correct").get<std::size_t>(), 168u);  // docs/hand-behavior.md
  EXPECT_EQ(j.at("classifier"), "lda");
  EXPECT_EQ(j.at("dimensions").get<std::size_t>(), 110u);
  EXPECT_EQ(j.at("labels").size(), 5u);
  EXPECT_NEAR(j.at("accuracy").get<double>(), 168.0 / 249.0, 1e-12);
  struct Case {
    std::string args, expect;
  };
  for (const Case& c : {Case{"--classifier svm", "svm"},
                        Case{"--k 0", "k = 0"},
                        Case{"--shrinkage 2", "shrinkage"},
                        Case{"--samples 1", "num_samples"},
                        Case{"--train s01 --test s01", "hand reference: subject s01"}}) {
    const ToolRun b = RunTool("hand reference " + Data() + " " + c.args);
    EXPECT_EQ(b.exit_code, 2) << c.args << ": " << b.err;
    EXPECT_NE(b.err.find(c.expect), std::string::npos) << c.args << ": " << b.err;
    EXPECT_TRUE(b.out.empty()) << b.out;
  }
}

}  // namespace
}  // namespace bcm

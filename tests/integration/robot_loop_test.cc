// examples/robot_loop, the example a robot's code starts from, on a short
// simulated log with a model from `bcm body train --simulated`; and that
// command's model and bad usage.
#include <string>

#include <gtest/gtest.h>

#include "bcm/perception/body/body_network.h"

#include "testing/run_tool.h"
#include "testing/test_data.h"

namespace bcm {
namespace {

using testing::RunTool;

TEST(RobotLoop, RunsThePipelineOnARecordedLog) {
  const std::string dir = testing::TempDir() + "/robot_loop";
  const auto sim =
      RunTool(BCM_TOOL_PATH,
              "simulate --builtin exhibition --seed 3 --duration 90 --out '" + dir + "/sim'");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const std::string model = dir + "/body.model";
  const auto train =
      RunTool(BCM_TOOL_PATH, "body train --simulated --scale 0.1 --out '" + model + "'");
  ASSERT_EQ(train.exit_code, 0) << train.err;
  EXPECT_NE(train.out.find("classes stand, sit, pick_up"), std::string::npos) << train.out;
  perception::BodyModel m;
  perception::LoadBodyModel(model, &m);
  EXPECT_EQ(m.class_names, (std::vector<std::string>{"stand", "sit", "pick_up"}));

  const auto run = RunTool(BCM_ROBOT_LOOP_PATH, "'" + dir + "/sim/log.jsonl' '" + model + "' 30");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  // A line per 10 decision steps, learning then using; the summary.
  EXPECT_NE(run.out.find("t=10 learning"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("t=40 using"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("90 decision steps"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("0 late"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("  track "), std::string::npos) << run.out;

  // A model of other classes is refused naming both sets.
  const std::string other = dir + "/other.model";
  perception::BodyModel transitions = m;
  transitions.class_names = {"sitDown", "standUp", "pickUp"};
  perception::SaveBodyModel(transitions, other);
  const auto refused = RunTool(BCM_ROBOT_LOOP_PATH, "'" + dir + "/sim/log.jsonl' '" + other + "'");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("sitDown, standUp, pickUp"), std::string::npos) << refused.err;
  const auto usage = RunTool(BCM_ROBOT_LOOP_PATH, "");
  EXPECT_EQ(usage.exit_code, 2);
  EXPECT_NE(usage.err.find("usage"), std::string::npos);
}

TEST(BodyTrainSimulated, RefusesUtkinectArgumentsAndNeedsDataOtherwise) {
  const auto both =
      RunTool(BCM_TOOL_PATH,
              "body train --simulated --data /tmp --out '" + testing::TempDir() + "/x.model'");
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.err.find("--simulated"), std::string::npos) << both.err;
  const auto none = RunTool(BCM_TOOL_PATH, "body train --out '" + testing::TempDir() + "/y.model'");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("--data and --subjects are required"), std::string::npos) << none.err;
}

}  // namespace
}  // namespace bcm

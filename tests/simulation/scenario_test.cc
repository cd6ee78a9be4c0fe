#include "bcm/simulation/scenario.h"

#include <string>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "testing/test_data.h"

namespace bcm::simulation {
namespace {

const char* kMinimal = R"({"world": {"builtin": "exhibition"}})";

std::string ExampleFile() { return bcm::testing::SourcePath("examples/scenarios/exhibition.json"); }

// Parses `text`, expecting a ParseError whose field and message contain
// the given strings.
void ExpectRejected(const std::string& text, const std::string& field, const std::string& needle) {
  try {
    ParseScenario(text, "test.json");
    FAIL() << "expected ParseError for " << text;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.path(), "test.json");
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Scenario, BuiltinIsValid) {
  const Scenario s = BuiltinExhibitionScenario();
  EXPECT_NO_THROW(s.Validate());
  EXPECT_EQ(s.world, BuiltinExhibition());
  EXPECT_EQ(s.robot.route, s.world.tour_path);
  ASSERT_TRUE(s.laser.has_value());
  EXPECT_EQ(s.laser->setup.num_beams, 361);
  EXPECT_DOUBLE_EQ(s.laser->setup.range_max_m, 8.0);
  ASSERT_TRUE(s.camera.has_value());
  EXPECT_EQ(s.camera->setup.width_px, 640);
  EXPECT_DOUBLE_EQ(s.camera->setup.rate_hz, 5.0);
  EXPECT_DOUBLE_EQ(s.camera->setup.height_m, 0.8);
  EXPECT_EQ(s.scripted.size(), 4u);
}

TEST(Scenario, ExampleFileEqualsTheBuiltin) {
  const Scenario file = LoadScenario(ExampleFile());
  const Scenario builtin = BuiltinExhibitionScenario();
  EXPECT_EQ(file.world, builtin.world);
  EXPECT_EQ(file.robot, builtin.robot);
  EXPECT_EQ(file.laser, builtin.laser);
  EXPECT_EQ(file.camera, builtin.camera);
  EXPECT_EQ(file.arrivals, builtin.arrivals);
  EXPECT_EQ(file.speed, builtin.speed);
  EXPECT_EQ(file.scripted, builtin.scripted);
  EXPECT_TRUE(file == builtin);
  Scenario changed = builtin;
  changed.scripted[3].program[0].duration_s += 1.0;
  EXPECT_FALSE(file == changed);  // the comparison sees deep fields
}

TEST(Scenario, MinimalFileHasDefaults) {
  const Scenario s = ParseScenario(kMinimal, "min.json");
  EXPECT_EQ(s.world, BuiltinExhibition());
  EXPECT_EQ(s.robot.route, s.world.tour_path);
  EXPECT_TRUE(s.laser.has_value());
  EXPECT_TRUE(s.camera.has_value());
  EXPECT_EQ(s.arrivals.rate_per_min, 0.0);  // no visitors unless asked for
  EXPECT_TRUE(s.scripted.empty());
  EXPECT_EQ(s.duration_s, 120.0);
}

TEST(Scenario, ParsesEveryKindOfStepAndSensorSwitches) {
  const Scenario s = ParseScenario(R"({
    "world": {"builtin": "exhibition"},
    "duration_s": 30,
    "robot": {"route": "none", "start": [2.0, 2.0, 0.5], "max_v_mps": 0.3},
    "sensors": {"laser": null, "camera": {"rate_hz": 10, "model": {"miss_probability": 0.1}}},
    "visitors": {"scripted": [{"label": "x", "arrival_s": 3, "speed_mps": 1.0, "start": [6.1, 0.6],
      "program": [
        {"do": "walk_to", "at": [1.5, 1.5]},
        {"do": "stand", "duration_s": 4, "hand": "clap", "facing_rad": 1.0},
        {"do": "sit", "at": [2.0, 3.0], "duration_s": 5},
        {"do": "obstruct", "along": 0.5, "duration_s": 2},
        {"do": "leave"}]}]}})",
                                   "s.json");
  EXPECT_TRUE(s.robot.route.empty());
  EXPECT_EQ(*s.robot.start, estimation::Pose2(2.0, 2.0, 0.5));
  EXPECT_EQ(s.robot.options.max_v_mps, 0.3);
  EXPECT_FALSE(s.laser.has_value());
  ASSERT_TRUE(s.camera.has_value());
  EXPECT_EQ(s.camera->setup.rate_hz, 10.0);
  EXPECT_EQ(s.camera->model.miss_probability, 0.1);
  ASSERT_EQ(s.scripted.size(), 1u);
  const Program& p = s.scripted[0].program;
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(p[0].place, Place::Point({1.5, 1.5}));
  EXPECT_EQ(p[1].hand, perception::HandBehavior::kClap);
  EXPECT_EQ(*p[1].facing_rad, 1.0);
  EXPECT_EQ(p[2].kind, StepKind::kSit);
  EXPECT_EQ(p[3].place, Place::TourPath(0.5));
  EXPECT_EQ(p[4].kind, StepKind::kLeave);
}

TEST(Scenario, TheDocumentationsExampleParses) {
  const Scenario s = ParseScenario(R"({
  "name": "punch at a poster",
  "duration_s": 60,
  "world": {"builtin": "exhibition"},
  "sensors": {"camera": null},
  "visitors": {
    "arrivals": {"rate_per_min": 2},
    "scripted": [
      {"label": "abnormal: punch", "arrival_s": 5, "program": [
        {"do": "stand_and_look", "at": "poster_3", "duration_s": 10, "hand": "punch"},
        {"do": "sit", "along": 0.5, "duration_s": 20}]}]
  }
})",
                                   "docs/scenario-format.md");
  EXPECT_FALSE(s.camera.has_value());
  EXPECT_EQ(s.arrivals.rate_per_min, 2.0);
  ASSERT_EQ(s.scripted.size(), 1u);
  EXPECT_EQ(s.scripted[0].program[1].place, Place::TourPath(0.5));
}

TEST(Scenario, UnknownKeysAreNamedWithTheKnownOnes) {
  ExpectRejected(R"({"world": {"builtin": "exhibition"}, "durration_s": 5})",
                 "durration_s",
                 "unknown key 'durration_s' (known: name, duration_s,");
  ExpectRejected(R"({"world": {"builtin": "exhibition"}, "robot": {"max_speed": 1}})",
                 "robot.max_speed",
                 "known: start, route, loop");
  ExpectRejected(
      R"({"world": {"builtin": "exhibition"}, "sensors": {"camera": {"model": {"blur": 1}}}})",
      "sensors.camera.model.blur",
      "pixel_noise_sd_px");
  ExpectRejected(R"({"world": {"builtin": "exhibition"},
      "visitors": {"scripted": [{"program": [{"do": "leave", "when": 3}]}]}})",
                 "visitors.scripted[0].program[0].when",
                 "known: do, at, along");
  ExpectRejected(R"({"world": {"builtin": "exhibition", "size": 3}})", "world.size", "builtin");
}

// A repeated key used to be taken silently, the last one winning.
TEST(Scenario, RepeatedKeysAreRefusedNamingTheField) {
  ExpectRejected(R"({"world": {"builtin": "exhibition"}, "duration_s": 5, "duration_s": 9})",
                 "duration_s",
                 "duplicate key 'duration_s'");
  ExpectRejected(R"({"world": {"builtin": "exhibition", "builtin": "exhibition"}})",
                 "world.builtin",
                 "duplicate key 'builtin'");
}

TEST(Scenario, ASyntaxErrorNamesTheLine) {
  try {
    ParseScenario("{\n  \"world\": {\"builtin\": \"exhibition\"},\n  \"duration_s\": 5,,\n}",
                  "t.json");
    FAIL() << "parsed";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 3u) << e.what();
    EXPECT_NE(std::string(e.what()).find("JSON syntax error"), std::string::npos) << e.what();
  }
}

TEST(Scenario, WrongTypesAndValuesNameTheField) {
  ExpectRejected(R"({"world": {"builtin": "exhibition"}, "duration_s": "long"})",
                 "duration_s",
                 "expected a number, got string");
  ExpectRejected(
      R"({"world": {"builtin": "exhibition"}, "duration_s": -5})", "duration_s", "must be > 0");
  ExpectRejected(R"({"world": {"builtin": "mall"}})", "world.builtin", "known: exhibition");
  ExpectRejected(R"({"duration_s": 5})", "world", "is required");
  ExpectRejected(
      R"({"world": {"builtin": "exhibition"}, "robot": {"max_v_mps": 0}})", "robot", "max_v_mps");
  ExpectRejected(R"({"world": {"builtin": "exhibition"}, "robot": {"start": [3.5, 3.3, 0]}})",
                 "robot.start",
                 "not free");
  ExpectRejected(R"({"world": {"builtin": "exhibition"}, "robot": {"route": [[1, 1], [1, 8]]}})",
                 "robot.route",
                 "segment 0");
  ExpectRejected(R"({"world": {"builtin": "exhibition"}, "robot": {"start": [1, 2]}})",
                 "robot.start",
                 "[x, y, theta_rad]");
  ExpectRejected(
      R"({"world": {"builtin": "exhibition"}, "sensors": {"laser": {"num_beams": 1.5}}})",
      "sensors.laser.num_beams",
      "expected an integer, got number 1.5");
  ExpectRejected(
      R"({"world": {"builtin": "exhibition"}, "sensors": {"laser": {"range_max_m": 0.01}}})",
      "sensors.laser",
      "range_max_m");
  ExpectRejected(R"({"world": {"builtin": "exhibition"}, "sensors": {"camera": {"fx_px": -1}}})",
                 "sensors.camera",
                 "");
  ExpectRejected(R"({"world": {"builtin": "exhibition"},
      "visitors": {"scripted": [{"program": [{"do": "dance"}]}]}})",
                 "visitors.scripted[0].program[0].do",
                 "unknown program step 'dance'");
  ExpectRejected(R"({"world": {"builtin": "exhibition"},
      "visitors": {"scripted": [{"program": [{"do": "sit", "at": "fountain", "duration_s": 3}]}]}})",
                 "visitors.scripted[0].program",
                 "fountain");
  ExpectRejected(R"({"world": {"builtin": "exhibition"},
      "visitors": {"scripted": [{"program": [{"do": "stand", "duration_s": 3, "hand": "juggle"}]}]}})",
                 "visitors.scripted[0].program[0].hand",
                 "juggle");
  ExpectRejected(R"({"world": {"builtin": "exhibition"}, "visitors": {"scripted": [{}]}})",
                 "visitors.scripted[0].program",
                 "non-empty array");
  ExpectRejected(R"({"world": {"builtin": "exhibition"},
      "visitors": {"arrivals": {"rate_per_min": -1}}})",
                 "visitors.arrivals.rate_per_min",
                 ">= 0");
  ExpectRejected(R"({"world": {"builtin": "exhibition"},
      "visitors": {"arrivals": {"rate_per_min": 1, "look_s": [9, 3]}}})",
                 "visitors.arrivals",
                 "max_look_s");
  ExpectRejected(R"({"world": {"builtin": "exhibition"},
      "visitors": {"speed": {"mean_mps": 1.2, "min_mps": 1.5}}})",
                 "visitors.speed.min_mps",
                 "(0, mean_mps]");
  ExpectRejected(R"({"world": {"builtin": "exhibition"}, "ground_truth_rate_hz": 0})",
                 "ground_truth_rate_hz",
                 "> 0");
}

TEST(Scenario, CustomWorldsAreValidated) {
  const std::string room = R"({"world": {"name": "box",
      "walls": [[[0, 0], [4, 0], [4, 4], [0, 4], [0, 0]]],
      "objects": [{"name": "crate", "kind": "obstacle", "polygon": [[1, 1], [2, 1], [2, 2]]}],
      "door_inside": [3, 3], "door_outside": [3, 3.5],
      "extent_min": [0, 0], "extent_max": [4, 4], "robot_post": [3, 1, 0]}})";
  const Scenario s = ParseScenario(room, "box.json");
  EXPECT_EQ(s.world.name, "box");
  EXPECT_EQ(s.world.objects[0].kind, ObjectKind::kObstacle);
  EXPECT_FALSE(s.world.objects[0].has_zone);
  EXPECT_TRUE(s.robot.route.empty());  // no tour path in this world
  ExpectRejected(R"({"world": {"walls": [], "door_inside": [1, 1], "door_outside": [1, 1],
      "extent_min": [0, 0], "extent_max": [4, 4],
      "objects": [{"name": "x", "kind": "sofa", "polygon": [[1, 1], [2, 1], [2, 2]]}]}})",
                 "world.objects[0].kind",
                 "unknown object kind 'sofa'");
  ExpectRejected(R"({"world": {"walls": [], "door_inside": [1, 1], "door_outside": [1, 1],
      "extent_min": [0, 0], "extent_max": [4, 4],
      "objects": [{"name": "x", "kind": "poster", "polygon": [[1, 1], [2, 1]]}]}})",
                 "world",
                 "needs >= 3");
  ExpectRejected(R"({"world": {"walls": [], "door_inside": [1, 1], "extent_min": [0, 0],
      "extent_max": [4, 4]}})",
                 "world.door_outside",
                 "is required");
}

TEST(Scenario, SyntaxErrorsGiveTheLine) {
  try {
    ParseScenario("{\n  \"world\": {\"builtin\": \"exhibition\"},\n  \"duration_s\": 5,,\n}",
                  "t.json");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 3u) << e.what();
    EXPECT_NE(std::string(e.what()).find("JSON syntax error"), std::string::npos);
  }
  EXPECT_THROW(ParseScenario("", "t.json"), ParseError);
  EXPECT_THROW(ParseScenario("[1, 2]", "t.json"), ParseError);
}

TEST(Scenario, FilesThatAreNotThere) {
  EXPECT_THROW(LoadScenario("/nonexistent/s.json"), InputError);
  EXPECT_THROW(LoadScenario(bcm::testing::TempDir()), InputError);
  const std::string path = bcm::testing::WriteTempFile("s.json", kMinimal);
  EXPECT_EQ(LoadScenario(path).world, BuiltinExhibition());
}

TEST(Scenario, ValidateNamesTheField) {
  Scenario s = BuiltinExhibitionScenario();
  s.robot.odometry_rate_hz = 0.0;
  try {
    s.Validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.odometry_rate_hz"), std::string::npos);
  }
  s = BuiltinExhibitionScenario();
  s.scripted[0].arrival_s = -1;
  EXPECT_THROW(s.Validate(), InputError);
  s = BuiltinExhibitionScenario();
  s.replays.push_back({"", {}, 0.0, 0});
  EXPECT_THROW(s.Validate(), InputError);
}

}  // namespace
}  // namespace bcm::simulation

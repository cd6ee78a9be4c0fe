#include "bcm/pipeline/options_file.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "options_file_internal.h"
#include "testing/test_data.h"

namespace bcm::pipeline {
namespace {

namespace fs = std::filesystem;
using Options = Pipeline::Options;

// The defaults with a tour path (the one field without a valid default).
Options WithTourPath() {
  Options o;
  o.tour_path_m = {{1.0, 1.0}, {8.0, 1.0}, {8.0, 5.0}};
  return o;
}

// Options far from the defaults in every struct, optionals set.
Options ManyChanged() {
  Options o = WithTourPath();
  o.slammot.mode = estimation::Slammot::Options::Mode::kBatch;
  o.slammot.tracker = estimation::Slammot::Options::Tracker::kKalman;
  o.slammot.slam.filter.max_range_m = 12.5;
  o.slammot.slam.matcher.covariance = estimation::ScanCovariance::kPointToLine;
  o.slammot.slam.graph.loop_closure_loss = estimation::RobustLoss::kHuber;
  o.slammot.slam.global_search_peaks = 5;
  o.slammot.slam.online_function_tolerance = 3.25e-7;
  o.slammot.mapper.max_voxels = 123456;
  o.slammot.mapper.bootstrap_from_unconfirmed = true;
  o.slammot.detector.torso_confidence = 0.1 + 0.2;  // not a short decimal
  o.slammot.camera.laser.cluster_jump_m = 0.2;
  o.slammot.dynamic.max_dynamic_points = 700;
  o.slammot.tracking.assignment = estimation::TrackManager::Options::Assignment::kMostPairs;
  o.slammot.tracking.confirm_hits = 6;
  o.slammot.smoother.window_s = std::numeric_limits<double>::infinity();
  o.slammot.smoother.solver = estimation::SlammotSmoother::Options::Solver::kCeres;
  o.slammot.kalman.acceleration_sd_mps2 = 0.75;
  o.slammot.initial_pose = estimation::Pose2(1.5, -2.25, 0.3);
  o.slammot.walked_min_m = 0.0;
  o.behavior.hand_interval.num_samples = 7;
  o.behavior.hand_features = false;
  o.behavior.keep_history = true;
  o.map.origin_x_m = -3.0;
  o.map.width_m = 11.0;
  o.map.half_life_s = 3600.0;
  o.map.hand_densities[4] = 0.125;
  o.map.similarity.slope = 11.0;
  o.responses.half_life_s = std::numeric_limits<double>::infinity();
  o.policy.geometry.footprint_polygon = {{0.3, 0.2}, {-0.3, 0.2}, {-0.3, -0.2}, {0.3, -0.2}};
  o.policy.geometry.keep_out_zone = policy::ProxemicZone::kSocial;
  o.policy.geometry.zones.social_m = 3.0;
  o.policy.geometry.max_expansions = 5000000;
  o.policy.warn_text = "Attention, \"please\" \xc3\xa9 \\ care.";
  o.decision_period_s = 0.5;
  o.occupancy.resolution_m = 0.1;
  o.unknown_is_obstacle = true;
  o.lenient = true;
  o.track_in_saved_map = false;
  o.smooth_body_beliefs = true;
  ImageSkeletons::Options image;
  image.network.model_path = "models/pose.pb";
  image.network.decoder.min_parts = 5;
  image.max_rate_hz = std::numeric_limits<double>::infinity();
  o.image = image;
  return o;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The ParseError of loading `text` on top of WithTourPath(); fails the test
// if the text loads.
ParseError Refusal(const std::string& text) {
  try {
    ParsePipelineOptions(text, "robot.json", WithTourPath());
  } catch (const ParseError& e) {
    return e;
  }
  ADD_FAILURE() << "loaded: " << text;
  return ParseError("", 0, "", "");
}

// Every byte of the options is some listed field's (or the one left out):
// a field added to a struct must be added to its list too.
TEST(OptionsFile, TheFieldListsCoverTheStructs) {
  std::string gaps;
  for (const std::string& gap : internal::OptionFieldGaps()) gaps += gap + "\n";
  EXPECT_EQ(gaps, "");
}

TEST(OptionsFile, DefaultsRoundTripByteIdentical) {
  const std::string path = testing::TempDir() + "/options_defaults.json";
  WritePipelineOptions(path, WithTourPath());
  const std::string written = ReadText(path);
  EXPECT_EQ(written, PipelineOptionsToJson(WithTourPath()));
  EXPECT_EQ(PipelineOptionsToJson(LoadPipelineOptions(path)), written);
  // Loaded on top of other options, the full file sets every field.
  EXPECT_EQ(PipelineOptionsToJson(LoadPipelineOptions(path, ManyChanged())), written);
}

TEST(OptionsFile, ChangedOptionsRoundTripByteIdentical) {
  const Options changed = ManyChanged();
  const std::string path = testing::TempDir() + "/options_changed.json";
  WritePipelineOptions(path, changed);
  const std::string written = ReadText(path);
  ASSERT_NE(written, PipelineOptionsToJson(WithTourPath()));
  const Options loaded = LoadPipelineOptions(path);
  EXPECT_EQ(PipelineOptionsToJson(loaded), written);
  // The values themselves, not only their text.
  EXPECT_EQ(loaded.slammot.tracker, estimation::Slammot::Options::Tracker::kKalman);
  EXPECT_EQ(loaded.slammot.mapper.max_voxels, 123456u);
  EXPECT_EQ(loaded.slammot.detector.torso_confidence, 0.1 + 0.2);
  EXPECT_EQ(loaded.slammot.smoother.window_s, std::numeric_limits<double>::infinity());
  ASSERT_TRUE(loaded.slammot.initial_pose.has_value());
  EXPECT_EQ(*loaded.slammot.initial_pose, *changed.slammot.initial_pose);
  EXPECT_EQ(loaded.map, changed.map);
  EXPECT_EQ(loaded.policy.geometry.footprint_polygon, changed.policy.geometry.footprint_polygon);
  EXPECT_EQ(loaded.policy.geometry.keep_out_zone, policy::ProxemicZone::kSocial);
  EXPECT_EQ(loaded.policy.warn_text, changed.policy.warn_text);
  ASSERT_TRUE(loaded.image.has_value());
  EXPECT_EQ(loaded.image->network.model_path, "models/pose.pb");
  EXPECT_EQ(loaded.image->network.decoder.min_parts, 5);
  EXPECT_EQ(loaded.tour_path_m, changed.tour_path_m);
  // The bools (the layout check cannot see a bool in another's padding).
  EXPECT_FALSE(loaded.behavior.hand_features);
  EXPECT_TRUE(loaded.behavior.keep_history);
  EXPECT_TRUE(loaded.unknown_is_obstacle);
  EXPECT_TRUE(loaded.lenient);
  EXPECT_FALSE(loaded.track_in_saved_map);
  EXPECT_TRUE(loaded.smooth_body_beliefs);
  // Enums by name, infinity as "inf", optionals as values.
  EXPECT_NE(written.find("\"tracker\": \"kalman\""), std::string::npos) << written;
  EXPECT_NE(written.find("\"window_s\": \"inf\""), std::string::npos);
  EXPECT_NE(written.find("\"initial_pose\": ["), std::string::npos);
}

TEST(OptionsFile, AFileChangesWhatItNamesOnly) {
  const Options base = ManyChanged();
  const Options loaded = ParsePipelineOptions(
      "{\"slammot\": {\"tracking\": {\"confirm_hits\": 9}}, \"image\": null}", "f.json", base);
  Options expected = base;
  expected.slammot.tracking.confirm_hits = 9;
  expected.image.reset();
  EXPECT_EQ(PipelineOptionsToJson(loaded), PipelineOptionsToJson(expected));
  EXPECT_EQ(PipelineOptionsToJson(ParsePipelineOptions("{}", "f.json", base)),
            PipelineOptionsToJson(base));
  // An optional struct given where the base has none starts from its defaults.
  const Options with_image = ParsePipelineOptions(
      "{\"image\": {\"network\": {\"model_path\": \"m.pb\"}}}", "f.json", WithTourPath());
  ASSERT_TRUE(with_image.image.has_value());
  EXPECT_EQ(with_image.image->network.model_path, "m.pb");
  EXPECT_EQ(with_image.image->max_rate_hz, ImageSkeletons::Options().max_rate_hz);
  // An optional pose unset by null.
  EXPECT_FALSE(ParsePipelineOptions("{\"slammot\": {\"initial_pose\": null}}", "f.json", base)
                   .slammot.initial_pose.has_value());
}

// examples/tour_guide/options.json loads and sets what it names.
TEST(OptionsFile, TheTourGuidesExampleFileLoads) {
  const Options o = LoadPipelineOptions(BCM_EXAMPLE_OPTIONS, WithTourPath());
  EXPECT_EQ(o.decision_period_s, 0.5);
  EXPECT_EQ(o.slammot.tracking.confirm_hits, 5);
  EXPECT_EQ(o.policy.geometry.keep_out_zone, policy::ProxemicZone::kSocial);
  EXPECT_EQ(o.map, WithTourPath().map);
}

TEST(OptionsFile, UnknownKeyNamesThePathTheLineAndTheKnownKeys) {
  const ParseError e =
      Refusal("{\n  \"slammot\": {\n    \"trackng\": {\"confirm_hits\": 3}\n  }\n}");
  EXPECT_EQ(e.path(), "robot.json");
  EXPECT_EQ(e.field(), "slammot.trackng");
  EXPECT_EQ(e.line(), 3u);
  EXPECT_NE(e.message().find("unknown key 'trackng'"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("tracking"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("initial_pose"), std::string::npos) << e.what();
  // At the top level, and deeper.
  EXPECT_EQ(Refusal("{\"decision_period\": 1}").field(), "decision_period");
  const ParseError deep = Refusal("{\"slammot\": {\"slam\": {\"graph\": {\n\"loss\": \"none\"}}}}");
  EXPECT_EQ(deep.field(), "slammot.slam.graph.loss");
  EXPECT_EQ(deep.line(), 2u);
  EXPECT_NE(deep.message().find("loop_closure_loss"), std::string::npos);
  // The field left out is refused as unknown (it would have no effect).
  EXPECT_EQ(Refusal("{\"slammot\": {\"kalman\": {\"manager\": {}}}}").field(),
            "slammot.kalman.manager");
}

TEST(OptionsFile, WrongTypesNameThePathTheLineTheValueAndTheRule) {
  const ParseError number = Refusal("{\n\"map\": {\n\"width_m\": \"wide\"}}");
  EXPECT_EQ(number.field(), "map.width_m");
  EXPECT_EQ(number.line(), 3u);
  EXPECT_NE(number.message().find("expected a number, got string \"wide\""), std::string::npos)
      << number.what();
  EXPECT_NE(std::string(number.what()).find("robot.json:3: field 'map.width_m'"),
            std::string::npos);
  EXPECT_EQ(Refusal("{\"slammot\": {\"tracking\": {\"confirm_hits\": 2.5}}}").field(),
            "slammot.tracking.confirm_hits");
  EXPECT_EQ(Refusal("{\"lenient\": 1}").field(), "lenient");
  EXPECT_EQ(Refusal("{\"slammot\": {\"mapper\": {\"max_voxels\": -4}}}").field(),
            "slammot.mapper.max_voxels");
  EXPECT_EQ(Refusal("{\"policy\": []}").field(), "policy");
  const ParseError point = Refusal("{\"tour_path_m\": [[1, 1],\n [2]]}");
  EXPECT_EQ(point.field(), "tour_path_m[1]");
  EXPECT_EQ(point.line(), 2u);
  EXPECT_NE(point.message().find("array of 2 numbers"), std::string::npos) << point.what();
  const ParseError pose = Refusal("{\"slammot\": {\"initial_pose\": [1, 2, true]}}");
  EXPECT_EQ(pose.field(), "slammot.initial_pose[2]");
  EXPECT_EQ(Refusal("[1, 2]").field(), "");
}

TEST(OptionsFile, NonFiniteNumbersAreRefusedWhereInfinityIsNoValue) {
  const ParseError huge = Refusal("{\n\"decision_period_s\": 1e999}");
  EXPECT_EQ(huge.field(), "decision_period_s");
  EXPECT_EQ(huge.line(), 2u);
  EXPECT_NE(huge.message().find("not a finite number"), std::string::npos) << huge.what();
  // "inf" only where the field allows infinity.
  EXPECT_EQ(Refusal("{\"decision_period_s\": \"inf\"}").field(), "decision_period_s");
  EXPECT_EQ(ParsePipelineOptions("{\"map\": {\"half_life_s\": \"inf\"}}", "f", ManyChanged())
                .map.half_life_s,
            std::numeric_limits<double>::infinity());
  const ParseError word = Refusal("{\"map\": {\"half_life_s\": \"forever\"}}");
  EXPECT_EQ(word.field(), "map.half_life_s");
  EXPECT_NE(word.message().find("\"inf\""), std::string::npos) << word.what();
}

TEST(OptionsFile, EnumNamesOutsideTheEnumAreRefusedListingTheNames) {
  const ParseError e = Refusal("{\"slammot\": {\n\"mode\": \"offline\"}}");
  EXPECT_EQ(e.field(), "slammot.mode");
  EXPECT_EQ(e.line(), 2u);
  EXPECT_NE(e.message().find("\"offline\""), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("known: online, batch"), std::string::npos) << e.what();
  EXPECT_EQ(Refusal("{\"policy\": {\"geometry\": {\"keep_out_zone\": 1}}}").field(),
            "policy.geometry.keep_out_zone");
}

TEST(OptionsFile, SyntaxErrorsAndRepeatedKeysNameTheLine) {
  const ParseError syntax = Refusal("{\n\"map\": {\n\"width_m\": 3,,\n}}");
  EXPECT_EQ(syntax.line(), 3u);
  EXPECT_NE(syntax.message().find("JSON syntax error"), std::string::npos) << syntax.what();
  const ParseError repeated =
      Refusal("{\n\"map\": {\n  \"width_m\": 3,\n  \"height_m\": 3,\n  \"width_m\": 4}}");
  EXPECT_EQ(repeated.field(), "map.width_m");
  EXPECT_EQ(repeated.line(), 5u);
  EXPECT_NE(repeated.message().find("duplicate key 'width_m'"), std::string::npos)
      << repeated.what();
}

TEST(OptionsFile, InvalidOptionsAreRefusedWithIsValidsMessage) {
  const ParseError e = Refusal("{\"decision_period_s\": -1}");
  EXPECT_EQ(e.line(), 0u);
  EXPECT_NE(e.message().find("decision_period_s"), std::string::npos) << e.what();
  std::string why;
  Options bad = WithTourPath();
  bad.decision_period_s = -1;
  ASSERT_FALSE(bad.IsValid(&why));
  EXPECT_NE(e.message().find(why), std::string::npos) << e.what();
  // The bare defaults have no tour path.
  const std::string path = testing::WriteTempFile("options_bare.json", "{}");
  try {
    LoadPipelineOptions(path);
    ADD_FAILURE() << "loaded the defaults without a tour path";
  } catch (const ParseError& p) {
    EXPECT_NE(p.message().find("tour_path_m"), std::string::npos) << p.what();
    EXPECT_EQ(p.path(), path);
  }
}

TEST(OptionsFile, AMissingFileIsAnIoError) {
  EXPECT_THROW(LoadPipelineOptions(testing::TempDir() + "/no_such_options.json"), IoError);
  EXPECT_THROW(LoadPipelineOptions(testing::TempDir()), IoError);
}

TEST(OptionsFile, WritingReplacesTheFileWhole) {
  const std::string dir = testing::TempDir() + "/options_write";
  fs::create_directories(dir);
  const std::string path = dir + "/options.json";
  WritePipelineOptions(path, ManyChanged());
  WritePipelineOptions(path, WithTourPath());
  EXPECT_EQ(ReadText(path), PipelineOptionsToJson(WithTourPath()));
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) files += entry.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 1u);  // no temporary file left beside it
  EXPECT_THROW(WritePipelineOptions(dir + "/no_such_dir/options.json", WithTourPath()), IoError);
}

}  // namespace
}  // namespace bcm::pipeline

// The pipeline's lasting state (pipeline.h, "Persistence"): saved, loaded
// by a pipeline that relocalises in the saved map from another start, the
// cognitive map learnt applying again; a damaged, incomplete or foreign
// state refused naming what is wrong; an interrupted save leaving the
// previous one whole; the wrong building refused, not guessed; the learnt
// hand library saved and loaded with the rest.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/pipeline/pipeline.h"
#include "bcm/simulation/scenario.h"

#include "pipeline_testing.h"
#include "testing/simulated_log.h"
#include "testing/test_data.h"

namespace bcm::pipeline {
namespace {

namespace est = bcm::estimation;
namespace fs = std::filesystem;
namespace sim = bcm::simulation;
using testing::SimulatedLog;

perception::BodyModel Model() { return testing::RandomBodyModel(); }

// The exhibition without visitors, the robot starting at `start`.
SimulatedLog Room(double duration_s, const std::optional<est::Pose2>& start, int seed) {
  sim::Scenario s = sim::BuiltinExhibitionScenario();
  s.duration_s = duration_s;
  s.arrivals.rate_per_min = 0.0;
  s.scripted.clear();
  s.replays.clear();
  if (start) s.robot.start = *start;
  return testing::SimulateScenario(s, seed, "pipeline_state_test");
}

Pipeline::Options OptionsFor(const SimulatedLog& log) {
  Pipeline::Options o = testing::OptionsForWorld(log, 1e9);
  return o;
}

void Feed(const SimulatedLog& log, Pipeline* p) {
  for (const est::LogRecord& r : log.records) {
    if (!std::holds_alternative<est::GroundTruthRecord>(r)) (void)p->Add(r);
  }
  p->Flush();
}

// The first run, from the robot's post, saved to a fresh folder.
const std::string& SavedState() {
  static const std::string dir = [] {
    // Kept for the whole test program (TempDir() is per test).
    const std::string d =
        (fs::temp_directory_path() / ("bcm_pipeline_state_" + std::to_string(::getpid()))).string();
    fs::remove_all(d);
    const SimulatedLog first = Room(40.0, std::nullopt, 2);
    Pipeline::Options o = OptionsFor(first);
    o.slammot.initial_pose = first.start;
    Pipeline p(first.header, o, Model());
    Feed(first, &p);
    p.SaveState(d);
    return d;
  }();
  return dir;
}

// The second run, from another pose, on the saved state: its snapshots.
std::vector<Snapshot> RunFromSavedState(const SimulatedLog& second, Pipeline* p) {
  std::vector<Snapshot> snaps;
  for (const est::LogRecord& r : second.records) {
    if (std::holds_alternative<est::GroundTruthRecord>(r)) continue;
    (void)p->Add(r);
    for (Snapshot& s : p->TakeSnapshots()) snaps.push_back(std::move(s));
  }
  p->Flush();
  return snaps;
}

// The largest position error of the snapshots' robot against the truth.
double WorstError(const SimulatedLog& log, const std::vector<Snapshot>& snaps) {
  double worst = 0.0;
  for (const Snapshot& s : snaps) {
    const auto it = log.truth.find(s.t_s);
    if (it == log.truth.end()) return 1e9;
    worst = std::max(worst, (it->second.inverse() * s.T_map_robot).translation().norm());
  }
  return worst;
}

TEST(PipelineState, ARestartFromAnotherPoseRelocalisesInTheSavedFrame) {
  const SimulatedLog second = Room(15.0, est::Pose2(2.3, 3.0, 0.0), 5);
  Pipeline p(second.header, OptionsFor(second), Model(), SavedState());
  EXPECT_FALSE(p.localised());
  EXPECT_THROW(p.CurrentRobotPose(), InputError);
  EXPECT_NE(p.summary().map_frame.find("saved map"), std::string::npos);
  const std::vector<Snapshot> snaps = RunFromSavedState(second, &p);
  // The frame is the first run's (the world's): every decision step's
  // estimate is near the truth, each new keyframe tied to the saved map.
  ASSERT_GT(snaps.size(), 10u);
  for (const Snapshot& s : snaps) {
    const auto it = second.truth.find(s.t_s);
    ASSERT_NE(it, second.truth.end()) << s.t_s;
    const est::Pose2 e = it->second.inverse() * s.T_map_robot;
    EXPECT_LT(e.translation().norm(), 0.05) << s.t_s;
    EXPECT_LT(std::abs(e.theta()), 1.0 * M_PI / 180) << s.t_s;
  }
  ASSERT_TRUE(p.localised()) << p.summary().last_refusal;
  const est::LaserSlamSummary& graph = p.slammot().PoseGraphSummary();
  EXPECT_GT(graph.prior_map_matches, graph.keyframes / 2) << graph.BriefReport();
  const Pipeline::Summary& sum = p.summary();
  ASSERT_TRUE(sum.relocalized_s.has_value());
  EXPECT_LT(*sum.relocalized_s, 5.0);  // within the first seconds of driving
  EXPECT_GT(sum.relocalizations_tried, 0u);
  // The static map is the saved one and the new keyframes.
  std::ifstream state(SavedState() + "/state.txt");
  std::string line;
  std::size_t saved = 0;
  while (std::getline(state, line)) {
    if (line.rfind("keyframes ", 0) == 0) saved = std::stoul(line.substr(10));
  }
  ASSERT_GT(saved, 0u);
  EXPECT_GT(p.StaticMap().keyframes.size(), saved);
}

TEST(PipelineState, TrackingInTheSavedMapHoldsTheRestartCloserThanItsStartAlone) {
  const SimulatedLog second = Room(15.0, est::Pose2(2.3, 3.0, 0.0), 5);
  Pipeline tied(second.header, OptionsFor(second), Model(), SavedState());
  Pipeline::Options o = OptionsFor(second);
  o.track_in_saved_map = false;
  Pipeline alone(second.header, o, Model(), SavedState());
  const double e_tied = WorstError(second, RunFromSavedState(second, &tied));
  const double e_alone = WorstError(second, RunFromSavedState(second, &alone));
  // Measured: 3.0 cm tied, 5.5 cm with the start as the only tie.
  EXPECT_LT(e_tied, 0.04);
  EXPECT_LT(e_tied, e_alone);
  EXPECT_EQ(alone.slammot().PoseGraphSummary().prior_map_matches, 0u);
}

TEST(PipelineState, TheSavedCognitiveMapIsTheOneLoaded) {
  const SimulatedLog first = Room(20.0, std::nullopt, 3);
  Pipeline::Options o = OptionsFor(first);
  o.slammot.initial_pose = first.start;
  o.learn_until_s = 1e9;
  Pipeline p(first.header, o, Model());
  Feed(first, &p);
  const std::string dir = ::bcm::testing::TempDir() + "/pipeline_state_cognitive";
  fs::remove_all(dir);
  p.SaveState(dir);
  Pipeline q(first.header, OptionsFor(first), Model(), dir);
  EXPECT_TRUE(q.cognitive_map() == p.cognitive_map());
  // A second save replaces the first's files; the state names the new ones.
  p.SaveState(dir);
  std::size_t maps = 0;
  for (const auto& e : fs::directory_iterator(dir)) maps += e.path().extension() == ".bcmslam";
  EXPECT_EQ(maps, 1u);
}

TEST(PipelineState, AnInterruptedSaveLeavesThePreviousOneWhole) {
  const std::string dir = ::bcm::testing::TempDir() + "/pipeline_state_interrupted";
  fs::remove_all(dir);
  fs::copy(SavedState(), dir, fs::copy_options::recursive);
  // A save that died after writing its map file, before the state file.
  std::ofstream(dir + "/static_map.99-99-99.bcmslam") << "half a map";
  const SimulatedLog second = Room(5.0, std::nullopt, 5);
  EXPECT_NO_THROW(Pipeline(second.header, OptionsFor(second), Model(), dir));
}

void ExpectRefused(const std::string& dir,
                   const Pipeline::Options& options,
                   const std::string& needle) {
  static const SimulatedLog log = Room(2.0, std::nullopt, 5);
  try {
    Pipeline p(log.header, options, Model(), dir);
    ADD_FAILURE() << "accepted the state in " << dir;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(PipelineState, AMissingDamagedOrForeignStateIsRefusedNamingWhy) {
  static const SimulatedLog log = Room(2.0, std::nullopt, 5);
  const Pipeline::Options o = OptionsFor(log);
  const std::string base = ::bcm::testing::TempDir() + "/pipeline_state_bad";
  fs::remove_all(base);
  fs::create_directories(base);
  ExpectRefused(base + "/nothing", o, "no saved state");

  const std::string unknown = base + "/unknown";
  fs::copy(SavedState(), unknown, fs::copy_options::recursive);
  std::ofstream(unknown + "/state.txt", std::ios::app) << "colour blue\n";
  ExpectRefused(unknown, o, "colour");

  const std::string damaged = base + "/damaged";
  fs::copy(SavedState(), damaged, fs::copy_options::recursive);
  for (const auto& e : fs::directory_iterator(damaged)) {
    if (e.path().extension() == ".bcmslam") fs::resize_file(e.path(), fs::file_size(e.path()) / 2);
  }
  ExpectRefused(damaged, o, ".bcmslam");

  Pipeline::Options other = o;
  other.map.width_m += 1.0;
  ExpectRefused(SavedState(), other, "options.map covers");

  Pipeline::Options posed = o;
  posed.slammot.initial_pose = est::Pose2();
  ExpectRefused(SavedState(), posed, "initial_pose must be unset");
}

TEST(PipelineState, InAnotherBuildingTheRobotRefusesToRelocalise) {
  sim::Scenario building =
      sim::LoadScenario(::bcm::testing::SourcePath("examples/scenarios/building.json"));
  building.duration_s = 12.0;
  building.arrivals.rate_per_min = 0.0;
  building.scripted.clear();
  building.replays.clear();
  const SimulatedLog elsewhere = testing::SimulateScenario(building, 1, "pipeline_state_test");
  Pipeline::Options o = OptionsFor(Room(1.0, std::nullopt, 5));
  Pipeline p(elsewhere.header, o, Model(), SavedState());
  Feed(elsewhere, &p);
  EXPECT_FALSE(p.localised());
  EXPECT_GE(p.summary().relocalizations_refused, 10u);
  EXPECT_EQ(p.summary().relocalizations_refused, p.summary().relocalizations_tried);
  EXPECT_TRUE(p.TakeSnapshots().empty());
  EXPECT_GT(p.summary().records_before_localisation, 100u);
  // The end of such a log: nothing to solve (a regression: Finish used
  // SLAMMOT, which an unlocalised pipeline has not started).
  EXPECT_NO_THROW(p.Finish());
  EXPECT_FALSE(p.localised());
}

// A library of `n` made-up "wave" intervals (features 0-5 present).
perception::HandBehaviorLibrary Library(int n) {
  perception::HandBehaviorLibrary library;
  library.SetDensities(cognition::CognitiveMap::Options::DefaultDensities());
  for (int r = 0; r < n; ++r) {
    perception::LmaInterval interval;
    interval.t_end_s = 1.0 + r;
    for (int f = 0; f < 6; ++f)
      interval.values[f] = Eigen::VectorXd::LinSpaced(5, 0.1 * f, 0.1 * f + 0.05 * (r + 1));
    library.AddRecording("wave", interval);
  }
  return library;
}

// The state of a short run with `library` set, in a fresh folder.
std::string SavedWithLibrary(const std::string& name,
                             const std::optional<perception::HandBehaviorLibrary>& library) {
  static const SimulatedLog log = Room(8.0, std::nullopt, 4);
  Pipeline::Options o = OptionsFor(log);
  o.slammot.initial_pose = log.start;
  Pipeline p(log.header, o, Model());
  if (library) p.SetHandLibrary(*library);
  Feed(log, &p);
  const std::string dir = ::bcm::testing::TempDir() + "/" + name;
  fs::remove_all(dir);
  p.SaveState(dir);
  return dir;
}

std::string StateLine(const std::string& dir, const std::string& key) {
  std::ifstream in(dir + "/state.txt");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + " ", 0) == 0) return line.substr(key.size() + 1);
  }
  return "";
}

TEST(PipelineState, TheHandLibraryIsSavedAndLoadedWithTheState) {
  const perception::HandBehaviorLibrary library = Library(3);
  const std::string dir = SavedWithLibrary("pipeline_state_hand", library);
  const std::string file = StateLine(dir, "hand_library");
  ASSERT_FALSE(file.empty()) << "state.txt names no hand library";
  EXPECT_TRUE(fs::is_regular_file(dir + "/" + file)) << file;
  const SimulatedLog log = Room(2.0, std::nullopt, 5);
  Pipeline q(log.header, OptionsFor(log), Model(), dir);
  ASSERT_TRUE(q.hand_library().has_value());
  EXPECT_EQ(q.hand_library()->ToText(), library.ToText());
  EXPECT_EQ(q.hand_library()->num_recordings(), 3u);
  // A later SetHandLibrary replaces the loaded one.
  q.SetHandLibrary(Library(1));
  EXPECT_EQ(q.hand_library()->num_recordings(), 1u);
  // A state saved without a library loads without one (as the states
  // saved before libraries were).
  EXPECT_EQ(StateLine(SavedState(), "hand_library"), "");
  Pipeline none(log.header, OptionsFor(log), Model(), SavedState());
  EXPECT_FALSE(none.hand_library().has_value());
}

TEST(PipelineState, ADamagedOrMissingHandLibraryIsRefusedNamingTheFile) {
  static const SimulatedLog log = Room(2.0, std::nullopt, 5);
  const Pipeline::Options o = OptionsFor(log);
  const std::string dir = SavedWithLibrary("pipeline_state_hand_bad", Library(2));
  const std::string file = StateLine(dir, "hand_library");
  ASSERT_FALSE(file.empty());
  const std::string damaged = dir + "_damaged";
  fs::remove_all(damaged);
  fs::copy(dir, damaged, fs::copy_options::recursive);
  fs::resize_file(damaged + "/" + file, fs::file_size(damaged + "/" + file) / 2);
  try {
    Pipeline p(log.header, o, Model(), damaged);
    ADD_FAILURE() << "accepted a damaged hand library";
  } catch (const ParseError& e) {
    EXPECT_NE(e.path().find(file), std::string::npos) << e.what();
  }
  const std::string missing = dir + "_missing";
  fs::remove_all(missing);
  fs::copy(dir, missing, fs::copy_options::recursive);
  fs::remove(missing + "/" + file);
  ExpectRefused(missing, o, file);
  // The state names a file in its own folder only.
  const std::string elsewhere = dir + "_elsewhere";
  fs::remove_all(elsewhere);
  fs::copy(dir, elsewhere, fs::copy_options::recursive);
  std::string text;
  {
    std::ifstream in(elsewhere + "/state.txt");
    std::ostringstream os;
    os << in.rdbuf();
    text = os.str();
  }
  const std::size_t at = text.find("hand_library " + file);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 13 + file.size(), "hand_library ../" + file);
  std::ofstream(elsewhere + "/state.txt") << text;
  ExpectRefused(elsewhere, o, "not a file name in the state folder");
}

TEST(PipelineState, ANewSaveReplacesTheOldLibraryFile) {
  static const SimulatedLog log = Room(6.0, std::nullopt, 4);
  Pipeline::Options o = OptionsFor(log);
  o.slammot.initial_pose = log.start;
  Pipeline p(log.header, o, Model());
  p.SetHandLibrary(Library(2));
  const std::string dir = ::bcm::testing::TempDir() + "/pipeline_state_hand_again";
  fs::remove_all(dir);
  for (std::size_t i = 0; i < log.records.size(); ++i) {
    const est::LogRecord& r = log.records[i];
    if (std::holds_alternative<est::GroundTruthRecord>(r)) continue;
    (void)p.Add(r);
    if (i == log.records.size() / 2) {
      p.Flush();
      p.SaveState(dir);
    }
  }
  p.Flush();
  const std::string first = StateLine(dir, "hand_library");
  p.SetHandLibrary(Library(4));
  p.SaveState(dir);
  const std::string second = StateLine(dir, "hand_library");
  ASSERT_NE(first, second);
  EXPECT_FALSE(fs::exists(dir + "/" + first));
  std::size_t libraries = 0;
  for (const auto& e : fs::directory_iterator(dir)) libraries += e.path().extension() == ".bcmlib";
  EXPECT_EQ(libraries, 1u);
  EXPECT_EQ(perception::HandBehaviorLibrary::Load(dir + "/" + second).num_recordings(), 4u);
}

TEST(PipelineState, NothingToSaveOrAFolderThatCannotBeMadeIsRefused) {
  static const SimulatedLog log = Room(2.0, std::nullopt, 5);
  Pipeline::Options o = OptionsFor(log);
  o.slammot.initial_pose = log.start;
  Pipeline p(log.header, o, Model());
  const std::string dir = ::bcm::testing::TempDir() + "/pipeline_state_none";
  EXPECT_THROW(p.StaticMap(), InputError);  // no scan step yet
  EXPECT_THROW(p.SaveState(dir), InputError);
  EXPECT_FALSE(fs::exists(dir));
  Feed(log, &p);
  const std::string file = ::bcm::testing::TempDir() + "/a_file";
  std::ofstream(file) << "x";
  EXPECT_THROW(p.SaveState(file + "/state"), IoError);
  p.SaveState(dir);
  EXPECT_TRUE(fs::exists(dir + "/state.txt"));
  // Slammot's live pose-graph summary needs the pose graph.
  est::Slammot::Options voxel;
  voxel.static_map = est::Slammot::Options::StaticMap::kVoxelMap;
  EXPECT_THROW(est::Slammot(log.header, voxel).PoseGraphSummary(), InputError);
}

}  // namespace
}  // namespace bcm::pipeline

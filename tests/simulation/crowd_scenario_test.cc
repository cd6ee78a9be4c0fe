// The crowd benchmark's scenario (BuiltinCrowdScenario) on the shared
// ETH/UCY sequences and on small synthetic obsmat files: valid scenarios,
// a collision-free patrol, structures away from every walked path, the
// observability rule of people_gt (range, field of view, occlusion), the
// sensor clocks, long logs by replaying the file again, bad input; and
// `bcm simulate --builtin crowd` end to end.
#include "bcm/simulation/crowd_scenario.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/simulation/geometry.h"
#include "bcm/simulation/simulator.h"

#include "testing/run_tool.h"
#include "testing/test_data.h"

namespace bcm::simulation {
namespace {

using Eigen::Vector2d;
using estimation::GroundTruthRecord;
using estimation::LogRecord;
using estimation::Pose2;

const char* const kSequences[] = {"ETH/seq_eth", "ETH/seq_hotel", "UCY/zara01"};

std::string Obsmat(const std::string& sequence) {
  return bcm::testing::SharedData("people/eth_ucy/" + sequence + "/obsmat.txt");
}

// Distance from p to a polygon's boundary.
double DistanceToPolygon(const Vector2d& p, const std::vector<Vector2d>& polygon) {
  double d = 1e300;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    d = std::min(d, DistanceToSegment(p, polygon[i], polygon[(i + 1) % polygon.size()]));
  }
  return d;
}

// An obsmat.txt of people standing still at `positions` over frames 0, 10,
// ..., 10 * (frames - 1) (2.5 Hz: 0.4 s apart).
std::string StandingPeopleFile(const std::string& name,
                               const std::vector<Vector2d>& positions,
                               int frames) {
  std::ostringstream text;
  for (int f = 0; f < frames; ++f) {
    for (std::size_t i = 0; i < positions.size(); ++i) {
      text << 10 * f << " " << i + 1 << " " << positions[i].x() << " 0 " << positions[i].y()
           << " 0 0 0\n";
    }
  }
  return bcm::testing::WriteTempFile(name, text.str());
}

TEST(CrowdOptions, DefaultsAreValidAndEachBadFieldIsRejected) {
  std::string why;
  EXPECT_TRUE(CrowdOptions{}.IsValid(&why)) << why;
  auto rejected = [](void (*change)(CrowdOptions&), const std::string& field) {
    CrowdOptions o;
    change(o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
    try {
      BuiltinCrowdScenario(Obsmat("UCY/zara01"), o);
      ADD_FAILURE() << field << " accepted";
    } catch (const InputError& e) {
      ADD_FAILURE() << "InputError instead of the options' error: " << e.what();
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind("CrowdOptions: " + field, 0), 0u) << e.what();
    }
  };
  rejected([](CrowdOptions& o) { o.min_area_size_m = 1.0; }, "min_area_size_m");
  rejected([](CrowdOptions& o) { o.wall_margin_m = 0.1; }, "wall_margin_m");
  rejected([](CrowdOptions& o) { o.wall_margin_m = std::nan(""); }, "wall_margin_m");
  rejected([](CrowdOptions& o) { o.grid_cell_m = 0.0; }, "grid_cell_m");
  rejected([](CrowdOptions& o) { o.structure_clearance_m = -0.1; }, "structure_clearance_m");
  rejected([](CrowdOptions& o) { o.num_structures = -1; }, "num_structures");
  rejected([](CrowdOptions& o) { o.route_score_tolerance = -0.01; }, "route_score_tolerance");
  rejected([](CrowdOptions& o) { o.robot_speed_mps = 0.0; }, "robot_speed_mps");
  rejected([](CrowdOptions& o) { o.laser_range_m = 1.0; }, "laser_range_m");
  rejected([](CrowdOptions& o) { o.loops = 0; }, "loops");
  rejected([](CrowdOptions& o) { o.density = 0; }, "density");
  rejected([](CrowdOptions& o) { o.density = 21; }, "density");
}

TEST(BuiltinCrowdScenario, SharedSequencesGiveValidWorldsWithAFreePatrolAndFreeStructures) {
  for (const char* sequence : kSequences) {
    SCOPED_TRACE(sequence);
    const CrowdOptions options;
    CrowdLayout layout;
    const Scenario s = BuiltinCrowdScenario(Obsmat(sequence), options, &layout);
    EXPECT_NO_THROW(s.Validate());
    const World& w = s.world;
    const double radius = s.robot.options.radius_m;
    // The patrol: a closed loop, every segment free at the robot's radius,
    // inside the people's area, at the patrol speed.
    ASSERT_GE(s.robot.route.size(), 4u);
    EXPECT_EQ(s.robot.route.front(), s.robot.route.back());
    EXPECT_TRUE(s.robot.loop);
    EXPECT_DOUBLE_EQ(s.robot.options.max_v_mps, options.robot_speed_mps);
    for (std::size_t i = 0; i + 1 < s.robot.route.size(); ++i) {
      EXPECT_TRUE(w.IsSegmentFree(s.robot.route[i], s.robot.route[i + 1], radius)) << i;
      EXPECT_TRUE((s.robot.route[i].array() >= layout.area_min.array()).all());
      EXPECT_TRUE((s.robot.route[i].array() <= layout.area_max.array()).all());
    }
    ASSERT_TRUE(s.robot.start.has_value());
    EXPECT_TRUE(w.IsFree(s.robot.start->translation(), radius));
    // Structures for the laser, each kept from every walked path (samples
    // and the straight segments between them, checked every 5 cm).
    EXPECT_GE(layout.structures_placed, 4);
    EXPECT_EQ(static_cast<int>(w.objects.size()), layout.structures_placed);
    for (const WorldObject& object : w.objects) {  // each within the laser's reach of the patrol
      Vector2d centre = Vector2d::Zero();
      for (const Vector2d& p : object.polygon) centre += p / object.polygon.size();
      double d = 1e300;
      for (std::size_t i = 0; i + 1 < s.robot.route.size(); ++i) {
        d = std::min(d, DistanceToSegment(centre, s.robot.route[i], s.robot.route[i + 1]));
      }
      EXPECT_LE(d, 0.75 * options.laser_range_m) << object.name;
      EXPECT_GE(d, radius + options.structure_clearance_m) << object.name;
    }
    std::size_t samples = 0;
    for (const Trajectory& person : layout.data.people) {
      for (std::size_t i = 0; i < person.samples.size(); ++i) {
        const Vector2d a = person.samples[i].p;
        const Vector2d b = i + 1 < person.samples.size() ? person.samples[i + 1].p : a;
        const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.05)));
        for (int k = 0; k <= n; ++k) {
          const Vector2d p = a + (b - a) * (double(k) / n);
          ASSERT_TRUE(w.IsFree(p, 0.0)) << "person " << person.id << " at " << p.transpose();
          for (const WorldObject& object : w.objects) {
            ASSERT_FALSE(PolygonContains(object.polygon, p)) << object.name;
            ASSERT_GE(DistanceToPolygon(p, object.polygon), options.structure_clearance_m)
                << object.name << ", person " << person.id << " at " << p.transpose();
          }
        }
        ++samples;
      }
    }
    EXPECT_EQ(samples, layout.data.rows);
    // Sensors, people, duration.
    ASSERT_TRUE(s.laser.has_value());
    ASSERT_TRUE(s.camera.has_value());
    EXPECT_DOUBLE_EQ(s.laser->setup.range_max_m, options.laser_range_m);
    EXPECT_EQ(s.laser->setup.num_beams, 361);
    ASSERT_EQ(s.replays.size(), 1u);
    EXPECT_EQ(s.replays[0].path, Obsmat(sequence));
    EXPECT_DOUBLE_EQ(s.duration_s, layout.data.duration_s());
    EXPECT_EQ(s.arrivals.rate_per_min, 0.0);
    EXPECT_TRUE(s.scripted.empty());
    EXPECT_GE(layout.route_standing_people, 0.0);
    EXPECT_LT(layout.route_standing_people, 0.1);  // nobody stands in its way for long
    EXPECT_GT(layout.route_people_ahead, 0.5);     // people walk by
    // Deterministic: the same file gives the same scenario.
    EXPECT_EQ(BuiltinCrowdScenario(Obsmat(sequence)), s);
  }
}

// A person standing for 100 s where the widest loop would pass: the patrol
// goes round elsewhere, and the standing person scores every loop near it.
TEST(BuiltinCrowdScenario, ThePatrolAvoidsWherePeopleStand) {
  std::ostringstream text;
  for (int f = 0; f <= 250; ++f) {             // 100 s at 2.5 Hz
    const double a = std::min(1.0, f / 70.0);  // person 1 walks the diagonal in 28 s
    if (f <= 70) text << 10 * f << " 1 " << 20 * a << " 0 " << 20 * a << " 0 0 0\n";
    text << 10 * f << " 2 3 0 10 0 0 0\n";  // person 2 stands at (3, 10)
  }
  const std::string path = bcm::testing::WriteTempFile("standing.txt", text.str());
  CrowdLayout layout;
  const Scenario s = BuiltinCrowdScenario(path, {}, &layout);
  double d = 1e300;
  for (std::size_t i = 0; i + 1 < s.robot.route.size(); ++i) {
    d = std::min(d, DistanceToSegment({3.0, 10.0}, s.robot.route[i], s.robot.route[i + 1]));
  }
  EXPECT_GT(d, 1.0);  // outside radius 0.25 + stop distance 0.6 (+ the grid's cell)
  EXPECT_LT(layout.route_standing_people, 0.02);
  // Without the walker's area the widest loop (15 % inset: x = 3) would
  // pass through person 2; any tolerance still avoids it.
  CrowdOptions options;
  options.route_score_tolerance = 0.0;
  CrowdLayout best;
  BuiltinCrowdScenario(path, options, &best);
  EXPECT_LE(best.route_standing_people, layout.route_standing_people);
}

TEST(BuiltinCrowdScenario, TwoOfTheSequencesLastTenMinutesAndLoopsMakeAnyLogLonger) {
  EXPECT_GT(BuiltinCrowdScenario(Obsmat("ETH/seq_eth")).duration_s, 600.0);    // 773.4 s
  EXPECT_GT(BuiltinCrowdScenario(Obsmat("ETH/seq_hotel")).duration_s, 600.0);  // 722.4 s
  CrowdLayout layout;
  const Scenario once = BuiltinCrowdScenario(Obsmat("UCY/zara01"), {}, &layout);
  EXPECT_LT(once.duration_s, 600.0);  // 360.4 s
  CrowdOptions options;
  options.loops = 2;
  const Scenario twice = BuiltinCrowdScenario(Obsmat("UCY/zara01"), options);
  EXPECT_GT(twice.duration_s, 600.0);
  EXPECT_DOUBLE_EQ(twice.duration_s, 2 * layout.span_s + 0.4);
  ASSERT_EQ(twice.replays.size(), 2u);
  int max_id = 0;
  for (const Trajectory& person : layout.data.people) max_id = std::max(max_id, person.id);
  EXPECT_EQ(twice.replays[1].time_offset_s, layout.span_s + 0.4);
  EXPECT_EQ(twice.replays[1].id_offset, max_id + 1);
  EXPECT_EQ(twice.world, once.world);  // the same place
}

TEST(BuiltinCrowdScenario, LoopsReplayTheFileAgainWithNewIdsAfterTheFirstCopy) {
  // Two people over 2 s (frames 0..50); three copies.
  const std::string path = StandingPeopleFile("two.txt", {{0.0, 0.0}, {3.0, 1.0}}, 6);
  CrowdOptions options;
  options.loops = 3;
  const Scenario s = BuiltinCrowdScenario(path, options);
  EXPECT_DOUBLE_EQ(s.duration_s, 3 * 2.0 + 2 * 0.4);
  Simulator sim({}, s, 1);
  std::map<int, std::pair<double, double>> present;  // id -> first, last ground-truth time
  sim.Run([&](const LogRecord& r) {
    if (const auto* g = std::get_if<GroundTruthRecord>(&r)) {
      for (const auto& p : g->people) {
        auto [it, inserted] = present.try_emplace(p.id, g->t, g->t);
        it->second.second = g->t;
      }
    }
  });
  ASSERT_EQ(present.size(), 6u);  // ids 1, 2; 4, 5; 7, 8 (offsets of 3 = largest id + 1)
  for (int copy = 0; copy < 3; ++copy) {
    for (int person = 1; person <= 2; ++person) {
      const int id = person + copy * 3;
      ASSERT_TRUE(present.count(id)) << id;
      EXPECT_NEAR(present[id].first, copy * 2.4, 1e-9) << id;
      // Visitor::Replay compares t - offset with the trajectory's end in
      // floating point, so a shifted copy may end one ground-truth period
      // (0.1 s) early (4.4 - 2.4 > 2.0 by one ulp).
      EXPECT_NEAR(present[id].second, copy * 2.4 + 2.0, copy == 0 ? 1e-9 : 0.1 + 1e-9) << id;
    }
  }
}

TEST(BuiltinCrowdScenario, DensityReplaysTimeShiftedCopiesAtOnceAndWrapsThem) {
  // Two people standing over 2 s (frames 0..50); density 4: copies shifted
  // by 0, 0.5, 1.0, 1.5 s, each copy's tail replayed again at the start.
  const std::string path = StandingPeopleFile("dense.txt", {{0.0, 0.0}, {3.0, 1.0}}, 6);
  CrowdOptions options;
  options.density = 4;
  const Scenario s = BuiltinCrowdScenario(path, options);
  EXPECT_DOUBLE_EQ(s.duration_s, 2.0);  // unchanged by the density
  ASSERT_EQ(s.replays.size(), 7u);      // 4 copies + 3 wrapped tails
  Simulator sim({}, s, 1);
  std::map<int, std::pair<double, double>> present;  // id -> first, last ground-truth time
  std::size_t most = 0;
  sim.Run([&](const LogRecord& r) {
    if (const auto* g = std::get_if<GroundTruthRecord>(&r)) {
      most = std::max(most, g->people.size());
      for (const auto& p : g->people) {
        auto [it, inserted] = present.try_emplace(p.id, g->t, g->t);
        it->second.second = g->t;
      }
    }
  });
  // Every copy's two people (ids + r x 3 for replay r), all of them present
  // at once somewhere: 4 x 2 people (copy j from j / 2 s on, its wrapped
  // tail until j / 2 s - 0.4 s).
  EXPECT_EQ(most, 8u);
  for (int j = 0; j < 4; ++j) {
    for (int person = 1; person <= 2; ++person) {
      const int id = person + j * 3;
      ASSERT_TRUE(present.count(id)) << id;
      EXPECT_NEAR(present[id].first, j * 0.5, 0.1 + 1e-9) << id;
      EXPECT_NEAR(present[id].second, 2.0, 1e-9) << id;  // cut by the duration
    }
  }
  for (int j = 1; j < 4; ++j) {
    for (int person = 1; person <= 2; ++person) {
      const int id = person + (3 + j) * 3;
      ASSERT_TRUE(present.count(id)) << id;
      EXPECT_NEAR(present[id].first, 0.0, 1e-9) << id;
      EXPECT_NEAR(present[id].second, j * 0.5 - 0.4, 0.1 + 1e-9) << id;
    }
  }
}

TEST(BuiltinCrowdScenario, DensityOneIsTheFileAsItIs) {
  const std::string path = StandingPeopleFile("dense_one.txt", {{0.0, 0.0}, {3.0, 1.0}}, 6);
  CrowdOptions options;
  options.loops = 2;
  const Scenario a = BuiltinCrowdScenario(path, options);
  options.density = 1;
  const Scenario b = BuiltinCrowdScenario(path, options);
  ASSERT_EQ(a.replays.size(), 2u);
  EXPECT_EQ(a.replays, b.replays);
  EXPECT_DOUBLE_EQ(a.replays[1].time_offset_s, 2.4);
  EXPECT_EQ(a.replays[1].id_offset, 3);
}

// Everyone people_gt lists was inside the laser's range and field of view
// with >= 3 beams, at the position of the ground truth of that time.
TEST(BuiltinCrowdScenario, ObservedPeopleAreInRangeAndInViewOfTheLaser) {
  const Scenario s = [] {
    Scenario s = BuiltinCrowdScenario(Obsmat("ETH/seq_eth"));
    s.duration_s = 20.0;
    return s;
  }();
  Simulator sim({}, s, 1);
  std::map<long long, GroundTruthRecord> truth;  // by time in ms
  sim.Run([&](const LogRecord& r) {
    if (const auto* g = std::get_if<GroundTruthRecord>(&r)) truth[std::llround(g->t * 1000)] = *g;
  });
  ASSERT_FALSE(sim.observations().empty());
  const estimation::LaserSetup& laser = s.laser->setup;
  const double leg_reach_m = 0.4;  // the legs' circles lie within this of the person's position
  std::set<long long> scan_times;
  for (const ObservedPerson& o : sim.observations()) {
    scan_times.insert(std::llround(o.t * 1000));
    EXPECT_GE(o.beams, 3);
    ASSERT_TRUE(truth.count(std::llround(o.t * 1000))) << o.t;
    const GroundTruthRecord& g = truth[std::llround(o.t * 1000)];
    const auto it =
        std::find_if(g.people.begin(), g.people.end(), [&](const auto& p) { return p.id == o.id; });
    ASSERT_NE(it, g.people.end()) << "person " << o.id << " at " << o.t;
    EXPECT_EQ(it->p_map, o.p_map);
    const Pose2 T_map_laser = g.T_map_base * laser.T_base_laser;
    const Vector2d p_laser = T_map_laser.inverse() * o.p_map;
    const double range = p_laser.norm();
    EXPECT_LE(range, laser.range_max_m + leg_reach_m) << "person " << o.id << " at " << o.t;
    const double bearing = std::atan2(p_laser.y(), p_laser.x());
    const double slack = std::asin(std::min(1.0, leg_reach_m / range));
    EXPECT_LE(std::abs(bearing), M_PI / 2 + slack) << "person " << o.id << " at " << o.t;
  }
  EXPECT_GT(scan_times.size(), 50u);  // people seen in over a quarter of the 201 scans
}

// A person behind a wall, one behind the robot and one beyond the laser's
// range are never listed; one in plain view always is.
TEST(BuiltinCrowdScenario, OccludedPeopleAndPeopleOutOfViewAreNotObserved) {
  const std::vector<Vector2d> people = {
      {5.0, 0.0},    // 1: in view, 4.8 m ahead of the laser
      {5.0, 3.0},    // 2: behind the wall
      {-4.0, 0.0},   // 3: behind the robot
      {13.5, -1.0},  // 4: 13.3 m away, beyond 12 m
  };
  CrowdOptions options;
  options.num_structures = 0;
  Scenario s = BuiltinCrowdScenario(StandingPeopleFile("four.txt", people, 11), options);
  WorldObject wall;
  wall.name = "wall";
  wall.kind = ObjectKind::kObstacle;
  wall.polygon = {{2.3, 1.0}, {2.7, 1.0}, {2.7, 2.0}, {2.3, 2.0}};
  s.world.objects.push_back(wall);
  s.robot.start = Pose2(0.0, 0.0, 0.0);
  s.robot.route.clear();  // the robot stays where it is
  Simulator sim({}, s, 1);
  sim.Run([](const LogRecord&) {});
  std::map<int, int> seen;
  for (const ObservedPerson& o : sim.observations()) ++seen[o.id];
  EXPECT_EQ(seen[1], static_cast<int>(sim.summary().scan_records));  // 4 s at 10 Hz: 41 scans
  EXPECT_EQ(seen.count(2), 0u);
  EXPECT_EQ(seen.count(3), 0u);
  EXPECT_EQ(seen.count(4), 0u);
  // Without the wall, person 2 is seen.
  s.world.objects.pop_back();
  Simulator open({}, s, 1);
  open.Run([](const LogRecord&) {});
  int seen_2 = 0;
  for (const ObservedPerson& o : open.observations()) seen_2 += o.id == 2;
  EXPECT_GT(seen_2, 0);
}

TEST(BuiltinCrowdScenario, CameraFramesComeAtLaserTimesAndRatesMustDivideTheStep) {
  Scenario s = BuiltinCrowdScenario(Obsmat("UCY/zara01"));
  s.duration_s = 10.0;
  Simulator sim({}, s, 1);
  std::vector<double> scans, frames;
  sim.Run([&](const LogRecord& r) {
    if (const auto* scan = std::get_if<estimation::ScanRecord>(&r)) scans.push_back(scan->scan.t);
    if (const auto* frame = std::get_if<estimation::CameraRecord>(&r)) frames.push_back(frame->t);
  });
  ASSERT_EQ(scans.size(), 101u);
  ASSERT_EQ(frames.size(), 51u);
  for (std::size_t i = 0; i < scans.size(); ++i) EXPECT_NEAR(scans[i], 0.1 * i, 1e-9);
  for (std::size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(frames[i], scans[2 * i]);
  Scenario bad = s;
  bad.camera->setup.rate_hz = 3.0;  // 100 Hz / 3 is not an integer
  EXPECT_THROW(Simulator({}, bad, 1), std::invalid_argument);
}

TEST(BuiltinCrowdScenario, BadFilesGiveClearErrors) {
  const std::string missing = bcm::testing::TempDir() + "/no_such/obsmat.txt";
  try {
    BuiltinCrowdScenario(missing);
    ADD_FAILURE() << "a missing file was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string empty = bcm::testing::WriteTempFile("empty_obsmat.txt", "");
  try {
    BuiltinCrowdScenario(empty);
    ADD_FAILURE() << "an empty file was accepted";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find(empty), std::string::npos) << e.what();
  }
  const std::string one_frame = StandingPeopleFile("one_frame.txt", {{1.0, 2.0}}, 1);
  try {
    BuiltinCrowdScenario(one_frame);
    ADD_FAILURE() << "a single frame was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at least two frames"), std::string::npos) << e.what();
  }
}

#ifdef BCM_TOOL_PATH
std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bcm::testing::ToolRun RunTool(const std::string& args) {
  return bcm::testing::RunTool(BCM_TOOL_PATH, args);
}

TEST(SimulateCrowdCli, WritesTheLogAndPeopleGt) {
  const std::string out = bcm::testing::TempDir() + "/crowd";
  const auto run = RunTool("simulate --builtin crowd --trajectories '" + Obsmat("ETH/seq_eth") +
                           "' --seed 3 --duration 10 --out '" + out + "'");
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("scenario:      crowd seq_eth"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("crowd scene:   people's area"), std::string::npos) << run.out;
  const std::string gt = ReadText(out + "/people_gt.csv");
  ASSERT_EQ(gt.rfind("t,id,x,y\n", 0), 0u) << gt.substr(0, 100);
  const auto rows = std::count(gt.begin(), gt.end(), '\n') - 1;
  EXPECT_GT(rows, 10);
  // Every row: time on the 10 Hz laser clock within [0, 10], a known id.
  std::istringstream lines(gt);
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    double t = 0, x = 0, y = 0;
    int id = 0;
    char c1, c2, c3;
    std::istringstream row(line);
    ASSERT_TRUE(row >> t >> c1 >> id >> c2 >> x >> c3 >> y) << line;
    EXPECT_NEAR(t * 10.0, std::round(t * 10.0), 1e-6) << line;
    EXPECT_LE(t, 10.0);
    EXPECT_GT(id, 0);
  }
  EXPECT_TRUE(std::filesystem::is_regular_file(out + "/log.jsonl"));
  EXPECT_TRUE(std::filesystem::is_regular_file(out + "/visitors.csv"));
  EXPECT_TRUE(std::filesystem::is_regular_file(out + "/world.png"));
}

TEST(SimulateCrowdCli, BadUsageExitsWithTwoAndSaysWhy) {
  const std::string out = bcm::testing::TempDir() + "/bad";
  auto run = RunTool("simulate --builtin crowd --out '" + out + "'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--trajectories"), std::string::npos) << run.err;
  run = RunTool("simulate --builtin exhibition --trajectories '" + Obsmat("ETH/seq_eth") +
                "' --out '" + out + "'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("only for --builtin crowd"), std::string::npos) << run.err;
  const std::string missing = bcm::testing::TempDir() + "/missing_obsmat.txt";
  run = RunTool("simulate --builtin crowd --trajectories '" + missing + "' --out '" + out + "'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find(missing), std::string::npos) << run.err;
  const std::string empty = bcm::testing::WriteTempFile("cli_empty_obsmat.txt", "");
  run = RunTool("simulate --builtin crowd --trajectories '" + empty + "' --out '" + out + "'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find(empty), std::string::npos) << run.err;
  run = RunTool("simulate --builtin crowd --trajectories '" + Obsmat("ETH/seq_eth") +
                "' --loops 0 --out '" + out + "'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--loops 0"), std::string::npos) << run.err;
  run = RunTool("simulate --builtin crowd --trajectories '" + Obsmat("ETH/seq_eth") +
                "' --density 21 --out '" + out + "'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--density 21"), std::string::npos) << run.err;
  run = RunTool("simulate --builtin exhibition --density 2 --out '" + out + "'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--density is only for --builtin crowd"), std::string::npos) << run.err;
  EXPECT_FALSE(std::filesystem::exists(out + "/log.jsonl"));
}
#endif  // BCM_TOOL_PATH

}  // namespace
}  // namespace bcm::simulation

#include "bcm/simulation/simulator.h"

#include <fstream>
#include <sstream>
#include <string>
#include <variant>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/core/image.h"
#include "bcm/estimation/log/log.h"
#include "bcm/simulation/render.h"

#include "testing/test_data.h"

namespace bcm::simulation {
namespace {

using estimation::LogRecord;

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Scenario Short(double duration_s) {
  Scenario s = BuiltinExhibitionScenario();
  s.duration_s = duration_s;
  return s;
}

// Simulates and writes a log; returns the records as emitted.
std::vector<LogRecord> SimulateToFile(const Scenario& scenario,
                                      std::uint64_t seed,
                                      const std::string& path,
                                      Simulator* keep = nullptr) {
  std::vector<LogRecord> records;
  auto run = [&](Simulator& sim) {
    estimation::LogWriter writer(path, sim.Header("test"));
    sim.Run([&](const LogRecord& r) {
      writer.Write(r);
      records.push_back(r);
    });
    writer.Close();
  };
  if (keep) {
    run(*keep);
  } else {
    Simulator sim({}, scenario, seed);
    run(sim);
  }
  return records;
}

TEST(Simulator, OptionsDefaultsValidAndBadOnesRejected) {
  std::string why;
  EXPECT_TRUE(Simulator::Options{}.IsValid(&why)) << why;
  Simulator::Options bad;
  bad.step_hz = 0.5;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("step_hz"), std::string::npos);
  EXPECT_THROW(Simulator(bad, Short(1.0), 1), std::invalid_argument);
  bad = {};
  bad.min_observable_beams = 0;
  EXPECT_FALSE(bad.IsValid(&why));
  // A rate that does not divide the step rate.
  Scenario s = Short(1.0);
  s.camera->setup.rate_hz = 7.0;
  try {
    Simulator sim({}, s, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sensors.camera.rate_hz"), std::string::npos);
  }
  s = Short(-1.0);
  EXPECT_THROW(Simulator({}, s, 1), InputError);
}

TEST(Simulator, TwentySecondsReadBackIdenticallyWithTheExpectedCounts) {
  const std::string path = bcm::testing::TempDir() + "/log.jsonl";
  Simulator sim({}, Short(20.0), 1);
  const std::vector<LogRecord> records = SimulateToFile(Short(20.0), 1, path, &sim);
  const estimation::Log log = estimation::ReadLog(path);
  EXPECT_EQ(log.header, sim.Header("test"));
  ASSERT_TRUE(log.header.laser.has_value());
  ASSERT_TRUE(log.header.camera.has_value());
  ASSERT_EQ(log.records.size(), records.size());
  EXPECT_TRUE(log.records == records);

  // Per sensor rate, t = 0 .. 20 s inclusive.
  std::size_t odometry = 0, scans = 0, camera = 0, truth = 0, skeletons = 0;
  double last_t = -1.0;
  for (const LogRecord& r : log.records) {
    EXPECT_GE(estimation::RecordTime(r), last_t);
    last_t = estimation::RecordTime(r);
    odometry += std::holds_alternative<estimation::OdometryRecord>(r);
    scans += std::holds_alternative<estimation::ScanRecord>(r);
    if (auto* c = std::get_if<estimation::CameraRecord>(&r)) {
      ++camera;
      skeletons += c->people.size();
    }
    truth += std::holds_alternative<estimation::GroundTruthRecord>(r);
  }
  EXPECT_EQ(odometry, 401u);  // 20 Hz
  EXPECT_EQ(scans, 201u);     // 10 Hz
  EXPECT_EQ(camera, 101u);    // 5 Hz
  EXPECT_EQ(truth, 201u);     // 10 Hz
  EXPECT_DOUBLE_EQ(last_t, 20.0);
  const SimulationSummary& summary = sim.summary();
  EXPECT_EQ(summary.odometry_records, odometry);
  EXPECT_EQ(summary.scan_records, scans);
  EXPECT_EQ(summary.camera_records, camera);
  EXPECT_EQ(summary.skeletons, skeletons);
  EXPECT_GT(skeletons, 5u);  // the camera sees the early scripted visitors
  EXPECT_GE(summary.visitors, 4u);
  EXPECT_FALSE(sim.observations().empty());  // the laser sees people too
}

TEST(Simulator, SameSeedSameBytesOtherSeedOtherLog) {
  const std::string dir = bcm::testing::TempDir();
  SimulateToFile(Short(8.0), 5, dir + "/a.jsonl");
  SimulateToFile(Short(8.0), 5, dir + "/b.jsonl");
  SimulateToFile(Short(8.0), 6, dir + "/c.jsonl");
  const std::string a = ReadBytes(dir + "/a.jsonl");
  EXPECT_GT(a.size(), 10000u);
  EXPECT_EQ(a, ReadBytes(dir + "/b.jsonl"));
  EXPECT_NE(a, ReadBytes(dir + "/c.jsonl"));
}

TEST(Simulator, GroundTruthPeopleStayInFreeSpaceAndTheRobotOnItsRoute) {
  Scenario s = Short(90.0);
  s.arrivals.rate_per_min = 6.0;  // a busy room
  s.camera.reset();
  Simulator::Options options;
  options.record_observations = false;
  Simulator sim(options, s, 3);
  const World& world = sim.world();
  std::size_t people = 0, sitting = 0, picking = 0, walking = 0;
  std::map<int, perception::HandBehavior> hands;
  sim.Run([&](const LogRecord& r) {
    const auto* truth = std::get_if<estimation::GroundTruthRecord>(&r);
    if (!truth) return;
    ASSERT_TRUE(world.IsFree(truth->T_map_base.translation(), 0.25)) << "robot at " << truth->t;
    for (const auto& p : truth->people) {
      ++people;
      ASSERT_TRUE(world.IsFree(p.p_map, 0.19)) << "person " << p.id << " at t " << truth->t;
      sitting += p.body == perception::BodyBehavior::kSit;
      picking += p.body == perception::BodyBehavior::kPickUp;
      walking += p.walking;
      if (p.hand != perception::HandBehavior::kNone) hands[p.id] = p.hand;
    }
  });
  EXPECT_GT(people, 1000u);
  EXPECT_GT(sitting, 100u);
  EXPECT_GT(picking, 10u);
  EXPECT_GT(walking, 100u);
  // Hand behaviors only from the two scripted abnormal visitors (ids 3, 4).
  EXPECT_EQ(hands.size(), 2u);
  EXPECT_EQ(hands[3], perception::HandBehavior::kWave);
  EXPECT_EQ(hands[4], perception::HandBehavior::kPhone);
  EXPECT_GT(sim.robot().distance_travelled_m(), 15.0);
  EXPECT_EQ(sim.visitors().size(), sim.summary().visitors);
  EXPECT_EQ(sim.summary().robot_collision_steps, 0u);  // its route is free
}

TEST(Simulator, AskToLeaveSendsAnObstructingVisitorOut) {
  Simulator sim({}, Short(120.0), 2);
  auto ignore = [](const LogRecord&) {};
  sim.RunUntil(40.0, ignore);
  // Visitor 4 obstructs the tour path from about t = 31 s to 61 s.
  auto find = [&](int id) -> std::optional<estimation::PersonTruth> {
    for (const auto& p : sim.PeopleNow()) {
      if (p.id == id) return p;
    }
    return std::nullopt;
  };
  ASSERT_TRUE(find(4).has_value());
  EXPECT_FALSE(find(4)->walking);
  EXPECT_TRUE(sim.AskToLeave(4));
  EXPECT_FALSE(sim.AskToLeave(4));
  EXPECT_FALSE(sim.AskToLeave(999));
  sim.RunUntil(55.0, ignore);
  EXPECT_FALSE(find(4).has_value());  // gone well before its scripted 61 s
}

TEST(Simulator, CommandsReachTheRobot) {
  Scenario s = Short(30.0);
  s.scripted.clear();
  s.arrivals.rate_per_min = 0.0;
  Simulator sim({}, s, 2);
  sim.robot().Execute(RobotCommand::GoTo(estimation::Pose2(3.5, 1.5, 0.0)));
  sim.Run([](const LogRecord&) {});
  EXPECT_TRUE(sim.robot().arrived());
  EXPECT_LT((sim.robot().T_map_base().translation() - Eigen::Vector2d(3.5, 1.5)).norm(), 0.06);
  EXPECT_EQ(sim.summary().robot_collision_steps, 0u);
}

TEST(Simulator, CountsARobotCommandedIntoAnObject) {
  Scenario s = Short(20.0);
  s.scripted.clear();
  s.arrivals.rate_per_min = 0.0;
  Simulator sim({}, s, 2);
  sim.robot().Execute(
      RobotCommand::GoTo(estimation::Pose2(3.0, 4.3, M_PI / 2)));  // through the case
  sim.Run([](const LogRecord&) {});
  EXPECT_GT(sim.summary().robot_collision_steps, 50u);
}

TEST(Simulator, ReplaysRealTrajectories) {
  Scenario s;
  s.name = "crowd";
  s.world.name = "open";
  s.world.extent_min = {-20, -20};
  s.world.extent_max = {30, 30};
  s.world.door_inside = {-19, -19};
  s.world.door_outside = {-19.5, -19.5};
  s.world.robot_post = estimation::Pose2(5.0, 5.0, 0.0);
  s.arrivals.rate_per_min = 0.0;
  s.laser = LaserSensor{};
  s.duration_s = 30.0;
  ReplaySource replay;
  replay.path = bcm::testing::SharedData("people/eth_ucy/ETH/seq_eth/obsmat.txt");
  replay.id_offset = 1000;
  s.replays.push_back(replay);
  Simulator sim({}, s, 1);
  EXPECT_EQ(sim.visitors().size(), 360u);
  std::size_t max_people = 0;
  sim.Run([&](const LogRecord& r) {
    if (auto* t = std::get_if<estimation::GroundTruthRecord>(&r)) {
      max_people = std::max(max_people, t->people.size());
      for (const auto& p : t->people) EXPECT_GT(p.id, 1000);
    }
  });
  EXPECT_GT(max_people, 3u);
  EXPECT_FALSE(sim.observations().empty());
  const std::string csv = bcm::testing::TempDir() + "/people_gt.csv";
  WriteObservationsCsv(sim.observations(), csv);
  const std::string text = ReadBytes(csv);
  EXPECT_EQ(text.rfind("t,id,x,y\n", 0), 0u);
  EXPECT_EQ(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')),
            sim.observations().size() + 1);
}

TEST(Render, DrawsTheRoomObjectsAndPaths) {
  Simulator sim({}, Short(30.0), 1);
  sim.Run([](const LogRecord&) {});
  RenderOptions options;
  options.title = "test";
  const Image image = RenderWorld(sim.world(), sim.person_paths(), sim.robot_path(), options);
  ASSERT_FALSE(image.empty());
  // Pixel of a map point (same mapping as RenderWorld).
  const World& w = sim.world();
  auto pixel = [&](double x, double y) {
    const int px =
        static_cast<int>(options.margin_px + (x - w.extent_min.x()) * options.pixels_per_m);
    const int py =
        static_cast<int>(options.margin_px + 28 + (w.extent_max.y() - y) * options.pixels_per_m);
    return image.At(px, py);
  };
  EXPECT_EQ(pixel(6.65, 2.2), (Rgb{150, 100, 60}));  // the table's fill
  EXPECT_EQ(pixel(3.3, 3.1), (Rgb{150, 80, 170}));   // the display case
  EXPECT_EQ(pixel(3.5, 0.0), (Rgb{20, 20, 20}));     // the south wall
  EXPECT_EQ(pixel(7.5, 7.5), (Rgb{255, 255, 255}));  // outside the room
  std::size_t colored = 0;                           // people's paths in their palette colors
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) colored += image.At(x, y) == PersonColor(1);
  }
  EXPECT_GT(colored, 50u);
  RenderOptions bad;
  bad.pixels_per_m = 1.0;
  EXPECT_THROW(RenderWorld(w, {}, {}, bad), std::invalid_argument);
  EXPECT_THROW(RenderWorld(w, {{1, {{NAN, 0.0}}}}, {}, options), InputError);
}

}  // namespace
}  // namespace bcm::simulation

// SLAMMOT end to end on simulated logs: the exhibition (people standing,
// sitting, walking round a robot on its tour) through the pipeline of
// slammot.h, against the simulator's truth.
#include "bcm/estimation/slammot.h"

#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <variant>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/estimation/mot_evaluation.h"
#include "bcm/estimation/trajectory_io.h"
#include "bcm/simulation/scenario.h"
#include "bcm/simulation/simulator.h"

namespace bcm::estimation {
namespace {

struct SimulatedLog {
  LogHeader header;
  std::vector<LogRecord> records;
  std::vector<simulation::ObservedPerson> observed;
  std::map<double, Pose2> truth;
};

SimulatedLog Simulate(double duration_s) {
  simulation::Scenario scenario = simulation::BuiltinExhibitionScenario();
  scenario.duration_s = duration_s;
  simulation::Simulator sim({}, scenario, 3);
  SimulatedLog log;
  log.header = sim.Header("slammot_test");
  sim.Run([&](const LogRecord& r) {
    log.records.push_back(r);
    if (const auto* g = std::get_if<GroundTruthRecord>(&r)) log.truth[g->t] = g->T_map_base;
  });
  log.observed = sim.observations();
  return log;
}

const SimulatedLog& Exhibition() {
  static const SimulatedLog log = Simulate(60.0);
  return log;
}

struct SmoothRun {
  std::vector<TrackState> tracks;
  double ate_m = 0.0;
  MotMetrics mot;
  std::size_t steps = 0;
};

SmoothRun Smooth(const SimulatedLog& log, SlammotOptions options) {
  options.initial_pose = log.truth.begin()->second;
  Slammot slammot(log.header, options);
  for (const LogRecord& r : log.records) slammot.Add(r);
  slammot.Finish();
  SmoothRun run;
  run.tracks = slammot.tracks();
  std::vector<Pose2> ref, est;
  for (std::size_t i = 0; i < slammot.robot_times().size(); ++i) {
    ref.push_back(log.truth.at(slammot.robot_times()[i]));
    est.push_back(slammot.robot_poses()[i]);
  }
  run.ate_m = AbsoluteTrajectoryError(ref, est).rmse_m;
  run.steps = slammot.summary().step_ms.size();
  if (options.track_people) {
    std::vector<TrackPoint> gt, hyp;
    for (const auto& o : log.observed) gt.push_back({o.t, o.id, o.p_map});
    for (const auto& s : run.tracks) hyp.push_back({s.t, s.id, s.p_map});
    MotEvaluationOptions mo;
    mo.unmatched_track_times = UnmatchedTrackTimes::kFalsePositives;
    run.mot = EvaluateMot(gt, hyp, mo);
  }
  return run;
}

TEST(SlammotTest, TracksTheExhibitionVisitorsAndTheRobot) {
  const SmoothRun online = Smooth(Exhibition(), {});
  EXPECT_EQ(online.steps, 601u);
  EXPECT_LT(online.ate_m, 0.06);
  // Measured 0.575 / 0.744 (docs/slammot.md): floors a little below.
  EXPECT_GT(online.mot.mota, 0.5) << online.mot.BriefReport();
  EXPECT_GT(online.mot.idf1, 0.65) << online.mot.BriefReport();
  EXPECT_LT(online.mot.motp_m, 0.2) << online.mot.BriefReport();
  for (const TrackState& s : online.tracks) {
    ASSERT_TRUE(s.p_map.allFinite());
    EXPECT_GE(s.cov_p(0, 0), 0.0);
  }
}

TEST(SlammotTest, BatchIsAtLeastAsAccurateAsOnline) {
  SlammotOptions batch_options;
  batch_options.mode = SlammotOptions::Mode::kBatch;
  const SmoothRun online = Smooth(Exhibition(), {});
  const SmoothRun batch = Smooth(Exhibition(), batch_options);
  EXPECT_LE(batch.mot.motp_m, online.mot.motp_m + 1e-3) << batch.mot.BriefReport();
  EXPECT_GE(batch.mot.mota, online.mot.mota - 0.02);
  EXPECT_LT(batch.ate_m, 0.06);
}

TEST(SlammotTest, FactorGraphBeatsTheKalmanBaselineOnTheSameFrontEnd) {
  SlammotOptions options;
  options.tracker = SlammotOptions::Tracker::kKalman;
  const SmoothRun kalman = Smooth(Exhibition(), options);
  const SmoothRun graph = Smooth(Exhibition(), {});
  EXPECT_GT(kalman.tracks.size(), 0u);
  EXPECT_GT(graph.mot.idf1, kalman.mot.idf1)
      << "graph: " << graph.mot.BriefReport() << "\nkalman: " << kalman.mot.BriefReport();
  EXPECT_GT(graph.mot.mota, kalman.mot.mota);
}

TEST(SlammotTest, PeopleStayOutOfTheStaticMap) {
  const SimulatedLog& log = Exhibition();
  SlammotOptions options;
  options.initial_pose = log.truth.begin()->second;
  Slammot slammot(log.header, options);
  // Where people stood still (speed below 0.1 m/s for the whole of the last
  // 3 s of ground truth before t), and were observed by the laser then.
  std::map<int, std::vector<std::pair<double, Eigen::Vector2d>>> standing;
  for (const LogRecord& r : log.records) {
    slammot.Add(r);
    if (const auto* g = std::get_if<GroundTruthRecord>(&r)) {
      for (const PersonTruth& p : g->people) {
        if (p.v_map.norm() < 0.05) standing[p.id].push_back({g->t, p.p_map});
      }
    }
  }
  slammot.Finish();
  std::size_t checked = 0;
  for (const auto& o : log.observed) {
    const auto it = standing.find(o.id);
    if (it == standing.end()) continue;
    for (const auto& [t, p] : it->second) {
      if (std::abs(t - o.t) < 1e-6 && t > 10.0) {
        ++checked;
        EXPECT_FALSE(std::isfinite(slammot.mapper().DistanceToStatic(p, 0.1)))
            << "person " << o.id << " standing at " << p.transpose() << " (t = " << t
            << ") is in the static map";
      }
    }
  }
  EXPECT_GT(checked, 20u);
}

TEST(SlammotTest, DynamicPeopleGroupsLegsAndSplitsPairs) {
  LaserScan scan;
  scan.angle_min_rad = -M_PI / 2;
  scan.angle_increment_rad = M_PI / 360;
  scan.range_min_m = 0.02;
  scan.range_max_m = 20.0;
  scan.ranges_m.assign(361, 20.0);  // no returns
  std::vector<char> is_static(361, 0);
  // Person A: two beams at 10 m straight ahead (one leg), one beam 0.3 m to
  // the side (the other leg); person B: one beam far to the left (1 point:
  // below min_points 2); a static return straight ahead of B's side.
  scan.ranges_m[180] = 10.0;
  scan.ranges_m[181] = 10.0;
  scan.ranges_m[183] = 10.0;
  scan.ranges_m[300] = 4.0;
  scan.ranges_m[100] = 3.0;
  is_static[100] = 1;
  const auto people = DetectDynamicPeople(scan, is_static, Pose2(0.2, 0.0, 0.0), {});
  ASSERT_TRUE(people.has_value());
  ASSERT_EQ(people->size(), 1u);
  EXPECT_NEAR((*people)[0].p_base.x(), 10.2 + 0.08, 0.05);
  EXPECT_NEAR((*people)[0].p_base.y(), 0.117, 0.02);  // the mean of 0, 0.087, 0.262
  EXPECT_EQ((*people)[0].source, DetectionSource::kDynamic);
  EXPECT_EQ(ValidateDetection((*people)[0]), "");
  // Two people side by side 1.2 m apart (each two beams) at 5 m: split.
  for (int i = 0; i < 361; ++i) scan.ranges_m[i] = 20.0;
  scan.ranges_m[166] = scan.ranges_m[167] = 5.0;
  scan.ranges_m[193] = scan.ranges_m[194] = 5.0;
  DynamicPeopleOptions wide;
  wide.link_distance_m = 1.2;  // one group of both people, wider than max_extent_m
  const auto two = DetectDynamicPeople(scan, std::vector<char>(361, 0), Pose2(), wide);
  ASSERT_TRUE(two.has_value());
  EXPECT_EQ(two->size(), 2u);
  // Too many dynamic returns: the caller falls back to the leg detector.
  for (int i = 0; i < 361; ++i) scan.ranges_m[i] = 5.0;
  DynamicPeopleOptions few;
  few.max_dynamic_points = 100;
  EXPECT_FALSE(DetectDynamicPeople(scan, std::vector<char>(361, 0), Pose2(), few).has_value());
  EXPECT_THROW(DetectDynamicPeople(scan, std::vector<char>(3, 0), Pose2(), {}), InputError);
  few.min_points = 0;
  EXPECT_THROW(DetectDynamicPeople(scan, std::vector<char>(361, 0), Pose2(), few),
               std::invalid_argument);
}

TEST(SlammotTest, BadInputIsRefused) {
  LogHeader no_laser;
  EXPECT_THROW(Slammot(no_laser, {}), InputError);
  SlammotOptions bad;
  bad.stationary_speed_mps = -1.0;
  EXPECT_THROW(Slammot(Exhibition().header, bad), std::invalid_argument);

  Slammot slammot(Exhibition().header, {});
  OdometryRecord odo;
  slammot.Add(odo);
  ScanRecord scan;
  scan.scan.t = 1.0;
  scan.scan.angle_increment_rad = 0.01;
  scan.scan.range_min_m = 0.1;
  scan.scan.range_max_m = 8.0;
  scan.scan.ranges_m.assign(10, 8.0);
  slammot.Add(scan);
  EXPECT_THROW(slammot.Add(scan), InputError);  // not after the previous scan
  scan.scan.t = 2.0;
  scan.scan.ranges_m[3] = std::nan("");
  EXPECT_THROW(slammot.Add(scan), InputError);
  odo.T_odom_base = Pose2(std::nan(""), 0, 0);
  EXPECT_THROW(slammot.Add(odo), InputError);
  slammot.Finish();
  EXPECT_THROW(slammot.Add(scan), InputError);  // after Finish
  EXPECT_EQ(slammot.summary().scans, 1u);
}

}  // namespace
}  // namespace bcm::estimation

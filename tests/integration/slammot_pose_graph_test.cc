// SLAMMOT on the laser SLAM's pose graph (Slammot::Options::static_map
// kPoseGraph): on a log without people its robot is the laser SLAM's; with
// people, each row keeps the tracking frame's offset from the robot and is
// placed by the pose graph's robot; the exported map is in the outputs'
// frame.
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/estimation/slam/laser_slam.h"
#include "bcm/estimation/slammot/slammot.h"
#include "bcm/evaluation/mot/mot_evaluation.h"
#include "bcm/evaluation/slam/trajectory_io.h"
#include "bcm/simulation/scenario.h"
#include "bcm/simulation/simulator.h"

#include "testing/simulated_log.h"
#include "testing/test_data.h"

namespace bcm::estimation {
namespace {

using testing::SimulatedLog;

SimulatedLog Simulate(double duration_s, bool people, int seed) {
  return testing::SimulateExhibition(duration_s, people, seed, "slammot_pose_graph_test");
}

const SimulatedLog& Empty() {
  static const SimulatedLog log = Simulate(40.0, false, 2);
  return log;
}
const SimulatedLog& Visited() {
  static const SimulatedLog log = Simulate(60.0, true, 3);
  return log;
}

// The whole log through `slammot`, then Finish.
void RunOver(const SimulatedLog& log, Slammot* slammot) {
  for (const LogRecord& r : log.records) slammot->Add(r);
  slammot->Finish();
}

struct SmoothRun {
  std::vector<double> t;
  std::vector<Pose2> robot;
  std::vector<TrackState> rows;
  Slammot::Summary summary;
};

SmoothRun Smooth(const SimulatedLog& log, Slammot::Options options) {
  options.initial_pose = log.truth.begin()->second;
  Slammot slammot(log.header, options);
  RunOver(log, &slammot);
  return {slammot.robot_times(), slammot.robot_poses(), slammot.tracks(), slammot.summary()};
}

// The laser SLAM's input of the log: every scan with the odometry record
// at its time (the simulator writes one at each scan), in the laser frame.
std::vector<SlamScan> SlamInput(const SimulatedLog& log) {
  std::vector<SlamScan> out;
  std::optional<OdometryRecord> odom;
  const Pose2 T_base_laser = log.header.laser->T_base_laser;
  for (const LogRecord& r : log.records) {
    if (const auto* o = std::get_if<OdometryRecord>(&r)) odom = *o;
    if (const auto* s = std::get_if<ScanRecord>(&r)) {
      EXPECT_TRUE(odom && odom->t == s->scan.t) << "no odometry record at the scan's time";
      out.push_back({s->scan, odom->T_odom_base * T_base_laser, true});
    }
  }
  return out;
}

// The laser SLAM's poses as robot poses in the map frame anchored as
// Slammot anchors it (the first robot pose at the initial pose).
std::vector<Pose2> InMapFrame(const SimulatedLog& log, const std::vector<Pose2>& T_world_laser) {
  const Pose2 T_base_laser = log.header.laser->T_base_laser;
  const Pose2 T_map_world =
      log.truth.begin()->second * T_base_laser * T_world_laser.front().inverse();
  std::vector<Pose2> out;
  for (const Pose2& T : T_world_laser) out.push_back(T_map_world * T * T_base_laser.inverse());
  return out;
}

double LargestGap(const std::vector<Pose2>& a, const std::vector<Pose2>& b, double* angle) {
  double worst = 0.0;
  *angle = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Pose2 d = a[i].between(b[i]);
    worst = std::max(worst, d.translation().norm());
    *angle = std::max(*angle, std::abs(d.theta()));
  }
  return worst;
}

// Equal within 1 mm and 1 mrad at every scan.
void ExpectSameTrajectory(const std::vector<Pose2>& a, const std::vector<Pose2>& b) {
  ASSERT_EQ(a.size(), b.size());
  double angle = 0.0;
  EXPECT_LT(LargestGap(a, b, &angle), 1e-3);
  EXPECT_LT(angle, 1e-3);
}

TEST(SlammotPoseGraph, WithoutPeopleTheBatchRobotIsTheLaserSlams) {
  const SimulatedLog& log = Empty();
  const std::vector<SlamScan> input = SlamInput(log);
  const LaserSlamResult slam = LaserSlam().Run(input);
  const std::vector<Pose2> expected = InMapFrame(log, slam.T_world_scan);
  ASSERT_GT(slam.summary.keyframes, 20u);
  Slammot::Options options;
  options.mode = Slammot::Options::Mode::kBatch;
  options.track_people = false;
  const SmoothRun run = Smooth(log, options);
  ExpectSameTrajectory(run.robot, expected);
  EXPECT_TRUE(run.summary.pose_graph);
  EXPECT_EQ(run.summary.slam.keyframes, slam.summary.keyframes);
}

// With people tracked, the pose graph is the laser SLAM on the scans with
// the people beams removed (Slammot::static_scans): one estimator.
TEST(SlammotPoseGraph, WithPeopleTheRobotIsTheLaserSlamsOnThePeopleFreeScans) {
  const SimulatedLog& log = Visited();
  Slammot::Options options;
  options.mode = Slammot::Options::Mode::kBatch;
  options.initial_pose = log.truth.begin()->second;
  Slammot slammot(log.header, options);
  RunOver(log, &slammot);
  std::vector<SlamScan> input = SlamInput(log);
  ASSERT_EQ(input.size(), slammot.static_scans().size());
  std::size_t removed = 0;
  for (std::size_t i = 0; i < input.size(); ++i) {
    for (std::size_t b = 0; b < input[i].scan.ranges_m.size(); ++b) {
      removed += input[i].scan.IsReturn(b) && !slammot.static_scans()[i].IsReturn(b);
    }
    input[i].scan = slammot.static_scans()[i];
  }
  EXPECT_GT(removed, 1000u);  // the visitors' beams
  const std::vector<Pose2> expected = InMapFrame(log, LaserSlam().Run(input).T_world_scan);
  ExpectSameTrajectory(slammot.robot_poses(), expected);
}

TEST(SlammotPoseGraph, WithoutPeopleTheOnlineRobotIsTheLaserSlamsAtEachScan) {
  const SimulatedLog& log = Empty();
  OnlineLaserSlam online;
  std::vector<Pose2> at_scan;
  for (const SlamScan& s : SlamInput(log)) at_scan.push_back(online.AddScan(s).T_world_scan);
  const std::vector<Pose2> expected = InMapFrame(log, at_scan);
  Slammot::Options options;
  options.track_people = false;
  const SmoothRun run = Smooth(log, options);
  ExpectSameTrajectory(run.robot, expected);
  // The voxel map's robot is another estimate (no pose graph): this is not
  // a comparison that holds by construction.
  Slammot::Options voxel = options;
  voxel.static_map = Slammot::Options::StaticMap::kVoxelMap;
  const SmoothRun other = Smooth(log, voxel);
  double angle = 0.0;
  EXPECT_GT(LargestGap(other.robot, expected, &angle), 1e-3);
  EXPECT_FALSE(other.summary.pose_graph);
}

// The people are tracked in the tracking frame, the same with either static
// map; with the pose graph each row is placed by the graph's robot at its
// step, at the tracking frame's offset from the robot.
void ExpectSameOffsetsFromTheRobot(Slammot::Options::Mode mode) {
  const SimulatedLog& log = Visited();
  Slammot::Options graph_options, voxel_options;
  graph_options.mode = voxel_options.mode = mode;
  voxel_options.static_map = Slammot::Options::StaticMap::kVoxelMap;
  const SmoothRun graph = Smooth(log, graph_options);
  const SmoothRun voxel = Smooth(log, voxel_options);
  ASSERT_EQ(graph.rows.size(), voxel.rows.size());
  ASSERT_GT(graph.rows.size(), 500u);
  std::map<double, std::size_t> step;
  for (std::size_t k = 0; k < graph.t.size(); ++k) step[graph.t[k]] = k;
  double moved = 0.0;
  for (std::size_t i = 0; i < graph.rows.size(); ++i) {
    const TrackState& a = graph.rows[i];
    const TrackState& b = voxel.rows[i];
    ASSERT_EQ(a.id, b.id);
    ASSERT_EQ(a.t, b.t);
    const std::size_t k = step.at(a.t);
    const Eigen::Vector2d in_base_a = graph.robot[k].inverse() * a.p_map;
    const Eigen::Vector2d in_base_b = voxel.robot[k].inverse() * b.p_map;
    EXPECT_LT((in_base_a - in_base_b).norm(), 1e-9) << "row " << i;
    const Eigen::Matrix2d Ra = graph.robot[k].rotation(), Rb = voxel.robot[k].rotation();
    EXPECT_LT((Ra.transpose() * a.v_map - Rb.transpose() * b.v_map).norm(), 1e-9);
    EXPECT_LT(
        (Ra.transpose() * a.covariance_map * Ra - Rb.transpose() * b.covariance_map * Rb).norm(),
        1e-12);
    moved = std::max(moved, (a.p_map - b.p_map).norm());
  }
  // The two robots differ, so the rows did move.
  EXPECT_GT(moved, 1e-3);
}

TEST(SlammotPoseGraph, OnlineRowsKeepTheirOffsetFromTheGraphsRobot) {
  ExpectSameOffsetsFromTheRobot(Slammot::Options::Mode::kOnline);
}

TEST(SlammotPoseGraph, BatchRowsKeepTheirOffsetFromTheFinalGraphsRobot) {
  ExpectSameOffsetsFromTheRobot(Slammot::Options::Mode::kBatch);
}

// A building larger than the laser's range (examples/scenarios/building.json:
// a 4 m corridor round a 16 x 6 m block, 60 m a lap), driven twice round
// with visitors: the tracking frame drifts with no loop closure, the pose
// graph closes the loops, and the people, placed by its robot, follow.
TEST(SlammotPoseGraph, LoopClosuresCorrectTheRobotAndThePeopleInALargerBuilding) {
  simulation::Scenario scenario =
      simulation::LoadScenario(testing::SourcePath("examples/scenarios/building.json"));
  scenario.duration_s = 260.0;
  simulation::Simulator sim({}, scenario, 2);
  SimulatedLog log;
  log.header = sim.Header("slammot_pose_graph_test");
  sim.Run([&](const LogRecord& r) {
    log.records.push_back(r);
    if (const auto* g = std::get_if<GroundTruthRecord>(&r)) log.truth[g->t] = g->T_map_base;
  });
  std::vector<evaluation::TrackPoint> gt;
  for (const auto& o : sim.observations()) gt.push_back({o.t, o.id, o.p_map});
  Slammot::Options voxel_options;
  voxel_options.static_map = Slammot::Options::StaticMap::kVoxelMap;
  double ate[2] = {0.0, 0.0};
  double mota[2] = {0.0, 0.0};
  std::size_t loops = 0;
  int i = 0;
  for (const Slammot::Options& options : {Slammot::Options{}, voxel_options}) {
    const SmoothRun run = Smooth(log, options);
    std::vector<Pose2> ref;
    for (const double t : run.t) ref.push_back(log.truth.at(t));
    ate[i] = evaluation::AbsoluteTrajectoryError(ref, run.robot).rmse_m;
    std::vector<evaluation::TrackPoint> hyp;
    for (const TrackState& s : run.rows) hyp.push_back({s.t, s.id, s.p_map});
    evaluation::MotEvaluationOptions mo;
    mo.unmatched_track_times = evaluation::UnmatchedTrackTimes::kFalsePositives;
    mota[i] = evaluation::EvaluateMot(gt, hyp, mo).mota;
    if (i == 0) loops = run.summary.slam.loops_accepted + run.summary.slam.revisit_constraints;
    ++i;
  }
  // Measured: ATE 0.187 m against 0.324 m, MOTA 0.20 against -1.22, 35
  // loops accepted.
  EXPECT_GT(loops, 10u);
  EXPECT_LT(ate[0], 0.75 * ate[1]) << "pose graph " << ate[0] << " m, voxel map " << ate[1] << " m";
  EXPECT_GT(mota[0], mota[1]) << "pose graph " << mota[0] << ", voxel map " << mota[1];
}

TEST(SlammotPoseGraph, TheExportedMapIsInTheOutputsFrame) {
  const SimulatedLog& log = Empty();
  Slammot::Options options;
  options.mode = Slammot::Options::Mode::kBatch;
  options.initial_pose = log.truth.begin()->second;
  Slammot slammot(log.header, options);
  EXPECT_THROW(slammot.ExportMap("x"), InputError);  // no step yet
  RunOver(log, &slammot);
  const SlamMap map = slammot.ExportMap("test log");
  ASSERT_GT(map.keyframes.size(), 20u);
  EXPECT_EQ(map.source, "test log");
  const Pose2 T_base_laser = log.header.laser->T_base_laser;
  // The first keyframe is the first scan: at the initial pose.
  const Pose2 d = map.keyframes.front().T_world_scan.between(*options.initial_pose * T_base_laser);
  EXPECT_LT(d.translation().norm(), 1e-9);
  // Every keyframe's laser pose is the robot's at its scan, in the map frame.
  const std::vector<Pose2>& robot = slammot.robot_poses();
  double gap = 0.0;
  for (const SlamMapKeyframe& k : map.keyframes) {
    std::size_t best = 0;
    for (std::size_t i = 0; i < slammot.robot_times().size(); ++i) {
      if (slammot.robot_times()[i] == k.scan.t) best = i;
    }
    gap = std::max(gap, (robot[best] * T_base_laser).between(k.T_world_scan).translation().norm());
  }
  // Batch robot poses are the final graph's, as the map.
  EXPECT_LT(gap, 1e-9);

  Slammot::Options voxel;
  voxel.static_map = Slammot::Options::StaticMap::kVoxelMap;
  Slammot other(log.header, voxel);
  RunOver(log, &other);
  EXPECT_THROW(other.ExportMap("x"), InputError);
}

TEST(SlammotPoseGraph, InvalidSlamOptionsAreRejectedByName) {
  Slammot::Options bad;
  bad.slam.keyframe_min_distance_m = -1.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("slam: "), std::string::npos) << why;
  EXPECT_NE(why.find("keyframe_min_distance_m"), std::string::npos) << why;
  EXPECT_THROW(Slammot(Empty().header, bad), std::invalid_argument);
}

}  // namespace
}  // namespace bcm::estimation

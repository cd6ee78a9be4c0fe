// Keyframes, tracking between them, revisits of older keyframes, the
// per-scan bound of the loop search and laser-only operation of the laser
// SLAM, on scans ray-cast in a synthetic room and on real still-sensor scans.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/estimation/slam/laser_slam.h"
#include "bcm/estimation/slam/relocalizer.h"
#include "bcm/estimation/slam/slam_map.h"
#include "bcm/evaluation/datasets/carmen_reader.h"
#include "bcm/evaluation/datasets/leg_tracker_reader.h"

#include "testing/synthetic_scan.h"
#include "testing/test_data.h"

namespace bcm::estimation {
namespace {

using testing::Wall;

// A 10 m x 7 m room with three boxes and a wall stub: no symmetry. The
// robot's circle (DriveLaps) runs round the first box.
std::vector<Wall> Room() {
  std::vector<Wall> room = testing::Box(-5.0, -3.5, 5.0, 3.5);
  for (const Wall& s : testing::Box(0.5, -0.6, 1.2, 0.0)) room.push_back(s);
  for (const Wall& s : testing::Box(-3.0, -2.5, -2.6, -1.0)) room.push_back(s);
  for (const Wall& s : testing::Box(3.2, -2.6, 3.6, -2.2)) room.push_back(s);
  room.push_back({{-1.0, 3.5}, {-1.0, 2.6}});
  return room;
}

struct Drive {
  std::vector<Pose2> truth;  // laser poses
  std::vector<SlamScan> input;
};

// `laps` laps of a circle of radius 2 m about (0, -0.5) at 0.3 m/s, 10
// scans a second; odometry 3 % long and turning 0.002 rad too much per
// scan, so that it drifts.
Drive DriveLaps(double laps) {
  const std::vector<Wall> room = Room();
  Drive d;
  const double radius = 2.0, step_m = 0.03;
  const int n = static_cast<int>(laps * 2 * M_PI * radius / step_m);
  const Pose2 step(step_m, 0.0, step_m / radius);
  const Pose2 odometry_step(1.03 * step_m, 0.0, step_m / radius + 0.002);
  Pose2 T_world_laser(0.0, -0.5 - radius, 0.0), T_odom_laser;
  for (int i = 0; i < n; ++i) {
    d.truth.push_back(T_world_laser);
    d.input.push_back(
        {testing::CastScan(room, T_world_laser, 361, 0.02, 8.0, 0.1 * i), T_odom_laser});
    T_world_laser = T_world_laser * step;
    T_odom_laser = T_odom_laser * odometry_step;
  }
  return d;
}

// The largest position error of `estimate` against `truth`, both relative
// to their first pose (the SLAM frame is the first scan's).
double MaxError(const std::vector<Pose2>& truth, const std::vector<Pose2>& estimate) {
  double worst = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const Pose2 e = truth[0].between(truth[i]).between(estimate[i]);
    worst = std::max(worst, e.translation().norm());
  }
  return worst;
}

TEST(LaserSlamKeyframes, ANodeOnlyAfterTheMinimumTravelAndTheScansBetweenAreTracked) {
  const Drive d = DriveLaps(1.0);
  const LaserSlamResult r = LaserSlam().Run(d.input);
  const LaserSlamSummary& s = r.summary;
  std::cout << s.BriefReport() << "\nmax error " << MaxError(d.truth, r.T_world_scan) << " m\n";
  ASSERT_EQ(r.T_world_scan.size(), d.input.size());
  // 12.6 m of path, a keyframe every 0.2 m of it (0.2 m is 0.1 rad of turn):
  // about 63, each 7 scans apart, the 6 between them tracked.
  EXPECT_GE(s.keyframes, 55u);
  EXPECT_LE(s.keyframes, 70u);
  EXPECT_EQ(r.keyframe_scans.size(), s.keyframes);
  EXPECT_EQ(s.keyframes + s.revisits + s.tracked, s.scans);
  for (std::size_t k = 1; k < r.keyframe_scans.size(); ++k) {
    const Pose2 gap = d.truth[r.keyframe_scans[k - 1]].between(d.truth[r.keyframe_scans[k]]);
    EXPECT_GE(gap.translation().norm(), 0.18) << "keyframe " << k;
  }
  EXPECT_LT(MaxError(d.truth, r.T_world_scan), 0.03);

  // Both thresholds 0 and no revisits: every scan a node, as the sparse
  // logs have it.
  LaserSlam::Options every;
  every.keyframe_min_distance_m = 0.0;
  every.keyframe_min_angle_rad = 0.0;
  every.revisit_radius_m = 0.0;
  const Drive shortd = DriveLaps(0.15);
  const LaserSlamResult all = LaserSlam(every).Run(shortd.input);
  EXPECT_EQ(all.summary.keyframes, shortd.input.size());
  EXPECT_EQ(all.summary.tracked, 0u);
}

// A second lap over the same circle adds (almost) no node: the robot is
// at older keyframes, which it takes up again, with a loop closure each.
TEST(LaserSlamKeyframes, RevisitsAddNoNodesAndKeepTheEstimate) {
  const Drive one = DriveLaps(1.0);
  const Drive three = DriveLaps(3.0);
  const LaserSlamResult r1 = LaserSlam().Run(one.input);
  const LaserSlamResult r3 = LaserSlam().Run(three.input);
  std::cout << r3.summary.BriefReport() << "\nmax error " << MaxError(three.truth, r3.T_world_scan)
            << " m\n";
  // Three times the path, at most a fifth more nodes.
  EXPECT_LE(r3.summary.keyframes, r1.summary.keyframes + r1.summary.keyframes / 5);
  EXPECT_GT(r3.summary.revisits, 2 * r1.summary.keyframes / 2);
  EXPECT_LT(MaxError(three.truth, r3.T_world_scan), 0.04);

  LaserSlam::Options off;
  off.revisit_radius_m = 0.0;
  const LaserSlamResult r3_off = LaserSlam(off).Run(three.input);
  EXPECT_EQ(r3_off.summary.revisits, 0u);
  EXPECT_GT(r3_off.summary.keyframes, 2 * r1.summary.keyframes);
}

// With one loop match per scan, the candidates of a keyframe wait for the
// following scans: deferred and counted, never dropped, and Finish matches
// what is left.
TEST(LaserSlamKeyframes, LoopCandidatesBeyondThePerScanBoundAreDeferredNotDropped) {
  const Drive d = DriveLaps(0.6);
  LaserSlam::Options o;
  o.revisit_radius_m = 0.0;  // loops by the search alone
  o.max_loop_candidates = 3;
  o.loop_min_index_gap = 5;
  o.loop_search_every = 1;
  o.keyframe_min_distance_m = 0.0;  // every scan a keyframe: no scan between to spread them
  o.keyframe_min_angle_rad = 0.0;
  o.max_loop_matches_per_scan = 1;
  OnlineLaserSlam slam(o);
  std::size_t matched = 0, deferred_seen = 0;
  for (const SlamScan& s : d.input) {
    const KeyframeUpdate u = slam.AddScan(s);
    EXPECT_LE(u.loop_candidates, 1u);
    matched += u.loop_candidates;
    deferred_seen += u.loops_deferred > 0 ? 1 : 0;
  }
  EXPECT_GT(deferred_seen, 0u);
  EXPECT_GT(slam.summary().loops_pending, 0u);
  const LaserSlamResult r = slam.Finish();
  std::cout << r.summary.BriefReport() << "\n";
  EXPECT_EQ(r.summary.loops_pending, 0u);
  EXPECT_GT(r.summary.loop_candidates, matched);  // Finish matched the rest
  EXPECT_EQ(r.summary.loops_accepted + r.summary.loops_rejected, r.summary.loop_candidates);
  EXPECT_GT(r.summary.loops_deferred, 0u);
}

// No odometry at all: the constant-velocity guess in the wider window is the
// motion model, and the estimate stays close to the truth.
TEST(LaserSlamKeyframes, LaserOnlyFollowsTheRobotWithoutOdometry) {
  Drive d = DriveLaps(1.2);
  for (SlamScan& s : d.input) {
    s.has_odometry = false;
    s.T_odom_base = Pose2(1e3, -1e3, 2.0);  // ignored
  }
  const LaserSlamResult r = LaserSlam().Run(d.input);
  std::cout << r.summary.BriefReport() << "\nmax error " << MaxError(d.truth, r.T_world_scan)
            << " m\n";
  EXPECT_EQ(r.summary.scans_without_odometry, d.input.size());
  EXPECT_EQ(r.summary.tracking_failed, 0u);
  EXPECT_LT(MaxError(d.truth, r.T_world_scan), 0.05);

  OnlineLaserSlam slam;
  (void)slam.AddScan(d.input[0]);
  EXPECT_THROW((void)slam.MapToOdom(), InputError);  // no odometry: no map -> odom
  // A clock that steps back (Radish intel has such scans): the last step
  // is the guess, and the scan is placed.
  (void)slam.AddScan(d.input[1]);
  SlamScan back = d.input[2];
  back.scan.t = -1.0;
  const KeyframeUpdate u = slam.AddScan(back);
  EXPECT_TRUE(u.matched);
  EXPECT_LT(d.truth[0].between(d.truth[2]).between(u.T_world_scan).translation().norm(), 0.02);
  EXPECT_EQ(slam.num_scans(), 3u);
}

// A scan of a laser that sees the whole turn (719 beams over 359 degrees).
SlamScan FullTurnScan(const std::vector<Wall>& room, const Pose2& T_world_laser, double t) {
  const double fov = 2.0 * M_PI * 718.0 / 719.0;
  return {testing::CastScan(room, T_world_laser, 719, 0.02, 8.0, t, {}, fov), Pose2(), false};
}

// Laser only, a keyframe far from the constant-velocity guess (the sparse
// logs step up to 1 m and 60 degrees): the global search over the window
// around the guess finds it, 1.5 m and 1 rad away, with no rival peak.
TEST(LaserSlamKeyframes, TheGlobalSearchPlacesAKeyframeFarFromTheGuess) {
  const std::vector<Wall> room = Room();
  const Pose2 start(-1.0, 0.5, 0.2);
  const Pose2 step(1.2, -0.9, 1.0);  // 1.5 m and 1 rad: the guess (no motion yet) is start
  const SlamScan a = FullTurnScan(room, start, 0.0);
  const SlamScan b = FullTurnScan(room, start * step, 0.1);
  OnlineLaserSlam slam;
  (void)slam.AddScan(a);
  const KeyframeUpdate u = slam.AddScan(b);
  std::cout << u.BriefReport() << "\n" << slam.summary().BriefReport() << "\n";
  EXPECT_TRUE(u.keyframe);
  EXPECT_TRUE(u.matched);
  const Pose2 e = step.between(u.T_world_scan);
  EXPECT_LT(e.translation().norm(), 0.03);
  EXPECT_LT(std::abs(e.theta()), 0.01);
  EXPECT_EQ(slam.summary().global_searches, 1u);
  EXPECT_EQ(slam.summary().global_placed, 1u);
  EXPECT_EQ(slam.summary().global_ambiguous, 0u);

  // Off: the wide correlative window instead, no global search counted.
  LaserSlam::Options off;
  off.global_search_window_m = 0.0;
  OnlineLaserSlam old(off);
  (void)old.AddScan(a);
  (void)old.AddScan(b);
  EXPECT_EQ(old.summary().global_searches, 0u);
}

// A room that looks the same turned by pi (an empty rectangle, the scan from
// its centre): the two peaks score alike, the wider submap cannot tell them
// apart (it is the same one scan), and the peak nearest the guess is taken,
// as documented (Options::global_search_*), whichever is the truth. Every
// heading is searched, so that both peaks are in the window. (Without the
// free-space check, which would take whichever twin it scores higher by a
// hair: the twins are alike there too.)
TEST(LaserSlamKeyframes, AnAmbiguousGlobalSearchTakesThePeakNearestTheGuess) {
  const std::vector<Wall> room = testing::Box(-4.0, -2.5, 4.0, 2.5);
  LaserSlam::Options o;
  o.global_search_window_rad = M_PI;
  o.global_search_verify_radius_m = 0.0;
  const SlamScan a = FullTurnScan(room, Pose2(), 0.0);
  for (const double theta : {0.6, 2.6}) {
    const Pose2 truth(0.0, 0.0, theta);
    const SlamScan b = FullTurnScan(room, truth, 0.1);
    OnlineLaserSlam slam(o);
    (void)slam.AddScan(a);
    const KeyframeUpdate u = slam.AddScan(b);
    std::cout << u.BriefReport() << "\n" << slam.summary().BriefReport() << "\n";
    EXPECT_EQ(slam.summary().global_searches, 1u);
    EXPECT_EQ(slam.summary().global_widened, 1u);
    EXPECT_EQ(slam.summary().global_ambiguous, 1u);
    EXPECT_TRUE(u.matched);
    // The guess is heading 0: 0.6 is nearer than 0.6 - pi, and 2.6 - pi
    // (the twin) nearer than 2.6.
    const double expected = theta < M_PI / 2 ? theta : theta - M_PI;
    EXPECT_LT(std::abs(std::remainder(u.T_world_scan.theta() - expected, 2 * M_PI)), 0.02) << theta;
    EXPECT_LT(u.T_world_scan.translation().norm(), 0.05) << theta;
  }
  // The default heading window (+-1.6 rad about the last heading) holds
  // only the twin at 0.6, not the one at 0.6 - pi: no rival.
  OnlineLaserSlam slam;
  (void)slam.AddScan(a);
  const KeyframeUpdate u = slam.AddScan(FullTurnScan(room, Pose2(0.0, 0.0, 0.6), 0.1));
  EXPECT_EQ(slam.summary().global_ambiguous, 0u);
  EXPECT_EQ(slam.summary().global_widened, 0u);
  EXPECT_LT(std::abs(u.T_world_scan.theta() - 0.6), 0.02);
}

// The map -> odom correction composes with the odometry to the estimate.
TEST(LaserSlamKeyframes, MapToOdomComposesWithTheOdometryToTheEstimate) {
  const Drive d = DriveLaps(0.5);
  OnlineLaserSlam slam;
  for (const SlamScan& s : d.input) {
    (void)slam.AddScan(s);
    const Pose2 e = (slam.MapToOdom() * s.T_odom_base).between(slam.CurrentPose());
    ASSERT_LT(e.translation().norm(), 1e-9);
    ASSERT_LT(std::abs(e.theta()), 1e-9);
  }
}

// The real still sensor of the leg_tracker demo (people walk past it, no
// odometry): the robot stays where it is.
TEST(LaserSlamKeyframes, TheLegTrackerDemoSensorStaysStillWithoutOdometry) {
  evaluation::LegTrackerReader::Options ro;
  ro.nan_as_invalid = true;
  const std::vector<evaluation::LegTrackerScan> scans =
      evaluation::LegTrackerReader(ro)
          .ReadScans(bcm::testing::SharedData(
              "people/leg_tracker/demo_stationary_simple_environment_scans.txt"))
          .scans;
  ASSERT_GT(scans.size(), 1000u);
  OnlineLaserSlam slam;
  double worst_m = 0.0, worst_rad = 0.0;
  for (const evaluation::LegTrackerScan& s : scans) {
    SlamScan in{s.scan, Pose2(), false};
    (void)slam.AddScan(in);
    worst_m = std::max(worst_m, slam.CurrentPose().translation().norm());
    worst_rad = std::max(worst_rad, std::abs(slam.CurrentPose().theta()));
  }
  const LaserSlamResult r = slam.Finish();
  std::cout << r.summary.BriefReport() << "\nlargest offset " << worst_m << " m, " << worst_rad
            << " rad\n";
  EXPECT_LT(worst_m, 0.05);
  EXPECT_LT(worst_rad, 0.02);
  EXPECT_LE(r.summary.keyframes, 3u);
}

// A featureless corridor: a match there slides along the corridor's axis
// (its Laplace covariance does not show it), so loop closures and revisits
// of such scans are rejected as degenerate and counted, not accepted
// (Options::min_loop_normal_spread). Accepted, the revisits hold the robot
// at the keyframes it passes: 13 nodes for 24 m of corridor. (The
// consecutive matches slide there too, whatever the loop rule: their
// information along the corridor comes from the field's ripple.)
TEST(LaserSlamKeyframes, DegenerateLoopClosuresInACorridorAreRejectedAndCounted) {
  // Two walls 2 m apart, 40 m long: the ends are beyond the laser's 8 m.
  const std::vector<Wall> corridor = {{{-20.0, -1.0}, {20.0, -1.0}}, {{-20.0, 1.0}, {20.0, 1.0}}};
  std::vector<SlamScan> input;
  Pose2 T_world_laser(-6.0, 0.0, 0.0), T_odom_laser;
  auto add = [&](const Pose2& step, int n) {
    for (int i = 0; i < n; ++i) {
      input.push_back(
          {testing::CastScan(corridor, T_world_laser, 361, 0.02, 8.0, 0.1 * input.size()),
           T_odom_laser});
      T_world_laser = T_world_laser * step;
      T_odom_laser = T_odom_laser * step;
    }
  };
  add(Pose2(0.3, 0.0, 0.0), 40);        // 12 m down the corridor
  add(Pose2(0.0, 0.0, M_PI / 10), 10);  // turn round on the spot
  add(Pose2(0.3, 0.0, 0.0), 40);        // and back
  LaserSlam::Options o;
  o.loop_min_index_gap = 10;
  o.loop_search_every = 1;
  const LaserSlamResult r = LaserSlam(o).Run(input);
  std::cout << r.summary.BriefReport() << "\n";
  EXPECT_GT(r.summary.loops_degenerate, 100u);
  EXPECT_EQ(r.summary.loops_accepted, 0u);
  EXPECT_LE(r.summary.loops_degenerate, r.summary.loops_rejected);
  EXPECT_EQ(r.summary.revisits, 0u);
  EXPECT_EQ(r.summary.keyframes, input.size());

  o.min_loop_normal_spread = 0.0;
  const LaserSlamResult off = LaserSlam(o).Run(input);
  std::cout << off.summary.BriefReport() << "\n";
  EXPECT_EQ(off.summary.loops_degenerate, 0u);
  EXPECT_GT(off.summary.revisits, 20u);
  EXPECT_LT(off.summary.keyframes, input.size() / 4);
}

// Laser only on the Radish seattle log (real scans, odometry removed): at
// scan 97 the robot turns 25 degrees right into a corner the submap has not
// seen, and the corridor's fits turned by about 90 degrees score higher than
// the truth (0.38 against 0.32). Those fits see through the walls the robot
// has just passed: the free-space check of the keyframes around
// (Options::global_search_verify_radius_m) takes the right turn instead.
// Without the check the keyframe is placed turned by 68 degrees left.
// The scans of a shared Radish log, in file order.
std::vector<evaluation::CarmenScan> RadishScans(const std::string& name) {
  evaluation::CarmenReader::Options o;
  o.allow_time_regressions = true;
  const std::string path = testing::SharedData("slam/radish/" + name + "-corrected.log.gz");
  return evaluation::CarmenReader(o).Read(path).scans;
}

TEST(LaserSlamKeyframes, TheFreeSpaceCheckRejectsACornerFitThatSeesThroughWalls) {
  const std::vector<evaluation::CarmenScan> log = RadishScans("seattle");
  ASSERT_EQ(log.size(), 241u);
  std::vector<SlamScan> input;
  for (const auto& s : log) input.push_back({s.scan, Pose2(), false});
  const auto turn_error = [&](const LaserSlamResult& r) {
    const double truth =
        log[96].reference_T_world_base.between(log[97].reference_T_world_base).theta();
    const double estimate = r.T_world_scan[96].between(r.T_world_scan[97]).theta();
    return std::abs(std::remainder(estimate - truth, 2 * M_PI));
  };
  const LaserSlamResult on = LaserSlam().Run(input);
  std::cout << on.summary.BriefReport() << "\nturn error at scan 97 " << turn_error(on) << "\n";
  EXPECT_GE(on.summary.global_free_space_changed, 1u);
  EXPECT_LT(turn_error(on), 0.1);
  LaserSlam::Options o;
  o.global_search_verify_radius_m = 0.0;
  const LaserSlamResult off = LaserSlam(o).Run(input);
  std::cout << off.summary.BriefReport() << "\nturn error at scan 97 " << turn_error(off) << "\n";
  EXPECT_EQ(off.summary.global_free_space_changed, 0u);
  EXPECT_GT(turn_error(off), 1.0);
}

// The map a run leaves, as a saved map: every keyframe at its pose, every
// constraint, through the file format and back; nothing to export before a
// scan, and exporting changes nothing.
TEST(LaserSlamKeyframes, ExportMapHoldsTheKeyframesAndTheGraph) {
  OnlineLaserSlam slam;
  EXPECT_THROW((void)slam.ExportMap("none"), InputError);
  const Drive d = DriveLaps(1.2);
  for (const SlamScan& s : d.input) (void)slam.AddScan(s);
  const std::vector<Pose2> before = slam.poses();
  const SlamMap map = slam.ExportMap("drive");
  EXPECT_EQ(slam.poses(), before);
  ASSERT_EQ(map.keyframes.size(), slam.num_keyframes());
  EXPECT_EQ(map.source, "drive");
  EXPECT_EQ(map.sensor, SensorOf(d.input[0].scan));
  for (std::size_t k = 0; k < map.keyframes.size(); ++k) {
    EXPECT_EQ(map.keyframes[k].T_world_scan, before[slam.keyframe_scans()[k]]) << k;
    EXPECT_EQ(map.keyframes[k].scan, d.input[slam.keyframe_scans()[k]].scan) << k;
  }
  // Odometry and a scan match per keyframe step at least, loops and revisits.
  EXPECT_GE(map.constraints.size(), 2 * (map.keyframes.size() - 1));
  bool loops = false;
  for (const SlamMapConstraint& c : map.constraints) {
    loops = loops || c.kind == ConstraintKind::kLoopClosure;
  }
  EXPECT_TRUE(loops);
  EXPECT_EQ(DeserializeSlamMap(SerializeSlamMap(map), "memory"), map);
}

// The room's map as a saved map: every 10th scan of a lap at its true pose.
std::shared_ptr<const Relocalizer> SavedRoomMap() {
  const Drive lap = DriveLaps(1.0);
  std::vector<LaserScan> scans;
  std::vector<Pose2> poses;
  for (std::size_t i = 0; i < lap.truth.size(); i += 10) {
    scans.push_back(lap.input[i].scan);
    poses.push_back(lap.truth[i]);
  }
  return std::make_shared<const Relocalizer>(MakeSlamMap(scans, poses, "room"));
}

// Half a lap (no loop to close) started 8 cm and 1.7 degrees off in the
// saved map's frame: the largest error, in that frame, of the poses after
// Finish.
double HalfLapErrorStartedOff(const std::shared_ptr<const Relocalizer>& saved,
                              LaserSlamSummary* summary) {
  const Drive d = DriveLaps(0.5);
  const Pose2 T_map_world = d.truth[0] * Pose2(0.06, -0.05, 0.03);
  OnlineLaserSlam slam;
  if (saved) slam.SetPriorMap(saved, T_map_world);
  for (const SlamScan& s : d.input) (void)slam.AddScan(s);
  const LaserSlamResult r = slam.Finish();
  *summary = r.summary;
  double worst = 0.0;
  for (std::size_t i = 0; i < d.truth.size(); ++i) {
    const Pose2 T_map_scan = T_map_world * r.T_world_scan[i];
    worst = std::max(worst, (T_map_scan.translation() - d.truth[i].translation()).norm());
  }
  return worst;
}

TEST(LaserSlamKeyframes, InASavedMapTheKeyframesAreTiedToItAndTheStartsErrorGoes) {
  LaserSlamSummary tied, alone;
  const double with_map = HalfLapErrorStartedOff(SavedRoomMap(), &tied);
  const double without = HalfLapErrorStartedOff(nullptr, &alone);
  EXPECT_GT(without, 0.07);  // the start's error stays in a new map
  EXPECT_LT(with_map, 0.02);
  EXPECT_EQ(tied.prior_map_matches + tied.prior_map_misses, tied.keyframes);
  EXPECT_GE(tied.prior_map_matches, tied.keyframes - 1);
  EXPECT_EQ(alone.prior_map_matches + alone.prior_map_misses, 0u);
  EXPECT_NE(tied.BriefReport().find("in the saved map"), std::string::npos);
}

TEST(LaserSlamKeyframes, ASavedMapIsSetBeforeTheFirstScanOnly) {
  const auto saved = SavedRoomMap();
  OnlineLaserSlam slam;
  EXPECT_THROW(slam.SetPriorMap(nullptr, Pose2()), InputError);
  EXPECT_THROW(slam.SetPriorMap(saved, Pose2(NAN, 0.0, 0.0)), InputError);
  const Drive d = DriveLaps(0.05);
  (void)slam.AddScan(d.input[0]);
  try {
    slam.SetPriorMap(saved, Pose2());
    ADD_FAILURE() << "accepted after the first scan";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("before the first scan"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slam.summary().prior_map_matches, 0u);
  EXPECT_THROW((void)saved->Track(d.input[0].scan, d.truth[0], -0.1, 0.1), InputError);
  EXPECT_THROW((void)saved->Track(d.input[0].scan, d.truth[0], 0.1, 4.0), InputError);
}

}  // namespace
}  // namespace bcm::estimation

#include "bcm/estimation/slam/laser_slam.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/estimation/slam/occupancy_grid.h"
#include "bcm/evaluation/datasets/carmen_reader.h"
#include "bcm/evaluation/datasets/relations_reader.h"
#include "bcm/evaluation/slam/slam_evaluation.h"

#include "testing/synthetic_scan.h"
#include "testing/test_data.h"

namespace bcm::estimation {
namespace {

// The first 200 scans of the Intel 910-scan log, scored on the Kuemmerle
// relations with both ends among them. The full log (97 relations) is the
// benchmark's job; this keeps the test within a few seconds.
TEST(LaserSlam, CorrectsTheStartOfTheIntelLogFarBeyondOdometry) {
  evaluation::CarmenReader::Options ro;
  ro.allow_time_regressions = true;
  const evaluation::CarmenLog log = evaluation::CarmenReader(ro).Read(
      bcm::testing::SharedData("slam/intel/intel_910_flaser_abs_time.log"));
  const std::size_t n = 200;
  ASSERT_GE(log.scans.size(), n);
  std::vector<SlamScan> input;
  std::vector<double> times;
  std::vector<Pose2> odometry;
  for (std::size_t i = 0; i < n; ++i) {
    // Only ranges and raw odometry enter SLAM.
    input.push_back({log.scans[i].scan, log.scans[i].T_odom_base});
    times.push_back(log.scans[i].scan.t);
    odometry.push_back(log.scans[i].T_odom_base);
  }
  const LaserSlamResult r = LaserSlam().Run(input);
  ASSERT_EQ(r.T_world_scan.size(), n);
  EXPECT_EQ(r.summary.scans, n);
  // Each scan a keyframe, a revisit of an older one, or tracked between them.
  EXPECT_EQ(r.summary.keyframes + r.summary.revisits + r.summary.tracked, n);
  EXPECT_EQ(r.summary.matches_accepted + r.summary.matches_rejected, r.summary.keyframes - 1);
  EXPECT_GT(r.summary.loops_accepted, 10u);
  EXPECT_EQ(r.summary.loops_accepted + r.summary.loops_rejected, r.summary.loop_candidates);
  EXPECT_TRUE(r.summary.final_solve.usable()) << r.summary.final_solve.BriefReport();

  const evaluation::RelationsFile relations =
      evaluation::RelationsReader().Read(bcm::testing::SharedData("slam/intel/intel.relations"));
  const evaluation::RelationMatching m = MatchRelationsToScans(relations.relations, times);
  ASSERT_GE(m.matched.size(), 10u);
  const evaluation::RelationsScore slam =
      ScoreRelations(relations.relations, m.matched, r.T_world_scan);
  const evaluation::RelationsScore odo = ScoreRelations(relations.relations, m.matched, odometry);
  std::cout << r.summary.BriefReport() << "\nslam " << slam.BriefReport() << "\nodometry "
            << odo.BriefReport() << "\n";
  // Measured: 13 relations, 0.049 m / 0.30 deg (odometry 0.76 m / 8.7 deg).
  EXPECT_LT(slam.trans_mean_m, 0.1);
  EXPECT_LT(slam.rot_mean_deg, 0.6);
  EXPECT_LT(slam.trans_mean_m, odo.trans_mean_m / 5);
  EXPECT_LT(slam.rot_mean_deg, odo.rot_mean_deg / 5);
}

// Intel scans 735-752 pass places that every earlier pass crossed the other
// way: the 180-degree laser saw them from their other side, and a loop
// candidate's submap of 5 keyframes (loop_submap_radius 2) covers too little
// of what the scan sees for its true match to score min_loop_score, so no
// loop closure held the stretch (docs/slam.md, "Loop closure"). The
// Kuemmerle relation 279 -> 742 measures it: measured 0.170 m off with
// radius 2, 0.049 m with the default 4 (GMapping's reference: 0.022 m).
TEST(LaserSlam, LoopSubmapTiesAStretchPassedTheOtherWayToTheMap) {
  evaluation::CarmenReader::Options ro;
  ro.allow_time_regressions = true;
  const evaluation::CarmenLog log = evaluation::CarmenReader(ro).Read(
      bcm::testing::SharedData("slam/intel/intel_910_flaser_abs_time.log"));
  std::vector<SlamScan> input;
  std::vector<double> times;
  for (const auto& s : log.scans) {
    input.push_back({s.scan, s.T_odom_base});
    times.push_back(s.scan.t);
  }
  const evaluation::RelationsFile relations =
      evaluation::RelationsReader().Read(bcm::testing::SharedData("slam/intel/intel.relations"));
  const evaluation::RelationMatching m = MatchRelationsToScans(relations.relations, times);
  std::vector<evaluation::RelationMatch> stretch;
  for (const evaluation::RelationMatch& match : m.matched) {
    if (match.scan1 == 279 && match.scan2 == 742) stretch.push_back(match);
  }
  ASSERT_EQ(stretch.size(), 1u);
  const auto error_m = [&](int radius) {
    LaserSlam::Options o;
    o.loop_submap_radius = radius;
    o.online_solve_budget_s = 1e6;  // the map independent of the machine's load
    const LaserSlamResult r = LaserSlam(o).Run(input);
    const double e = ScoreRelations(relations.relations, stretch, r.T_world_scan).trans_mean_m;
    std::cout << "loop_submap_radius " << radius << ": relation 279 -> 742 off by " << e << " m; "
              << r.summary.BriefReport() << "\n";
    return e;
  };
  EXPECT_EQ(LaserSlam::Options().loop_submap_radius, 4);
  EXPECT_LT(error_m(4), 0.08);
  EXPECT_GT(error_m(2), 0.12);
}

// LaserSlam::Run is OnlineLaserSlam run to the end: the same poses, exactly.
TEST(OnlineLaserSlam, RunToTheEndGivesTheBatchResult) {
  const evaluation::CarmenLog log = evaluation::CarmenReader().Read(
      bcm::testing::SharedData("slam/intel/intel_910_flaser_abs_time.log"));
  const std::size_t n = 120;
  ASSERT_GE(log.scans.size(), n);
  std::vector<SlamScan> input;
  for (std::size_t i = 0; i < n; ++i)
    input.push_back({log.scans[i].scan, log.scans[i].T_odom_base});
  const LaserSlamResult batch = LaserSlam().Run(input);

  OnlineLaserSlam online;
  std::size_t solves = 0, loops = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const KeyframeUpdate u = online.AddScan(input[i]);
    EXPECT_EQ(u.index, i);
    EXPECT_EQ(online.num_scans(), i + 1);
    EXPECT_EQ(online.poses().size(), i + 1);
    EXPECT_EQ(online.CurrentPose(), u.T_world_scan);
    EXPECT_EQ(u.loop_scores.size(), u.loop_candidates);
    solves += u.solved ? 1 : 0;
    loops += u.loops_accepted;
  }
  EXPECT_GT(solves, 0u);  // loops closed and were solved online
  EXPECT_EQ(online.summary().solves, solves);
  EXPECT_EQ(online.summary().loops_accepted, loops);
  const LaserSlamResult r = online.Finish();
  ASSERT_EQ(r.T_world_scan.size(), n);
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(r.T_world_scan[i], batch.T_world_scan[i]) << i;
  EXPECT_EQ(r.summary.loops_accepted, batch.summary.loops_accepted);
  EXPECT_EQ(r.summary.solves, batch.summary.solves);
  EXPECT_EQ(r.summary.solves, solves + 1);  // + the final solve

  // The map of the current poses.
  OccupancyGrid grid;
  const OccupancyGridSummary map = online.BuildMap(&grid);
  EXPECT_EQ(map.scans, online.num_keyframes());
  EXPECT_GT(map.free_cells, 10 * map.occupied_cells);
}

// 181 beams over 180 degrees, every one 3 m.
LaserScan SmallScan() {
  LaserScan s;
  s.angle_min_rad = -M_PI / 2;
  s.angle_increment_rad = M_PI / 180;
  s.range_min_m = 0.01;
  s.range_max_m = 50.0;
  s.ranges_m.assign(181, 3.0);
  return s;
}

TEST(OnlineLaserSlam, BadScanThrowsAndChangesNothing) {
  OnlineLaserSlam slam;
  EXPECT_THROW((void)slam.Finish(), InputError);
  EXPECT_THROW((void)slam.CurrentPose(), InputError);
  OccupancyGrid grid;
  EXPECT_THROW((void)slam.BuildMap(&grid), InputError);
  const LaserScan good = SmallScan();
  (void)slam.AddScan({good, Pose2()});
  (void)slam.AddScan({good, Pose2(0.1, 0.0, 0.0)});
  const std::vector<Pose2> before = slam.poses();
  const LaserSlamSummary summary_before = slam.summary();
  LaserScan bad = good;
  bad.ranges_m[3] = NAN;
  try {
    (void)slam.AddScan({bad, Pose2(0.2, 0.0, 0.0)});
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scan 2"), std::string::npos) << e.what();
  }
  try {
    (void)slam.AddScan({good, Pose2(0.2, INFINITY, 0.0)});
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("odometry is not finite"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slam.num_scans(), 2u);
  EXPECT_EQ(slam.poses(), before);
  EXPECT_EQ(slam.summary().scans, summary_before.scans);
  EXPECT_EQ(slam.summary().matches_accepted, summary_before.matches_accepted);
  // And it goes on.
  const KeyframeUpdate u = slam.AddScan({good, Pose2(0.2, 0.0, 0.0)});
  EXPECT_EQ(u.index, 2u);
  EXPECT_EQ(slam.Finish().T_world_scan.size(), 3u);
}

using testing::Wall;

// A 10 m x 7 m room with two boxes: no symmetry.
std::vector<Wall> Room() {
  std::vector<Wall> room = testing::Box(-5.0, -3.5, 5.0, 3.5);
  for (const Wall& s : testing::Box(1.0, 0.8, 2.0, 1.4)) room.push_back(s);
  for (const Wall& s : testing::Box(-3.0, -2.5, -2.6, -1.0)) room.push_back(s);
  return room;
}

// A 181-beam scan over 180 degrees from T_world_laser, by ray casting.
LaserScan Simulate(const std::vector<Wall>& world, const Pose2& T_world_laser, double t) {
  return testing::CastScan(world, T_world_laser, 181, 0.01, 50.0, t);
}

// Odometry that jumps 80 degrees in heading between two scans (as in the
// Radish seattle log): beyond the normal search window, found by the wide
// recovery search, whose step then gets no odometry factor.
TEST(LaserSlam, RecoverySearchFindsAnOdometryHeadingJump) {
  const std::vector<Wall> room = Room();
  std::vector<Pose2> truth;
  std::vector<SlamScan> input;
  Pose2 T_world_base(-3.0, 0.5, 0.0), T_odom_base;
  for (int i = 0; i < 14; ++i) {
    truth.push_back(T_world_base);
    input.push_back({Simulate(room, T_world_base, 0.1 * i), T_odom_base});
    const Pose2 step(0.3, 0.0, 0.08);
    T_world_base = T_world_base * step;
    // The odometry of step 7 -> 8 turns 80 degrees more than the robot did.
    T_odom_base = T_odom_base * (i == 7 ? Pose2(0.3, 0.0, 0.08 + 80.0 * M_PI / 180) : step);
  }
  auto max_errors = [&](const std::vector<Pose2>& est) {
    double dt = 0.0, dr = 0.0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      const Pose2 e = (truth[0].between(truth[i])).between(est[i]);
      dt = std::max(dt, e.translation().norm());
      dr = std::max(dr, std::abs(e.theta()));
    }
    return std::make_pair(dt, dr);
  };
  const LaserSlamResult r = LaserSlam().Run(input);
  EXPECT_EQ(r.summary.matches_recovered, 1u) << r.summary.BriefReport();
  EXPECT_EQ(r.summary.matches_accepted, 13u) << r.summary.BriefReport();
  const auto [dt, dr] = max_errors(r.T_world_scan);
  std::cout << r.summary.BriefReport() << "\nmax error " << dt << " m, " << dr << " rad\n";
  EXPECT_LT(dt, 0.05);
  EXPECT_LT(dr, 0.02);

  // Without the recovery search the jump stays in the trajectory.
  LaserSlam::Options o;
  o.recovery_below_score = 0.0;
  const LaserSlamResult no = LaserSlam(o).Run(input);
  EXPECT_EQ(no.summary.matches_recovered, 0u);
  EXPECT_GT(max_errors(no.T_world_scan).second, 0.5);
}

// Local anchor constraints tie scan i to the submap ending at scan
// i - anchor_gap. Here every consecutive match is refused (min_match_score
// 1), so the chain is odometry that turns 0.03 rad too much per step; the
// anchors, matched in the room, take the drift out (what remains is on the
// first scans, before the first anchor: measured 0.042 rad against 0.45
// without), and each scan from anchor_gap on gets one.
TEST(LaserSlam, LocalAnchorsTieEachScanToAnOlderPartOfTheMap) {
  const std::vector<Wall> room = Room();
  std::vector<Pose2> truth;
  std::vector<SlamScan> input;
  Pose2 T_world_base(-3.0, 0.0, 0.0), T_odom_base;
  const std::size_t n = 16;
  for (std::size_t i = 0; i < n; ++i) {
    truth.push_back(T_world_base);
    input.push_back({Simulate(room, T_world_base, 0.1 * i), T_odom_base});
    const Pose2 step(0.3, 0.0, 0.04);
    T_world_base = T_world_base * step;
    T_odom_base = T_odom_base * Pose2(0.3, 0.0, 0.07);
  }
  auto max_heading_error = [&](const std::vector<Pose2>& est) {
    double dr = 0.0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      dr = std::max(dr, std::abs((truth[0].between(truth[i])).between(est[i]).theta()));
    }
    return dr;
  };
  LaserSlam::Options o;
  o.min_match_score = 1.0;
  o.recovery_below_score = 0.0;
  o.anchor_gap = 0;
  const LaserSlamResult off = LaserSlam(o).Run(input);
  EXPECT_EQ(off.summary.matches_accepted, 0u);
  EXPECT_EQ(off.summary.anchors_accepted + off.summary.anchors_rejected, 0u);
  // 15 steps of 0.03 rad.
  EXPECT_GT(max_heading_error(off.T_world_scan), 0.4);

  o.anchor_gap = 4;
  o.anchors_per_scan = 1;
  o.anchor_every = 1;
  // The guess drifts 0.12 rad over 4 steps: a window wider than the default.
  o.anchor_window_m = 0.5;
  o.anchor_window_rad = 0.35;
  const LaserSlamResult on = LaserSlam(o).Run(input);
  std::cout << on.summary.BriefReport() << "\nmax heading error "
            << max_heading_error(on.T_world_scan) << " rad\n";
  EXPECT_EQ(on.summary.anchors_accepted, n - 4) << on.summary.BriefReport();
  EXPECT_EQ(on.summary.anchors_rejected, 0u);
  EXPECT_LT(max_heading_error(on.T_world_scan), 0.06);
}

TEST(LaserSlam, BadInputThrowsNamingTheScan) {
  const LaserSlam slam;
  EXPECT_THROW((void)slam.Run({}), InputError);
  std::vector<SlamScan> input(3, SlamScan{SmallScan(), Pose2()});
  input[2].scan.ranges_m[5] = NAN;
  try {
    (void)slam.Run(input);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scan 2"), std::string::npos) << e.what();
  }
  input[2].scan = SmallScan();
  input[1].T_odom_base = Pose2(0.0, NAN, 0.0);
  try {
    (void)slam.Run(input);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scan 1: odometry is not finite"), std::string::npos)
        << e.what();
  }
}

TEST(LaserSlamOptions, DefaultsAreValidAndEachBadFieldIsRejected) {
  std::string why;
  EXPECT_TRUE(LaserSlam::Options().IsValid(&why)) << why;
  EXPECT_EQ(LaserSlam::Options().graph.loop_closure_loss, RobustLoss::kCauchy);
  using O = LaserSlam::Options;
  const std::vector<std::pair<std::function<void(O*)>, const char*>> cases = {
      {[](O* o) { o->filter.voxel_size_m = -1; }, "filter.voxel_size_m"},
      {[](O* o) { o->matcher.sigma_m = 0; }, "matcher.sigma_m"},
      {[](O* o) { o->graph.num_threads = 0; }, "graph.num_threads"},
      {[](O* o) { o->loop_search_window_m = -1; }, "loop_search_window_m"},
      {[](O* o) { o->loop_search_window_rad = 5; }, "loop_search_window_rad"},
      {[](O* o) { o->submap_scans = 0; }, "submap_scans"},
      {[](O* o) { o->odometry_sigma_rad = 0; }, "odometry_sigma"},
      {[](O* o) { o->match_sigma_m = NAN; }, "match_sigma"},
      {[](O* o) { o->loop_sigma_m = -1; }, "loop_sigma"},
      {[](O* o) { o->min_match_score = 2; }, "min_match_score"},
      {[](O* o) { o->min_loop_score = -0.1; }, "min_loop_score"},
      {[](O* o) { o->loop_submap_radius = -1; }, "loop_submap_radius"},
      {[](O* o) { o->loop_search_radius_m = 0; }, "loop_search_radius_m"},
      {[](O* o) { o->loop_min_index_gap = 0; }, "loop_min_index_gap"},
      {[](O* o) { o->loop_search_every = 0; }, "loop_search_every"},
      {[](O* o) { o->max_loop_candidates = 0; }, "max_loop_candidates"},
      {[](O* o) { o->solve_every_loops = 0; }, "solve_every_loops"},
      {[](O* o) { o->anchors_per_scan = 0; }, "anchors_per_scan"},
      {[](O* o) { o->anchor_every = 0; }, "anchor_every"},
      {[](O* o) { o->anchor_window_m = -1.0; }, "anchor_window_m"},
      {[](O* o) { o->anchor_window_rad = 4.0; }, "anchor_window_rad"},
      {[](O* o) { o->anchor_gap = -1; }, "anchor_gap"},
      {[](O* o) { o->anchor_submap_scans = 0; }, "anchor_submap_scans"},
      {[](O* o) { o->odometry_sigma_m_per_m = -0.1; }, "odometry_sigma_m_per_m"},
      {[](O* o) { o->odometry_sigma_rad_per_rad = NAN; }, "odometry_sigma_rad_per_rad"},
      {[](O* o) { o->match_covariance_scale = 0.5; }, "match_covariance_scale"},
      {[](O* o) { o->min_match_sigma_rad = 0.0; }, "min_match_sigma"},
      {[](O* o) { o->recovery_below_score = 1.5; }, "recovery_below_score"},
      {[](O* o) { o->recovery_min_score = -1.0; }, "recovery_min_score"},
      {[](O* o) { o->recovery_window_m = -1.0; }, "recovery_window_m"},
      {[](O* o) { o->recovery_window_rad = 4.0; }, "recovery_window_rad"},
      {[](O* o) { o->online_solve_budget_s = 0.0; }, "online_solve_budget_s"},
      {[](O* o) { o->online_max_iterations = 0; }, "online_max_iterations"},
      {[](O* o) { o->online_function_tolerance = -1.0; }, "online_function_tolerance"},
      {[](O* o) { o->keyframe_min_distance_m = -0.1; }, "keyframe_min_distance_m"},
      {[](O* o) { o->keyframe_min_angle_rad = NAN; }, "keyframe_min_angle_rad"},
      {[](O* o) { o->keyframe_max_interval_s = -1.0; }, "keyframe_max_interval_s"},
      {[](O* o) { o->tracking_window_m = -1.0; }, "tracking_window_m"},
      {[](O* o) { o->tracking_window_rad = 4.0; }, "tracking_window_rad"},
      {[](O* o) { o->revisit_radius_m = -1.0; }, "revisit_radius_m"},
      {[](O* o) { o->revisit_angle_rad = 4.0; }, "revisit_angle_rad"},
      {[](O* o) { o->revisit_max_correction_m = -1.0; }, "revisit_max_correction_m"},
      {[](O* o) { o->revisit_max_correction_rad = -1.0; }, "revisit_max_correction_rad"},
      {[](O* o) { o->no_odometry_window_m = -1.0; }, "no_odometry_window_m"},
      {[](O* o) { o->no_odometry_window_rad = 4.0; }, "no_odometry_window_rad"},
      {[](O* o) { o->no_odometry_sigma_m = 0.0; }, "no_odometry_sigma"},
      {[](O* o) { o->global_search_window_m = -1.0; }, "global_search_window_m"},
      {[](O* o) { o->global_search_window_rad = 4.0; }, "global_search_window_rad"},
      {[](O* o) { o->no_odometry_max_time_scale = 0.5; }, "no_odometry_max_time_scale"},
      {[](O* o) { o->global_search_submap_scans = -1; }, "global_search_submap_scans"},
      {[](O* o) { o->global_search_resolution_m = 0.0; }, "global_search_resolution_m"},
      {[](O* o) { o->global_search_peaks = 1; }, "global_search_peaks"},
      {[](O* o) { o->global_search_min_separation_m = 0.0; }, "global_search_min_separation_m"},
      {[](O* o) { o->global_search_min_separation_rad = 0.0; }, "global_search_min_separation_rad"},
      {[](O* o) { o->global_search_ambiguity_ratio = 1.5; }, "global_search_ambiguity_ratio"},
      {[](O* o) { o->global_search_refine_window_m = -1.0; }, "global_search_refine_window_m"},
      {[](O* o) { o->global_search_refine_window_rad = 4.0; }, "global_search_refine_window_rad"},
      {[](O* o) { o->global_search_wide_submap_scans = -1; }, "global_search_wide_submap_scans"},
      {[](O* o) { o->global_search_verify_radius_m = -1.0; }, "global_search_verify_radius_m"},
      {[](O* o) { o->min_loop_normal_spread = 0.6; }, "min_loop_normal_spread"},
      {[](O* o) { o->max_loop_matches_per_scan = 0; }, "max_loop_matches_per_scan"},
      {[](O* o) { o->loop_time_budget_s = -1.0; }, "loop_time_budget_s"},
      {[](O* o) { o->prior_map_window_m = -1.0; }, "prior_map_window_m"},
      {[](O* o) { o->prior_map_window_rad = 4.0; }, "prior_map_window_rad"},
      {[](O* o) { o->prior_map_min_score = 1.5; }, "prior_map_min_score"},
      {[](O* o) { o->prior_map_sigma_rad = 0.0; }, "prior_map_sigma_m"},
      {[](O* o) { o->prior_map_initial_sigma_m = NAN; }, "prior_map_initial_sigma_m"},
  };
  for (const auto& [change, field] : cases) {
    O o;
    change(&o);
    EXPECT_FALSE(o.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
    EXPECT_THROW(LaserSlam{o}, std::invalid_argument);
    EXPECT_THROW(OnlineLaserSlam{o}, std::invalid_argument);
  }
}

}  // namespace
}  // namespace bcm::estimation

#include "bcm/estimation/slam/relocalizer.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/estimation/slam/laser_slam.h"
#include "bcm/evaluation/datasets/carmen_reader.h"

#include "testing/synthetic_scan.h"
#include "testing/test_data.h"

namespace bcm::estimation {
namespace {

// An L-shaped room with a pillar and a cupboard: no symmetry, so one pose
// explains a scan.
std::vector<testing::Wall> Room() {
  std::vector<testing::Wall> walls = {{{0, 0}, {10, 0}},
                                      {{10, 0}, {10, 4}},
                                      {{10, 4}, {4, 4}},
                                      {{4, 4}, {4, 9}},
                                      {{4, 9}, {0, 9}},
                                      {{0, 9}, {0, 0}}};
  for (const auto& w : testing::Box(6.0, 1.0, 6.6, 1.6)) walls.push_back(w);
  for (const auto& w : testing::Box(0.0, 6.0, 1.2, 6.5)) walls.push_back(w);
  return walls;
}

// The poses the room's map is scanned from.
std::vector<Pose2> RoomKeyframePoses() {
  return {Pose2(1.5, 1.5, 0.0),
          Pose2(8.5, 2.5, M_PI),
          Pose2(2.0, 7.5, -M_PI / 2),
          Pose2(2.5, 3.5, M_PI / 4),
          Pose2(5.0, 2.5, -2.5)};
}

SlamMap RoomMap() {
  std::vector<LaserScan> scans;
  std::vector<Pose2> poses;
  for (const Pose2& T : RoomKeyframePoses()) {
    poses.push_back(T);
    scans.push_back(testing::CastScan(Room(), T, 361, 0.05, 30.0));
  }
  return MakeSlamMap(scans, poses, "synthetic L room");
}

double AngleErrorDeg(const Pose2& a, const Pose2& b) {
  return std::abs(WrapAngle(a.theta() - b.theta())) * 180.0 / M_PI;
}

TEST(Relocalizer, DefaultOptionsAreValidAndEachBadFieldIsRejected) {
  std::string why;
  EXPECT_TRUE(Relocalizer::Options().IsValid(&why)) << why;
  auto rejects = [](const char* field, auto&& change) {
    Relocalizer::Options o;
    change(o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
  };
  rejects("search_resolution_m", [](auto& o) { o.search_resolution_m = 0.0; });
  rejects("search_sigma_m", [](auto& o) { o.search_sigma_m = -1.0; });
  rejects("search_voxel_m", [](auto& o) { o.search_voxel_m = std::nan(""); });
  rejects("branch_and_bound_depth", [](auto& o) { o.branch_and_bound_depth = 13; });
  rejects("angular_step_range_m", [](auto& o) { o.angular_step_range_m = -1.0; });
  rejects("refine_window_m", [](auto& o) { o.refine_window_m = -1.0; });
  rejects("track_window_rad", [](auto& o) { o.track_window_rad = -0.1; });
  rejects("resolution_m", [](auto& o) { o.resolution_m = 0.0; });
  rejects("sigma_m", [](auto& o) { o.sigma_m = 0.0; });
  rejects("refine_window_rad", [](auto& o) { o.refine_window_rad = 4.0; });
  rejects("fine_angular_step_rad", [](auto& o) { o.fine_angular_step_rad = 0.0; });
  rejects("track_window_m", [](auto& o) { o.track_window_m = -0.1; });
  rejects("min_points", [](auto& o) { o.min_points = 2; });
  rejects("min_score", [](auto& o) { o.min_score = 1.5; });
  rejects("min_search_score", [](auto& o) { o.min_search_score = -0.5; });
  rejects("track_min_score", [](auto& o) { o.track_min_score = -0.1; });
  rejects("min_separation_m", [](auto& o) { o.min_separation_m = 0.0; });
  rejects("min_separation_rad", [](auto& o) { o.min_separation_rad = 0.0; });
  rejects("ambiguity_ratio", [](auto& o) { o.ambiguity_ratio = 0.0; });
  rejects("peaks", [](auto& o) { o.peaks = 1; });
  rejects("second_peak_floor_ratio", [](auto& o) { o.second_peak_floor_ratio = 0.9; });
  rejects("free_space_resolution_m", [](auto& o) { o.free_space_resolution_m = 0.0; });
  rejects("free_space_margin_m", [](auto& o) { o.free_space_margin_m = -0.1; });
  rejects("see_through_weight", [](auto& o) { o.see_through_weight = -1.0; });
  rejects("unexpected_weight", [](auto& o) { o.unexpected_weight = std::nan(""); });
  rejects("filter.max_range_m", [](auto& o) { o.filter.max_range_m = 0.0; });
  Relocalizer::Options bad;
  bad.min_points = 0;
  EXPECT_THROW(Relocalizer(RoomMap(), bad), std::invalid_argument);
}

TEST(Relocalizer, FindsAScanOfTheRoomFromNoGuess) {
  const Relocalizer relocalizer(RoomMap());
  std::cout << relocalizer.summary().BriefReport() << "\n";
  for (const Pose2& truth : {Pose2(3.0, 2.0, 0.7), Pose2(7.5, 3.0, -2.0), Pose2(1.5, 5.0, 1.2)}) {
    const RelocalizationResult r =
        relocalizer.Relocalize(testing::CastScan(Room(), truth, 361, 0.05, 30.0));
    std::cout << r.BriefReport() << "\n";
    ASSERT_TRUE(r.ok) << r.reason;
    EXPECT_LT((r.T_world_scan.translation() - truth.translation()).norm(), 0.05);
    EXPECT_LT(AngleErrorDeg(r.T_world_scan, truth), 1.0);
    const Relocalizer::Options& o = relocalizer.options();
    EXPECT_GE(r.confidence, (1.0 - o.ambiguity_ratio) / (1.0 - o.second_peak_floor_ratio));
    EXPECT_LE(r.confidence, 1.0);
    EXPECT_GT(r.candidates_scored, 0u);

    // Tracking from a guess 0.3 m and 0.2 rad off finds the same pose.
    const LocalizationResult t = relocalizer.Track(
        testing::CastScan(Room(), truth, 361, 0.05, 30.0), truth * Pose2(0.2, -0.2, 0.2));
    ASSERT_TRUE(t.ok) << t.reason;
    EXPECT_LT((t.T_world_scan.translation() - truth.translation()).norm(), 0.05);
    EXPECT_LT(AngleErrorDeg(t.T_world_scan, truth), 1.0);
  }
}

TEST(Relocalizer, RefusesScansItCannotPlace) {
  const Relocalizer relocalizer(RoomMap());
  // No return at all.
  LaserScan blind = testing::CastScan(Room(), Pose2(3, 2, 0), 361, 0.05, 30.0);
  std::fill(blind.ranges_m.begin(), blind.ranges_m.end(), 30.0);
  RelocalizationResult r = relocalizer.Relocalize(blind);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("0 points after preprocessing, need at least 20"), std::string::npos)
      << r.reason;
  EXPECT_FALSE(relocalizer.Track(blind, Pose2(3, 2, 0)).ok);
  // Another laser.
  r = relocalizer.Relocalize(testing::CastScan(Room(), Pose2(3, 2, 0), 181, 0.05, 30.0));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("beam count 181 differs from the map's 361"), std::string::npos)
      << r.reason;
  // A long empty corridor: every place along it fits as well.
  const std::vector<testing::Wall> corridor = {{{-50, -1}, {50, -1}}, {{-50, 1}, {50, 1}}};
  std::vector<LaserScan> scans;
  std::vector<Pose2> poses;
  for (double x : {-20.0, -10.0, 0.0, 10.0, 20.0}) {
    poses.emplace_back(x, 0.0, 0.0);
    scans.push_back(testing::CastScan(corridor, poses.back(), 361, 0.05, 8.0));
  }
  const Relocalizer in_corridor(MakeSlamMap(scans, poses, "corridor"));
  r = in_corridor.Relocalize(testing::CastScan(corridor, Pose2(3.0, 0.2, 0.1), 361, 0.05, 8.0));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("ambiguous"), std::string::npos) << r.reason;
  // A scan of a round room (a 16-gon of radius 3 m): nothing of the map fits it.
  std::vector<testing::Wall> round;
  for (int k = 0; k < 16; ++k) {
    const double a = 2 * M_PI * k / 16, b = 2 * M_PI * (k + 1) / 16;
    round.push_back({{3 * std::cos(a), 3 * std::sin(a)}, {3 * std::cos(b), 3 * std::sin(b)}});
  }
  r = relocalizer.Relocalize(testing::CastScan(round, Pose2(0.5, 0.2, 0.0), 361, 0.05, 30.0));
  EXPECT_FALSE(r.ok) << r.BriefReport();
  EXPECT_THROW((void)relocalizer.Track(blind, Pose2(std::nan(""), 0, 0)), InputError);
}

// Two copies of the L room, the second 20 m along x with a cabinet in its
// lower arm that the first lacks. A scan of the first room fits the walls of
// both as well, but at the second its beams pass through the cabinet: the
// free-space check tells them apart where the mean field value cannot.
TEST(Relocalizer, FreeSpaceCheckSeparatesTwinRooms) {
  const Eigen::Vector2d shift(20.0, 0.0);
  std::vector<testing::Wall> twin;
  for (const testing::Wall& w : Room()) twin.push_back({w.a + shift, w.b + shift});
  for (const auto& w : testing::Box(23.0, 2.6, 24.5, 3.2)) twin.push_back(w);
  std::vector<testing::Wall> both = Room();
  both.insert(both.end(), twin.begin(), twin.end());
  std::vector<LaserScan> scans;
  std::vector<Pose2> poses;
  for (const Pose2& T : RoomKeyframePoses()) {
    for (const Eigen::Vector2d& offset : {Eigen::Vector2d(0, 0), shift}) {
      poses.emplace_back(T.x() + offset.x(), T.y() + offset.y(), T.theta());
      scans.push_back(testing::CastScan(both, poses.back(), 361, 0.05, 30.0));
    }
  }
  const SlamMap map = MakeSlamMap(scans, poses, "twin L rooms");
  const Pose2 truth(2.0, 1.2, 0.6);
  const LaserScan scan = testing::CastScan(both, truth, 361, 0.05, 30.0);

  // The mean field value alone: the twin scores as well, refused as ambiguous.
  Relocalizer::Options blind;
  blind.see_through_weight = 0.0;
  blind.unexpected_weight = 0.0;
  const RelocalizationResult without = Relocalizer(map, blind).Relocalize(scan);
  std::cout << without.BriefReport() << "\n";
  EXPECT_FALSE(without.ok);
  EXPECT_NE(without.reason.find("ambiguous"), std::string::npos) << without.reason;

  const RelocalizationResult r = Relocalizer(map).Relocalize(scan);
  std::cout << r.BriefReport() << "\n";
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_LT((r.T_world_scan.translation() - truth.translation()).norm(), 0.05);
  EXPECT_LT(AngleErrorDeg(r.T_world_scan, truth), 1.0);
  // The peaks: at the true room hardly a beam crosses an occupied cell, at
  // the twin the cabinet's beams do.
  double truth_see_through = 1.0, twin_see_through = 0.0;
  bool saw_twin = false;
  for (const RelocalizationPeak& p : r.peaks) {
    std::cout << "peak " << p.T_world_scan.x() << " " << p.T_world_scan.y() << " score " << p.score
              << " see_through " << p.see_through << " unexpected " << p.unexpected << " verified "
              << p.verified << "\n";
    const bool at_truth = (p.T_world_scan.translation() - truth.translation()).norm() < 0.1;
    const bool at_twin = (p.T_world_scan.translation() - truth.translation() - shift).norm() < 0.1;
    if (at_truth) {
      truth_see_through = p.see_through;
      EXPECT_LT(p.see_through, 0.05);
      EXPECT_LT(p.unexpected, 0.02);
      EXPECT_DOUBLE_EQ(p.verified, r.score);
    }
    if (at_twin) {
      saw_twin = true;
      twin_see_through = p.see_through;
      EXPECT_LT(p.verified, r.score * Relocalizer::Options().ambiguity_ratio);
      EXPECT_LE(p.verified, r.second_score);
    }
  }
  ASSERT_TRUE(saw_twin);
  EXPECT_GT(twin_see_through, truth_see_through + 0.1);

  // The converse: a scan of the twin sees the cabinet; at the first room its
  // points end where that room's rays passed.
  const Pose2 in_twin(truth.x() + shift.x(), truth.y(), truth.theta());
  const RelocalizationResult t =
      Relocalizer(map).Relocalize(testing::CastScan(both, in_twin, 361, 0.05, 30.0));
  std::cout << t.BriefReport() << "\n";
  ASSERT_TRUE(t.ok) << t.reason;
  EXPECT_LT((t.T_world_scan.translation() - in_twin.translation()).norm(), 0.05);
  bool saw_first = false;
  for (const RelocalizationPeak& p : t.peaks) {
    if ((p.T_world_scan.translation() - truth.translation()).norm() < 0.1) {
      saw_first = true;
      EXPECT_GT(p.unexpected, 0.05);
    }
  }
  EXPECT_TRUE(saw_first);
}

TEST(Relocalizer, AMapWithNoPointThrows) {
  SlamMap map = RoomMap();
  for (SlamMapKeyframe& k : map.keyframes) {
    std::fill(k.scan.ranges_m.begin(), k.scan.ranges_m.end(), k.scan.range_max_m);
  }
  try {
    const Relocalizer relocalizer(map);
    ADD_FAILURE() << "built on no point";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hold no point"), std::string::npos) << e.what();
  }
  map.keyframes.clear();
  EXPECT_THROW(Relocalizer{map}, InputError);
}

std::vector<evaluation::CarmenScan> ReadScans(const std::string& relative) {
  evaluation::CarmenReader::Options o;
  o.allow_time_regressions = true;
  return evaluation::CarmenReader(o).Read(bcm::testing::SharedData(relative)).scans;
}

// The Intel log mapped by LaserSlam; 10 random scans, each against the map
// without it and its 5 neighbours on each side, must land within 0.1 m and
// 2 degrees of their SLAM pose, but for the ones refused (on 100 samples,
// `bcm eval relocalization`, about 9 in 10 land: docs/slam.md), so at
// least 9 (this draw: 9, scan 290 refused below min_score; with the
// 5-keyframe loop submap of LaserSlam before, 9, one refused as ambiguous;
// 8 before the free-space check); none may be accepted off; 10 random scans
// of the ACES building must be refused, but for one (this draw: all 10; 8
// before the check).
TEST(Relocalizer, RelocalisesIntelScansAndRefusesAnotherBuilding) {
  const std::vector<evaluation::CarmenScan> log =
      ReadScans("slam/intel/intel_910_flaser_abs_time.log");
  std::vector<SlamScan> input;
  std::vector<LaserScan> scans;
  for (const auto& s : log) {
    input.push_back({s.scan, s.T_odom_base});
    scans.push_back(s.scan);
  }
  // Without the online solves' wall-time budget, so that the map (and the
  // counts below) do not depend on the machine's load.
  LaserSlam::Options slam_options;
  slam_options.online_solve_budget_s = 1e6;
  const LaserSlamResult slam = LaserSlam(slam_options).Run(input);
  ASSERT_EQ(slam.T_world_scan.size(), scans.size());

  const SlamMap map = MakeSlamMap(scans, slam.T_world_scan, "intel");
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> pick(0, scans.size() - 1);
  int localised = 0, wrong = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const std::size_t i = pick(rng);
    const Relocalizer relocalizer(SlamMapWithout(map, i < 5 ? 0 : i - 5, i + 5));
    const RelocalizationResult r = relocalizer.Relocalize(scans[i]);
    const Pose2& truth = slam.T_world_scan[i];
    const double error_m = (r.T_world_scan.translation() - truth.translation()).norm();
    const bool close = r.ok && error_m < 0.1 && AngleErrorDeg(r.T_world_scan, truth) < 2.0;
    std::cout << "intel scan " << i << ": " << r.BriefReport() << (close ? "" : "  <- off") << "\n";
    localised += close ? 1 : 0;
    wrong += r.ok && !close ? 1 : 0;
  }
  EXPECT_GE(localised, 9);
  EXPECT_EQ(wrong, 0);

  const Relocalizer intel(map);
  const std::vector<evaluation::CarmenScan> aces = ReadScans("slam/radish/aces-corrected.log.gz");
  std::uniform_int_distribution<std::size_t> pick_aces(0, aces.size() - 1);
  int refused = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const std::size_t i = pick_aces(rng);
    const RelocalizationResult r = intel.Relocalize(aces[i].scan);
    std::cout << "aces scan " << i << ": " << r.BriefReport() << "\n";
    refused += r.ok ? 0 : 1;
  }
  EXPECT_GE(refused, 9);
}

}  // namespace
}  // namespace bcm::estimation

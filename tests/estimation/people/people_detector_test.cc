#include "bcm/estimation/people/people_detector.h"

#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/estimation/people/person_detection.h"
#include "bcm/estimation/slam/likelihood_field.h"
#include "bcm/estimation/slam/occupancy_grid.h"

namespace bcm::estimation {
namespace {

using perception::Coco18;

// ---------------------------------------------------------------------------
// A tiny ray caster: circles (legs, bodies, poles) and segments (walls) in
// the laser frame, a 361-beam 180 degree scan as LaserSetup's default.

struct Circle {
  Eigen::Vector2d c;
  double r;
};
struct Segment {
  Eigen::Vector2d a, b;
};
struct Scene {
  std::vector<Circle> circles;
  std::vector<Segment> segments;
};

// Distance along the unit ray d from the origin to the circle, or inf.
double HitCircle(const Eigen::Vector2d& d, const Circle& k) {
  const double b = d.dot(k.c);
  const double disc = b * b - (k.c.squaredNorm() - k.r * k.r);
  if (disc < 0.0) return std::numeric_limits<double>::infinity();
  const double t = b - std::sqrt(disc);
  return t > 0.0 ? t : std::numeric_limits<double>::infinity();
}

double HitSegment(const Eigen::Vector2d& d, const Segment& s) {
  // origin + t d = a + u (b - a)
  const Eigen::Vector2d e = s.b - s.a;
  const double den = d.x() * (-e.y()) - d.y() * (-e.x());
  if (std::abs(den) < 1e-12) return std::numeric_limits<double>::infinity();
  const double t = (s.a.x() * (-e.y()) - s.a.y() * (-e.x())) / den;
  const double u = (d.x() * s.a.y() - d.y() * s.a.x()) / den;
  return (t > 0.0 && u >= 0.0 && u <= 1.0) ? t : std::numeric_limits<double>::infinity();
}

LaserScan Cast(const Scene& scene, double t = 1.0, double noise_m = 0.005) {
  LaserScan scan;
  scan.t = t;
  scan.angle_min_rad = -M_PI / 2;
  scan.angle_increment_rad = M_PI / 360;
  scan.range_min_m = 0.02;
  scan.range_max_m = 8.0;
  scan.ranges_m.assign(361, scan.range_max_m);
  for (int i = 0; i < 361; ++i) {
    const double a = scan.BeamAngle(i);
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double best = std::numeric_limits<double>::infinity();
    for (const Circle& c : scene.circles) best = std::min(best, HitCircle(d, c));
    for (const Segment& s : scene.segments) best = std::min(best, HitSegment(d, s));
    if (best < scan.range_max_m) {
      // Deterministic +-5 mm "noise", so that flat walls are not exactly flat.
      scan.ranges_m[i] = best + noise_m * std::sin(12.9898 * i);
    }
  }
  return scan;
}

// The analytic distance to a set of segments (a static map for the tests).
double DistanceToSegments(const std::vector<Segment>& segments, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& s : segments) {
    const Eigen::Vector2d e = s.b - s.a;
    const double u = std::clamp((p - s.a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (s.a + u * e - p).norm());
  }
  return best;
}

const Segment kBackWall{{4.0, -4.0}, {4.0, 4.0}};

int CountSource(const PeopleDetector::Result& r, DetectionSource source) {
  int n = 0;
  for (const PersonDetection& d : r.people) n += d.source == source;
  return n;
}

void ExpectAllValid(const PeopleDetector::Result& r) {
  for (const PersonDetection& d : r.people) EXPECT_EQ(ValidateDetection(d), "");
}

// ---------------------------------------------------------------------------
// Options.

TEST(PeopleDetector, DefaultOptionsAreValid) {
  std::string why;
  EXPECT_TRUE(PeopleDetector::Options().IsValid(&why)) << why;
  EXPECT_NO_THROW(PeopleDetector());
  EXPECT_TRUE(CameraDetectionOptions().IsValid(&why)) << why;
}

TEST(PeopleDetector, EachBadOptionIsRejectedByName) {
  using O = PeopleDetector::Options;
  const std::vector<std::pair<std::string, std::function<void(O&)>>> bad = {
      {"max_range_m", [](O& o) { o.max_range_m = 0.0; }},
      {"max_range_m", [](O& o) { o.max_range_m = std::nan(""); }},
      {"cluster_jump_m", [](O& o) { o.cluster_jump_m = -0.1; }},
      {"min_points", [](O& o) { o.min_points = 1; }},
      {"leg_min_width_m", [](O& o) { o.leg_min_width_m = -0.01; }},
      {"leg_min_width_m", [](O& o) { o.leg_min_width_m = 0.4; }},
      {"leg_pair_max_separation_m", [](O& o) { o.leg_pair_max_separation_m = 0.0; }},
      {"torso_min_width_m", [](O& o) { o.torso_min_width_m = 0.2; }},  // below leg_max_width_m
      {"torso_min_width_m", [](O& o) { o.torso_max_width_m = 0.3; }},
      {"leg_min_bulge_ratio", [](O& o) { o.leg_min_bulge_ratio = 1.0; }},
      {"torso_min_bulge_ratio", [](O& o) { o.torso_min_bulge_ratio = -0.1; }},
      {"merged_legs_max_width_m", [](O& o) { o.merged_legs_max_width_m = 0.2; }},
      {"merged_legs_min_linearity_m", [](O& o) { o.merged_legs_min_linearity_m = -0.01; }},
      {"static_distance_m", [](O& o) { o.static_distance_m = 0.0; }},
      {"covariance_floor_m", [](O& o) { o.covariance_floor_m = 0.0; }},
      {"single_leg_sd_m", [](O& o) { o.single_leg_sd_m = -1.0; }},
      {"leg_pair_confidence", [](O& o) { o.leg_pair_confidence = 0.0; }},
      {"single_leg_confidence", [](O& o) { o.single_leg_confidence = 1.5; }},
      {"torso_confidence", [](O& o) { o.torso_confidence = std::nan(""); }},
  };
  for (const auto& [field, mutate] : bad) {
    O o;
    mutate(o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
    EXPECT_THROW(PeopleDetector{o}, std::invalid_argument) << field;
  }
}

TEST(PeopleDetector, EachBadCameraOptionIsRejectedByName) {
  using O = CameraDetectionOptions;
  const std::vector<std::pair<std::string, std::function<void(O&)>>> bad = {
      {"min_keypoints", [](O& o) { o.min_keypoints = 0; }},
      {"min_keypoints", [](O& o) { o.min_keypoints = 19; }},
      {"laser_bearing_gate_rad", [](O& o) { o.laser_bearing_gate_rad = 0.0; }},
      {"neck_to_ankle_m", [](O& o) { o.neck_to_ankle_m = -1.0; }},
      {"neck_to_hip_m", [](O& o) { o.neck_to_hip_m = 0.0; }},
      {"min_pixel_height_px", [](O& o) { o.min_pixel_height_px = 0.0; }},
      {"bearing_sd_rad", [](O& o) { o.bearing_sd_rad = std::nan(""); }},
      {"laser_range_sd_m", [](O& o) { o.laser_range_sd_m = 0.0; }},
      {"size_range_relative_sd", [](O& o) { o.size_range_relative_sd = -0.2; }},
      {"confidence", [](O& o) { o.confidence = 0.0; }},
      {"laser.cluster_jump_m", [](O& o) { o.laser.cluster_jump_m = 0.0; }},
  };
  for (const auto& [field, mutate] : bad) {
    O o;
    mutate(o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
  }
}

// ---------------------------------------------------------------------------
// Laser, on ray-cast scenes.

TEST(PeopleDetector, TwoLegsInFrontOfAWallAreOneLegPair) {
  const Eigen::Vector2d left(2.0, 0.15), right(2.1, -0.12);
  const Scene scene{{{left, 0.06}, {right, 0.06}}, {kBackWall}};
  const PeopleDetector::Result r = PeopleDetector().Detect(Cast(scene), Pose2());
  ExpectAllValid(r);
  ASSERT_EQ(r.legs_base.size(), 2u) << r.BriefReport();
  // Beam order is clockwise to counter-clockwise: right leg first.
  EXPECT_LT((r.legs_base[0] - right).norm(), 0.03) << r.legs_base[0].transpose();
  EXPECT_LT((r.legs_base[1] - left).norm(), 0.03) << r.legs_base[1].transpose();
  ASSERT_EQ(r.people.size(), 1u) << r.BriefReport();
  const PersonDetection& p = r.people[0];
  EXPECT_EQ(p.source, DetectionSource::kLegPair);
  EXPECT_LT((p.p_base - 0.5 * (left + right)).norm(), 0.03) << p.p_base.transpose();
  EXPECT_DOUBLE_EQ(p.t, 1.0);
  EXPECT_DOUBLE_EQ(p.confidence, PeopleDetector::Options().leg_pair_confidence);
  // The wall is one cluster, rejected; no static map: no static beams.
  EXPECT_GE(r.rejected_clusters, 1u);
  EXPECT_TRUE(r.is_static.empty());
  EXPECT_EQ(r.static_beams, 0u);
  const LaserScan scan = Cast(scene);
  std::size_t returns = 0;
  for (int i = 0; i < static_cast<int>(scan.ranges_m.size()); ++i) returns += scan.IsReturn(i);
  EXPECT_EQ(r.dynamic_beams, returns);
}

TEST(PeopleDetector, LegsTooFarApartAreTwoSingleLegsWithLowerConfidence) {
  const Scene scene{{{{2.0, 0.6}, 0.06}, {{2.0, -0.6}, 0.06}}, {kBackWall}};
  const PeopleDetector::Result r = PeopleDetector().Detect(Cast(scene), Pose2());
  ExpectAllValid(r);
  ASSERT_EQ(r.people.size(), 2u) << r.BriefReport();
  EXPECT_EQ(CountSource(r, DetectionSource::kSingleLeg), 2);

  const Scene pair_scene{{{{2.0, 0.15}, 0.06}, {{2.0, -0.15}, 0.06}}, {kBackWall}};
  const PeopleDetector::Result pair = PeopleDetector().Detect(Cast(pair_scene), Pose2());
  ASSERT_EQ(pair.people.size(), 1u);
  // A single leg is less certain than a pair: lower confidence, larger
  // covariance (the hidden leg is somewhere within a step).
  EXPECT_LT(r.people[0].confidence, pair.people[0].confidence);
  EXPECT_GT(r.people[0].covariance_base.trace(), pair.people[0].covariance_base.trace());
  for (const PersonDetection& d : r.people) {
    EXPECT_LT(std::min((d.p_base - Eigen::Vector2d(2.0, 0.6)).norm(),
                       (d.p_base - Eigen::Vector2d(2.0, -0.6)).norm()),
              0.03);
  }
}

TEST(PeopleDetector, AWideRoundBodyIsATorso) {
  // A seated person: one blob of radius 0.2 m (the simulator's seated_radius_m).
  const Eigen::Vector2d body(1.5, 0.5);
  const Scene scene{{{body, 0.2}}, {kBackWall}};
  const PeopleDetector::Result r = PeopleDetector().Detect(Cast(scene), Pose2());
  ExpectAllValid(r);
  ASSERT_EQ(r.people.size(), 1u) << r.BriefReport();
  EXPECT_EQ(r.people[0].source, DetectionSource::kTorso);
  EXPECT_LT((r.people[0].p_base - body).norm(), 0.05) << r.people[0].p_base.transpose();
  EXPECT_TRUE(r.legs_base.empty());
}

TEST(PeopleDetector, WallsAndCornersGiveNoPeople) {
  // A room with a doorway, a pillar corner and short flat wall pieces of
  // leg and torso width, seen head-on and obliquely.
  const Scene scene{{},
                    {{{3.0, -4.0}, {3.0, -0.5}},
                     {{3.0, 0.5}, {3.0, 4.0}},
                     {{1.0, 2.0}, {1.15, 2.0}},    // 0.15 m plank, head-on-ish
                     {{1.5, -1.0}, {1.5, -1.45}},  // 0.45 m board, oblique
                     {{2.0, 0.0}, {2.2, 0.2}},     // a box corner pointing away
                     {{2.2, 0.2}, {2.4, 0.0}},
                     {{6.0, -2.0}, {6.0, 2.0}}}};
  const PeopleDetector::Result r = PeopleDetector().Detect(Cast(scene), Pose2());
  EXPECT_TRUE(r.people.empty()) << r.BriefReport();
  EXPECT_TRUE(r.legs_base.empty()) << r.BriefReport();
  EXPECT_GE(r.clusters, 4u);
}

TEST(PeopleDetector, ClusterFeaturesTellRoundFromFlat) {
  // A leg and a plank of the same width side by side, noiseless.
  const Scene scene{{{{2.0, 0.5}, 0.06}}, {{{2.0, -0.56}, {2.0, -0.44}}}};
  const PeopleDetector::Result r = PeopleDetector().Detect(Cast(scene, 1.0, 0.0), Pose2());
  ASSERT_EQ(r.cluster_list.size(), 2u) << r.BriefReport();
  const PeopleDetector::Cluster& plank = r.cluster_list[0];  // beam order: right first
  const PeopleDetector::Cluster& leg = r.cluster_list[1];
  EXPECT_NEAR(plank.width_m, 0.12, 0.02);
  EXPECT_NEAR(leg.width_m, 0.12, 0.02);
  EXPECT_LT(std::abs(plank.bulge_ratio), 1e-6);
  EXPECT_LT(plank.linearity_m, 1e-6);
  EXPECT_GT(leg.bulge_ratio, 0.1);  // pi/8 for a dense half circle, 0.18 at 0.5 deg
  EXPECT_GT(leg.linearity_m, 0.01);
  EXPECT_EQ(plank.kind, PeopleDetector::ClusterKind::kRejected);
  EXPECT_EQ(leg.kind, PeopleDetector::ClusterKind::kLeg);
  EXPECT_EQ(r.rejected_clusters, 1u);
  ASSERT_EQ(r.legs_base.size(), 1u);
  EXPECT_LT((r.legs_base[0] - Eigen::Vector2d(2.0, 0.5)).norm(), 0.02);
}

TEST(PeopleDetector, TwoLegsSeenAsOneClusterAreSplitIntoAPair) {
  // Trouser legs (radius 0.08 m), the left one partly behind the right:
  // one cluster about 0.3 m wide, not straight.
  const Eigen::Vector2d right(2.0, 0.0), left(2.15, 0.14);
  const Scene scene{{{right, 0.08}, {left, 0.08}}, {kBackWall}};
  const PeopleDetector::Result r = PeopleDetector().Detect(Cast(scene), Pose2());
  int merged = 0;
  for (const auto& c : r.cluster_list) merged += c.kind == PeopleDetector::ClusterKind::kMergedLegs;
  ASSERT_EQ(merged, 1) << r.BriefReport();
  ASSERT_EQ(r.legs_base.size(), 2u);
  EXPECT_LT((r.legs_base[0] - right).norm(), 0.05) << r.legs_base[0].transpose();
  EXPECT_LT((r.legs_base[1] - left).norm(), 0.06) << r.legs_base[1].transpose();
  ASSERT_EQ(r.people.size(), 1u);
  EXPECT_EQ(r.people[0].source, DetectionSource::kLegPair);
  EXPECT_LT((r.people[0].p_base - 0.5 * (left + right)).norm(), 0.05);
}

TEST(PeopleDetector, PositionsAreInTheBaseFrame) {
  const Eigen::Vector2d left(2.0, 0.15), right(2.0, -0.15);
  const Scene scene{{{left, 0.06}, {right, 0.06}}, {kBackWall}};
  const Pose2 T_base_laser(0.3, -0.1, 0.2);
  const PeopleDetector::Result r = PeopleDetector().Detect(Cast(scene), T_base_laser);
  ASSERT_EQ(r.people.size(), 1u);
  EXPECT_LT((r.people[0].p_base - T_base_laser * Eigen::Vector2d(2.0, 0.0)).norm(), 0.03);
  // The covariance turns with the laser: its principal axis (along the step,
  // the laser's y) is the base frame's rotated y.
  const Eigen::Vector2d step_base = T_base_laser.rotation() * Eigen::Vector2d::UnitY();
  const Eigen::Vector2d across_base = T_base_laser.rotation() * Eigen::Vector2d::UnitX();
  const Eigen::Matrix2d& C = r.people[0].covariance_base;
  EXPECT_GT(step_base.dot(C * step_base), across_base.dot(C * across_base));
}

TEST(PeopleDetector, StaticMapRemovesMappedObstaclesAndKeepsAPersonBesideAWall) {
  // A corridor wall at y = 1 with a pole (leg-sized, mapped) in front of
  // it, and a person whose nearer leg stands 0.2 m from the wall (centre),
  // not in the map.
  const std::vector<Segment> walls = {{{0.0, 1.0}, {6.0, 1.0}}, kBackWall};
  const Circle pole{{1.5, 0.6}, 0.05};
  const Eigen::Vector2d left(2.5, 0.80), right(2.6, 0.56);
  Scene scene{{pole, {left, 0.06}, {right, 0.06}}, walls};
  const LaserScan scan = Cast(scene);

  const PeopleDetector detector;
  const PeopleDetector::Result without_map = detector.Detect(scan, Pose2());
  // Without the map the pole looks like a leg.
  EXPECT_GE(without_map.legs_base.size(), 3u) << without_map.BriefReport();

  // The map: walls and pole, in a map frame where the robot stands at
  // T_map_base (the laser at the base origin).
  const Pose2 T_map_base(10.0, -5.0, 0.7);
  const StaticMap map([&](const Eigen::Vector2d& p_map) {
    const Eigen::Vector2d p = T_map_base.inverse() * p_map;
    return std::min(DistanceToSegments(walls, p), std::abs((p - pole.c).norm() - pole.r));
  });
  const PeopleDetector::Result r = detector.Detect(scan, Pose2(), &map, T_map_base);
  ExpectAllValid(r);
  ASSERT_EQ(r.is_static.size(), scan.ranges_m.size());
  ASSERT_EQ(r.people.size(), 1u) << r.BriefReport();
  EXPECT_EQ(r.people[0].source, DetectionSource::kLegPair);
  EXPECT_LT((r.people[0].p_base - 0.5 * (left + right)).norm(), 0.03);
  ASSERT_EQ(r.legs_base.size(), 2u);
  // Every return is either static or dynamic; the wall and pole beams are
  // static, the leg beams dynamic.
  std::size_t returns = 0, flagged = 0;
  for (int i = 0; i < static_cast<int>(scan.ranges_m.size()); ++i) {
    if (!scan.IsReturn(i)) continue;
    ++returns;
    flagged += r.is_static[i];
    const double a = scan.BeamAngle(i);
    const Eigen::Vector2d p(scan.ranges_m[i] * std::cos(a), scan.ranges_m[i] * std::sin(a));
    const bool on_leg = (p - left).norm() < 0.1 || (p - right).norm() < 0.1;
    EXPECT_EQ(r.is_static[i], on_leg ? 0 : 1) << "beam " << i << " at " << p.transpose();
  }
  EXPECT_EQ(r.static_beams, flagged);
  EXPECT_EQ(r.static_beams + r.dynamic_beams, returns);

  // The same robot pose given wrongly (0.5 m off): the map no longer
  // explains the walls, which are then clustered but still not people, so
  // the result is the no-map one for people on the wall side.
  const PeopleDetector::Result off = detector.Detect(scan, Pose2(), &map, Pose2(10.0, -4.5, 0.7));
  EXPECT_LT(off.static_beams, r.static_beams);
}

TEST(PeopleDetector, StaticMapFromTheSlamMapsLikelihoodField) {
  // The map as the SLAM stage gives it: an occupancy grid of the empty
  // corridor (5 cm cells) and its distance field.
  const std::vector<Segment> walls = {
      {{0.0, 1.0}, {6.0, 1.0}}, {{0.0, -1.0}, {6.0, -1.0}}, kBackWall};
  OccupancyGrid grid;
  (void)grid.Build({Cast(Scene{{}, walls})}, {Pose2()});
  const LikelihoodField field(grid);
  const StaticMap map(field);
  const Eigen::Vector2d left(2.5, 0.2), right(2.55, -0.1);
  const LaserScan scan = Cast(Scene{{{left, 0.06}, {right, 0.06}}, walls});
  const PeopleDetector::Result r = PeopleDetector().Detect(scan, Pose2(), &map, Pose2());
  ASSERT_EQ(r.people.size(), 1u) << r.BriefReport();
  EXPECT_LT((r.people[0].p_base - 0.5 * (left + right)).norm(), 0.03);
  // All returns but the legs' are static.
  std::size_t returns = 0;
  for (int i = 0; i < static_cast<int>(scan.ranges_m.size()); ++i) returns += scan.IsReturn(i);
  EXPECT_GT(r.static_beams, returns - 20);
  EXPECT_EQ(r.clusters, 2u);
}

TEST(PeopleDetector, ReturnsBeyondMaxRangeAreIgnored) {
  const Scene scene{{{{6.0, 0.15}, 0.06}, {{6.0, -0.15}, 0.06}}, {}};
  PeopleDetector::Options o;
  const PeopleDetector::Result in_range = PeopleDetector(o).Detect(Cast(scene), Pose2());
  EXPECT_EQ(in_range.people.size(), 1u) << in_range.BriefReport();
  o.max_range_m = 5.0;
  const PeopleDetector::Result r = PeopleDetector(o).Detect(Cast(scene), Pose2());
  EXPECT_TRUE(r.people.empty());
  EXPECT_EQ(r.dynamic_beams, 0u);
}

TEST(PeopleDetector, BadInputThrowsInputError) {
  const Scene scene{{{{2.0, 0.15}, 0.06}}, {kBackWall}};
  const PeopleDetector detector;
  LaserScan nan_scan = Cast(scene);
  nan_scan.ranges_m[100] = std::nan("");  // ValidateScan refuses NaN ranges
  EXPECT_THROW((void)detector.Detect(nan_scan, Pose2()), InputError);
  LaserScan bad_geometry = Cast(scene);
  bad_geometry.angle_increment_rad = 0.0;
  EXPECT_THROW((void)detector.Detect(bad_geometry, Pose2()), InputError);
  LaserScan empty = Cast(scene);
  empty.ranges_m.clear();
  EXPECT_THROW((void)detector.Detect(empty, Pose2()), InputError);
  const LaserScan good = Cast(scene);
  EXPECT_THROW((void)detector.Detect(good, Pose2(std::nan(""), 0.0, 0.0)), InputError);
  const StaticMap map([](const Eigen::Vector2d&) { return 1.0; });
  EXPECT_THROW((void)detector.Detect(good, Pose2(), &map, Pose2(0.0, std::nan(""), 0.0)),
               InputError);
  const StaticMap nan_map([](const Eigen::Vector2d&) { return std::nan(""); });
  try {
    (void)detector.Detect(good, Pose2(), &nan_map, Pose2());
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("NaN"), std::string::npos) << e.what();
  }
  EXPECT_THROW(StaticMap(StaticMap::DistanceFunction()), InputError);
  // The detector is unchanged and still works.
  EXPECT_EQ(detector.Detect(good, Pose2()).legs_base.size(), 1u);
}

// ---------------------------------------------------------------------------
// Camera: skeletons made by projecting known 3D joints through the pinhole.

struct Body {
  double ankle_z = 0.066, hip_z = 0.90, neck_z = 0.066 + 1.324, shoulder_half = 0.2;
};

// Projects a base-frame point at height z through `camera` (x right, y down,
// z forward; horizontal optical axis at camera.height_m).
Eigen::Vector2d Project(const CameraSetup& camera, const Eigen::Vector2d& p_base, double z) {
  const Eigen::Vector2d p = camera.T_base_camera.inverse() * p_base;  // x forward, y left
  const Eigen::Vector3d c(-p.y(), -(z - camera.height_m), p.x());
  return {camera.fx_px * c.x() / c.z() + camera.cx_px, camera.fy_px * c.y() / c.z() + camera.cy_px};
}

// A standing person at p_base facing the camera: neck, shoulders, hips,
// ankles, nose.
perception::Skeleton2D MakeSkeleton(const CameraSetup& camera,
                                    const Eigen::Vector2d& p_base,
                                    bool with_ankles = true,
                                    const Body& b = Body()) {
  const Eigen::Vector2d to = (p_base - camera.T_base_camera.translation()).normalized();
  const Eigen::Vector2d side(-to.y(), to.x());  // the person's right as seen... either side
  perception::Skeleton2D s;
  s.Set(Coco18::kNeck, Project(camera, p_base, b.neck_z), 0.9);
  s.Set(Coco18::kNose, Project(camera, p_base, b.neck_z + 0.2), 0.9);
  s.Set(Coco18::kRShoulder, Project(camera, p_base + b.shoulder_half * side, b.neck_z), 0.8);
  s.Set(Coco18::kLShoulder, Project(camera, p_base - b.shoulder_half * side, b.neck_z), 0.8);
  s.Set(Coco18::kRHip, Project(camera, p_base + 0.1 * side, b.hip_z), 0.7);
  s.Set(Coco18::kLHip, Project(camera, p_base - 0.1 * side, b.hip_z), 0.7);
  if (with_ankles) {
    s.Set(Coco18::kRAnkle, Project(camera, p_base + 0.1 * side, b.ankle_z), 0.6);
    s.Set(Coco18::kLAnkle, Project(camera, p_base - 0.1 * side, b.ankle_z), 0.6);
  }
  return s;
}

CameraSetup TestCamera() {
  CameraSetup c;
  c.T_base_camera = Pose2(0.1, 0.05, 0.3);
  c.height_m = 0.8;
  return c;
}

double BearingFrom(const CameraSetup& c, const Eigen::Vector2d& p) {
  const Eigen::Vector2d v = p - c.T_base_camera.translation();
  return std::atan2(v.y(), v.x());
}

TEST(DetectFromSkeleton, BearingAndRangeFromSizeWithoutAScan) {
  const CameraSetup camera = TestCamera();
  const Eigen::Vector2d person(3.0, 1.2);
  std::string why;
  const std::optional<PersonDetection> d = DetectFromSkeleton(
      MakeSkeleton(camera, person), camera, 4.5, nullptr, Pose2(), CameraDetectionOptions(), &why);
  ASSERT_TRUE(d.has_value()) << why;
  EXPECT_EQ(ValidateDetection(*d), "");
  EXPECT_EQ(d->source, DetectionSource::kCamera);
  EXPECT_DOUBLE_EQ(d->t, 4.5);
  EXPECT_NEAR(BearingFrom(camera, d->p_base), BearingFrom(camera, person), 1e-3);
  const double range = (person - camera.T_base_camera.translation()).norm();
  EXPECT_NEAR((d->p_base - camera.T_base_camera.translation()).norm(), range, 0.01 * range);
  // Range is less certain than bearing: the covariance is long along the ray.
  const Eigen::Vector2d ray = (person - camera.T_base_camera.translation()).normalized();
  const Eigen::Vector2d across(-ray.y(), ray.x());
  EXPECT_GT(ray.dot(d->covariance_base * ray), 4.0 * across.dot(d->covariance_base * across));
  EXPECT_GT(d->confidence, 0.0);
  EXPECT_LE(d->confidence, CameraDetectionOptions().confidence);
}

TEST(DetectFromSkeleton, NeckToHipWhenTheAnklesAreMissing) {
  const CameraSetup camera = TestCamera();
  const Eigen::Vector2d person(2.0, -0.3);
  Body b;
  b.hip_z = b.neck_z - CameraDetectionOptions().neck_to_hip_m;
  const std::optional<PersonDetection> d =
      DetectFromSkeleton(MakeSkeleton(camera, person, /*with_ankles=*/false, b),
                         camera,
                         0.0,
                         nullptr,
                         Pose2(),
                         CameraDetectionOptions());
  ASSERT_TRUE(d.has_value());
  EXPECT_LT((d->p_base - person).norm(), 0.02) << d->p_base.transpose();
}

TEST(DetectFromSkeleton, RangeFromTheLaserWhenLegsLieOnTheBearing) {
  const CameraSetup camera = TestCamera();
  const Pose2 T_base_laser(0.2, 0.0, 0.0);
  const Eigen::Vector2d person(3.0, 1.2);
  // Legs around the person in the laser frame, and a skeleton that is 20%
  // too small (a child, or a wrong height assumption): the laser range wins.
  const Eigen::Vector2d p_laser = T_base_laser.inverse() * person;
  const Scene scene{
      {{p_laser + Eigen::Vector2d(0.0, 0.12), 0.06}, {p_laser - Eigen::Vector2d(0.0, 0.12), 0.06}},
      {kBackWall}};
  const LaserScan scan = Cast(scene);
  Body small;
  small.neck_z = small.ankle_z + 0.8 * 1.324;
  const perception::Skeleton2D s = MakeSkeleton(camera, person, true, small);
  const CameraDetectionOptions options;
  const std::optional<PersonDetection> with_laser =
      DetectFromSkeleton(s, camera, 0.0, &scan, T_base_laser, options);
  const std::optional<PersonDetection> size_only =
      DetectFromSkeleton(s, camera, 0.0, nullptr, T_base_laser, options);
  ASSERT_TRUE(with_laser && size_only);
  EXPECT_LT((with_laser->p_base - person).norm(), 0.05) << with_laser->p_base.transpose();
  EXPECT_GT((size_only->p_base - person).norm(), 0.5);  // 1/0.8 of the range
  EXPECT_LT(with_laser->covariance_base.trace(), size_only->covariance_base.trace());

  // Legs at another bearing (outside the gate): back to the size range.
  const Scene elsewhere{{{{2.0, -1.5}, 0.06}, {{2.0, -1.2}, 0.06}}, {kBackWall}};
  const LaserScan other = Cast(elsewhere);
  const std::optional<PersonDetection> fallback =
      DetectFromSkeleton(s, camera, 0.0, &other, T_base_laser, options);
  ASSERT_TRUE(fallback);
  EXPECT_LT((fallback->p_base - size_only->p_base).norm(), 1e-9);
}

TEST(DetectFromSkeleton, TooFewKeypointsGiveNoDetectionWithAReason) {
  const CameraSetup camera = TestCamera();
  perception::Skeleton2D s;
  s.Set(Coco18::kNeck, {320.0, 200.0}, 0.9);
  s.Set(Coco18::kNose, {320.0, 180.0}, 0.9);
  std::string why;
  EXPECT_FALSE(DetectFromSkeleton(s, camera, 0.0, nullptr, Pose2(), {}, &why).has_value());
  EXPECT_NE(why.find("min_keypoints"), std::string::npos) << why;
  // Enough keypoints but nothing to measure the size with, and no scan.
  s.Set(Coco18::kREye, {315.0, 178.0}, 0.9);
  why.clear();
  EXPECT_FALSE(DetectFromSkeleton(s, camera, 0.0, nullptr, Pose2(), {}, &why).has_value());
  EXPECT_NE(why.find("no laser range"), std::string::npos) << why;
}

TEST(DetectFromSkeleton, BadInputThrows) {
  const CameraSetup camera = TestCamera();
  const perception::Skeleton2D good = MakeSkeleton(camera, {3.0, 0.0});
  perception::Skeleton2D nan_skeleton = good;
  nan_skeleton.Set(Coco18::kNeck, {std::nan(""), 10.0}, 0.9);
  EXPECT_THROW(DetectFromSkeleton(nan_skeleton, camera, 0.0, nullptr, Pose2(), {}), InputError);
  CameraSetup bad_camera = camera;
  bad_camera.fx_px = 0.0;
  EXPECT_THROW(DetectFromSkeleton(good, bad_camera, 0.0, nullptr, Pose2(), {}), InputError);
  EXPECT_THROW(DetectFromSkeleton(good, camera, std::nan(""), nullptr, Pose2(), {}), InputError);
  LaserScan bad_scan = Cast(Scene{});
  bad_scan.ranges_m[3] = -1.0;
  EXPECT_THROW(DetectFromSkeleton(good, camera, 0.0, &bad_scan, Pose2(), {}), InputError);
  CameraDetectionOptions bad_options;
  bad_options.min_keypoints = 0;
  EXPECT_THROW(DetectFromSkeleton(good, camera, 0.0, nullptr, Pose2(), bad_options),
               std::invalid_argument);
}

}  // namespace
}  // namespace bcm::estimation

#include "bcm/estimation/slam/online_mapper.h"

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/estimation/slam/scan_matcher.h"

#include "testing/synthetic_scan.h"

namespace bcm::estimation {
namespace {

using testing::Disc;
using testing::Wall;

// A 10 m x 8 m room with a pillar, and optional people (discs).
std::vector<Wall> Room() {
  const auto P = [](double x, double y) { return Eigen::Vector2d(x, y); };
  return {{P(0, 0), P(10, 0)},
          {P(10, 0), P(10, 8)},
          {P(10, 8), P(0, 8)},
          {P(0, 8), P(0, 0)},
          {P(4, 3), P(4.6, 3)},
          {P(4.6, 3), P(4.6, 3.4)},
          {P(4.6, 3.4), P(4, 3.4)},
          {P(4, 3.4), P(4, 3)},
          {P(7, 6), P(8.5, 6.5)}};
}

LaserScan Cast(const Pose2& T_map_laser, const std::vector<Disc>& people = {}) {
  return testing::CastScan(Room(), T_map_laser, 361, 0.02, 8.0, 0.0, people);
}

const Pose2 kBaseLaser(0.2, 0.0, 0.0);

// Static after min_hits scans at any times (the test scans are all at t = 0).
OnlineMapper::Options NoSpan() {
  OnlineMapper::Options o;
  o.min_static_span_s = 0.0;
  return o;
}

// The map of 12 scans along a path from 2, 2 towards 3, 2.5.
OnlineMapper Mapped() {
  OnlineMapper mapper(NoSpan());
  for (int k = 0; k < 12; ++k) {
    const Pose2 T(2.0 + 0.08 * k, 2.0 + 0.04 * k, 0.3 + 0.01 * k);
    mapper.Insert(Cast(T * kBaseLaser), kBaseLaser, T);
  }
  return mapper;
}

TEST(OnlineMapperTest, LocalizesFromAPerturbedPrediction) {
  const OnlineMapper mapper = Mapped();
  ASSERT_GT(mapper.summary().static_voxels, 100u);
  const Pose2 truth(2.6, 2.25, 0.42);
  const Pose2 predicted(2.75, 2.15, 0.35);
  const auto loc = mapper.Localize(Cast(truth * kBaseLaser), kBaseLaser, predicted);
  ASSERT_TRUE(loc.matched) << loc.message;
  EXPECT_NEAR(loc.T_map_base.x(), truth.x(), 0.02);
  EXPECT_NEAR(loc.T_map_base.y(), truth.y(), 0.02);
  EXPECT_NEAR(loc.T_map_base.theta(), truth.theta(), 0.01);
  EXPECT_GT(loc.covariance(0, 0), 0.0);
  EXPECT_LT(loc.covariance(0, 0), 0.01);
  // New viewpoints see a few returns the 12 mapping scans did not.
  EXPECT_LE(loc.dynamic_beams, 5u);
}

TEST(OnlineMapperTest, PeopleBeamsAreDynamicAndExcludedBeamsStayOut) {
  OnlineMapper mapper = Mapped();
  const Pose2 T(2.4, 2.2, 0.4);
  const std::vector<Disc> person{{Eigen::Vector2d(5.0, 4.5), 0.15}};
  const LaserScan scan = Cast(T * kBaseLaser, person);
  const auto loc = mapper.Localize(scan, kBaseLaser, T);
  ASSERT_TRUE(loc.matched) << loc.message;
  std::size_t on_person = 0;
  for (int i = 0; i < static_cast<int>(scan.ranges_m.size()); ++i) {
    const double a = scan.BeamAngle(i);
    const Eigen::Vector2d p = (T * kBaseLaser) * Eigen::Vector2d(scan.ranges_m[i] * std::cos(a),
                                                                 scan.ranges_m[i] * std::sin(a));
    if ((p - person[0].c).norm() < 0.2) {
      ++on_person;
      EXPECT_EQ(loc.is_static[i], 0) << "beam " << i << " on the person marked static";
    }
  }
  ASSERT_GE(on_person, 3u);
  EXPECT_GE(loc.dynamic_beams, on_person);
  EXPECT_LE(loc.dynamic_beams, on_person + 5);
  // Inserting the scan several times with the person's beams excluded keeps
  // the person out of the static map.
  std::vector<char> exclude(scan.ranges_m.size(), 0);
  for (int i = 0; i < static_cast<int>(exclude.size()); ++i) exclude[i] = loc.is_static[i] ? 0 : 1;
  for (int k = 0; k < 5; ++k) mapper.Insert(scan, kBaseLaser, T, exclude);
  EXPECT_FALSE(std::isfinite(mapper.DistanceToStatic(person[0].c, 0.25)));
  EXPECT_EQ(mapper.summary().beams_excluded, 5 * loc.dynamic_beams);
  // Without exclusion, min_hits scans make it static.
  for (int k = 0; k < 3; ++k) mapper.Insert(scan, kBaseLaser, T);
  EXPECT_TRUE(std::isfinite(mapper.DistanceToStatic(person[0].c, 0.25)));
}

TEST(OnlineMapperTest, TransientReturnsNeedMinHits) {
  OnlineMapper::Options options = NoSpan();
  options.min_hits = 3;
  OnlineMapper mapper(options);
  const Pose2 T(2, 2, 0);
  mapper.Insert(Cast(T * kBaseLaser), kBaseLaser, T);
  mapper.Insert(Cast(T * kBaseLaser), kBaseLaser, T);
  EXPECT_TRUE(mapper.empty());
  const auto loc = mapper.Localize(Cast(T * kBaseLaser), kBaseLaser, T);
  EXPECT_FALSE(loc.matched);
  EXPECT_NE(loc.message.find("static map has 0 points"), std::string::npos) << loc.message;
  mapper.Insert(Cast(T * kBaseLaser), kBaseLaser, T);
  EXPECT_FALSE(mapper.empty());
  EXPECT_EQ(mapper.StaticPoints().size(), mapper.summary().static_voxels);
}

TEST(OnlineMapperTest, StaticNeedsHitsSpanningMinStaticSpan) {
  OnlineMapper::Options options;
  options.min_hits = 3;
  options.min_static_span_s = 2.0;
  OnlineMapper mapper(options);
  const Pose2 T(2, 2, 0);
  LaserScan scan = Cast(T * kBaseLaser);
  // Five scans within 0.5 s (a foot planted during a step): not static.
  for (int k = 0; k < 5; ++k) {
    scan.t = 0.1 * k;
    mapper.Insert(scan, kBaseLaser, T);
  }
  EXPECT_TRUE(mapper.empty());
  scan.t = 1.9;
  mapper.Insert(scan, kBaseLaser, T);
  EXPECT_TRUE(mapper.empty());
  scan.t = 2.0;
  mapper.Insert(scan, kBaseLaser, T);
  EXPECT_FALSE(mapper.empty());
  OnlineMapper::Options bad;
  bad.min_static_span_s = -1.0;
  EXPECT_THROW(OnlineMapper{bad}, std::invalid_argument);
}

// Before any voxel is static (the first second), a scan is matched against
// the voxels of the scans before it, so the odometry's error of that time
// does not go into the map; without the bootstrap the prediction stands.
TEST(OnlineMapperTest, BootstrapMatchesTheFirstScansBeforeAnythingIsStatic) {
  const Pose2 start(2.0, 2.0, 0.3);
  LaserScan first = Cast(start * kBaseLaser);
  first.t = 0.0;
  const Pose2 truth(2.1, 2.05, 0.42);
  const Pose2 predicted(2.1, 2.05, 0.46);  // odometry 0.04 rad off
  LaserScan second = Cast(truth * kBaseLaser);
  second.t = 0.1;
  for (const bool bootstrap : {true, false}) {
    OnlineMapper::Options options;  // static after 2 hits over 1 s
    options.bootstrap_from_unconfirmed = bootstrap;
    OnlineMapper mapper(options);
    mapper.Insert(first, kBaseLaser, start);
    ASSERT_TRUE(mapper.empty());
    const auto loc = mapper.Localize(second, kBaseLaser, predicted);
    EXPECT_EQ(loc.bootstrap, bootstrap);
    if (bootstrap) {
      ASSERT_TRUE(loc.matched) << loc.message;
      EXPECT_NEAR(loc.T_map_base.theta(), truth.theta(), 0.01);
      EXPECT_NEAR(loc.T_map_base.x(), truth.x(), 0.02);
      EXPECT_NEAR(loc.T_map_base.y(), truth.y(), 0.02);
      // Beams are static only against static voxels: none yet.
      EXPECT_EQ(loc.static_beams, 0u);
    } else {
      EXPECT_FALSE(loc.matched);
      EXPECT_NE(loc.message.find("static map has 0 points"), std::string::npos) << loc.message;
      EXPECT_DOUBLE_EQ(loc.T_map_base.theta(), predicted.theta());
    }
  }
  // Once a voxel is static, only static voxels are matched against.
  OnlineMapper::Options options = NoSpan();
  options.bootstrap_from_unconfirmed = true;
  OnlineMapper mapper(options);
  mapper.Insert(first, kBaseLaser, start);
  mapper.Insert(first, kBaseLaser, start);
  ASSERT_FALSE(mapper.empty());
  EXPECT_FALSE(mapper.Localize(second, kBaseLaser, predicted).bootstrap);
}

TEST(OnlineMapperTest, BadInputThrowsAndLeavesTheMapUnchanged) {
  OnlineMapper mapper = Mapped();
  const auto before = mapper.summary().voxels;
  LaserScan scan = Cast(Pose2(2.2, 2, 0));
  EXPECT_THROW(mapper.Insert(scan, kBaseLaser, Pose2(2, 2, 0), std::vector<char>(3, 0)),
               InputError);
  EXPECT_THROW(mapper.Insert(scan, kBaseLaser, Pose2(std::nan(""), 2, 0)), InputError);
  // Beyond the coordinate limit (a 1e19 m pose overflowed the voxel index).
  try {
    mapper.Insert(scan, kBaseLaser, Pose2(1e19, 2, 0));
    ADD_FAILURE() << "accepted a pose at 1e19 m";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("coordinate limit"), std::string::npos) << e.what();
  }
  EXPECT_THROW(mapper.Localize(scan, kBaseLaser, Pose2(2, -1e18, 0)), InputError);
  scan.ranges_m[10] = std::nan("");
  EXPECT_THROW(mapper.Insert(scan, kBaseLaser, Pose2(2, 2, 0)), InputError);
  EXPECT_THROW(mapper.Localize(scan, kBaseLaser, Pose2(2, 2, 0)), InputError);
  EXPECT_EQ(mapper.summary().voxels, before);
  OnlineMapper::Options bad;
  bad.voxel_m = 0.0;
  EXPECT_THROW(OnlineMapper{bad}, std::invalid_argument);
  for (const double sigma : {0.0, -0.01, std::nan("")}) {
    OnlineMapper::Options o;
    o.fallback_match_sigma_m = sigma;
    std::string why;
    EXPECT_FALSE(o.IsValid(&why));
    EXPECT_NE(why.find("fallback_match_sigma_m"), std::string::npos) << why;
    EXPECT_THROW(OnlineMapper{o}, std::invalid_argument);
    o = OnlineMapper::Options();
    o.fallback_match_sigma_rad = sigma;
    why.clear();
    EXPECT_FALSE(o.IsValid(&why));
    EXPECT_NE(why.find("fallback_match_sigma_rad"), std::string::npos) << why;
  }
}

TEST(OnlineMapperTest, VoxelBoundIsCounted) {
  OnlineMapper::Options options = NoSpan();
  options.max_voxels = 50;
  OnlineMapper mapper(options);
  mapper.Insert(Cast(Pose2(2.2, 2, 0)), kBaseLaser, Pose2(2, 2, 0));
  EXPECT_EQ(mapper.summary().voxels, 50u);
  EXPECT_GT(mapper.summary().voxels_refused, 0u);
}

// Localize gives the matcher only the static points near the scan: the
// result equals matching against the whole static map (the field is
// sampled from another origin, so within a fraction of a cell), and the
// points behind the laser are left out.
TEST(OnlineMapperTest, LocalizeEqualsMatchingAgainstTheWholeMap) {
  OnlineMapper mapper(NoSpan());
  // Map the whole room from its centre, looking both ways.
  for (int k = 0; k < 3; ++k) {
    for (const double theta : {0.0, M_PI / 2, M_PI, -M_PI / 2}) {
      const Pose2 T(5.0, 4.0, theta + 0.01 * k);
      mapper.Insert(Cast(T * kBaseLaser), kBaseLaser, T);
    }
  }
  ASSERT_GT(mapper.summary().static_voxels, 500u);
  const std::vector<Eigen::Vector2d> whole = mapper.StaticPoints();
  for (const Pose2& truth : {Pose2(3.0, 5.5, 0.1), Pose2(6.5, 2.0, 2.8), Pose2(2.0, 2.0, -0.7)}) {
    const Pose2 predicted(truth.x() + 0.06, truth.y() - 0.05, truth.theta() + 0.03);
    const LaserScan scan = Cast(truth * kBaseLaser);
    const auto loc = mapper.Localize(scan, kBaseLaser, predicted);
    ASSERT_TRUE(loc.matched) << loc.message;
    // A 180 deg scan from inside the room leaves part of the map out of reach.
    EXPECT_LT(loc.reference_points, whole.size());
    EXPECT_GT(loc.reference_points, 50u);
    const ScanMatcher matcher(mapper.options().matcher);
    const ScanMatchSummary full = matcher.Match(
        whole, PreprocessScan(scan, mapper.options().filter).points, predicted * kBaseLaser);
    ASSERT_TRUE(full.ok) << full.message;
    const Pose2 full_base = full.T_ref_scan * kBaseLaser.inverse();
    EXPECT_NEAR(loc.T_map_base.x(), full_base.x(), 0.01) << full.BriefReport();
    EXPECT_NEAR(loc.T_map_base.y(), full_base.y(), 0.01) << full.BriefReport();
    EXPECT_NEAR(loc.T_map_base.theta(), full_base.theta(), 0.005) << full.BriefReport();
    EXPECT_NEAR(loc.score, full.score, 0.02);
  }
}

// The tiled storage across negative coordinates and tile borders: a room
// shifted to negative coordinates maps and localises as the original, and
// clearing every voxel frees every tile.
TEST(OnlineMapperTest, NegativeCoordinatesAndTileBordersBehaveAsPositiveOnes) {
  // The room is off the voxel grid by a quarter voxel (its axis-aligned
  // walls would otherwise lie on voxel boundaries), and the shifted copy
  // by a whole number of voxels (159, 127: not of tiles) more, so that
  // both see the same voxels and the copy spans negative coordinates and
  // tile borders in other places.
  const Pose2 offset(0.013, 0.017, 0.0);
  const Pose2 shift(-7.95 + 0.013, -6.35 + 0.017, 0.0);
  OnlineMapper a(NoSpan()), b(NoSpan());
  for (int k = 0; k < 12; ++k) {
    const Pose2 T(2.0 + 0.08 * k, 2.0 + 0.04 * k, 0.3 + 0.01 * k);
    const LaserScan scan = Cast(T * kBaseLaser);
    a.Insert(scan, kBaseLaser, offset * T);
    b.Insert(scan, kBaseLaser, shift * T);
  }
  const double na = static_cast<double>(a.summary().static_voxels);
  const double nb = static_cast<double>(b.summary().static_voxels);
  EXPECT_GT(na, 300.0);
  EXPECT_NEAR(na, nb, 0.02 * na);
  EXPECT_GT(b.summary().tiles, 4u);
  // Every static point of the shifted map is at distance 0 from itself and
  // near the original's.
  for (const Eigen::Vector2d& p : b.StaticPoints()) {
    ASSERT_NEAR(b.DistanceToStatic(p, 0.2), 0.0, 1e-12);
    const Eigen::Vector2d back = offset * (shift.inverse() * p);
    ASSERT_LT(a.DistanceToStatic(back, 0.2), 0.1) << back.transpose();
  }
  const Pose2 truth(2.6, 2.25, 0.42);
  const auto loc = b.Localize(Cast(truth * kBaseLaser), kBaseLaser, shift * Pose2(2.68, 2.2, 0.39));
  ASSERT_TRUE(loc.matched) << loc.message;
  EXPECT_NEAR(loc.T_map_base.x(), (shift * truth).x(), 0.02);
  EXPECT_NEAR(loc.T_map_base.y(), (shift * truth).y(), 0.02);
  EXPECT_NEAR(loc.T_map_base.theta(), truth.theta(), 0.01);
}

TEST(OnlineMapperTest, ClearingEveryVoxelFreesEveryTile) {
  OnlineMapper::Options options = NoSpan();
  options.min_hits = 1;
  OnlineMapper mapper(options);
  // A person-like blob of returns 3 m ahead, then the same beams seeing the
  // far wall through where it stood.
  const Pose2 T(2, 4, 0);
  const LaserScan blocked = Cast(T * kBaseLaser, {{Eigen::Vector2d(5.3, 4.0), 0.3}});
  OnlineMapper only_blob(options);
  std::vector<char> not_blob(blocked.ranges_m.size(), 0);
  const LaserScan free = Cast(T * kBaseLaser);
  for (std::size_t i = 0; i < not_blob.size(); ++i) {
    not_blob[i] = std::abs(blocked.ranges_m[i] - free.ranges_m[i]) < 1e-9 ? 1 : 0;
  }
  only_blob.Insert(blocked, kBaseLaser, T, not_blob);
  ASSERT_GT(only_blob.summary().voxels, 5u);
  ASSERT_GE(only_blob.summary().tiles, 1u);
  // Beams that end at the wall pass through the blob: every voxel goes, and
  // with it every tile; beams excluded here add nothing.
  std::vector<char> only_through(free.ranges_m.size(), 1);
  only_blob.Insert(free, kBaseLaser, T, only_through);
  EXPECT_EQ(only_blob.summary().voxels, 0u);
  EXPECT_EQ(only_blob.summary().static_voxels, 0u);
  EXPECT_EQ(only_blob.summary().tiles, 0u);
  EXPECT_TRUE(only_blob.StaticPoints().empty());
  EXPECT_GT(only_blob.summary().voxels_cleared, 5u);
}

}  // namespace
}  // namespace bcm::estimation

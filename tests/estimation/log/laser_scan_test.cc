#include "bcm/estimation/log/laser_scan.h"

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm::estimation {
namespace {

LaserScan MakeScan() {
  LaserScan scan;
  scan.t = 12.5;
  scan.angle_min_rad = -M_PI / 2;
  scan.angle_increment_rad = M_PI / 2;
  scan.range_min_m = 0.1;
  scan.range_max_m = 8.0;
  // beam 0 at -90 deg, 1 at 0 deg, 2 at +90 deg, 3 at 180 deg, 4 at 270 deg
  scan.ranges_m = {1.0, 2.0, 8.0, 0.05, 3.0};
  return scan;
}

TEST(LaserScan, BeamAngleAndIsReturnFollowTheGeometry) {
  const LaserScan scan = MakeScan();
  EXPECT_DOUBLE_EQ(scan.BeamAngle(0), -M_PI / 2);
  EXPECT_DOUBLE_EQ(scan.BeamAngle(2), M_PI / 2);
  EXPECT_TRUE(scan.IsReturn(0));
  EXPECT_TRUE(scan.IsReturn(1));
  EXPECT_FALSE(scan.IsReturn(2));  // at range_max_m: no return
  EXPECT_FALSE(scan.IsReturn(3));  // below range_min_m: invalid
  EXPECT_TRUE(scan.IsReturn(4));
}

TEST(LaserScan, PointsAreTheReturnsInTheLaserFrame) {
  const std::vector<Eigen::Vector2d> points = MakeScan().Points();
  ASSERT_EQ(points.size(), 3u);
  EXPECT_NEAR(points[0].x(), 0.0, 1e-12);
  EXPECT_NEAR(points[0].y(), -1.0, 1e-12);
  EXPECT_NEAR(points[1].x(), 2.0, 1e-12);
  EXPECT_NEAR(points[1].y(), 0.0, 1e-12);
  EXPECT_NEAR(points[2].x(), 0.0, 1e-12);  // 270 deg = -90 deg
  EXPECT_NEAR(points[2].y(), -3.0, 1e-12);
}

TEST(LaserScan, PointsOfAScanWithoutReturnsIsEmpty) {
  LaserScan scan = MakeScan();
  scan.ranges_m.assign(5, scan.range_max_m);
  EXPECT_TRUE(scan.Points().empty());
}

TEST(LaserScan, EqualityComparesEveryField) {
  const LaserScan base = MakeScan();
  EXPECT_TRUE(base == base);
  const std::vector<std::function<void(LaserScan*)>> changes = {
      [](LaserScan* s) { s->t += 1; },
      [](LaserScan* s) { s->angle_min_rad += 0.1; },
      [](LaserScan* s) { s->angle_increment_rad *= 0.5; },
      [](LaserScan* s) { s->range_min_m += 0.01; },
      [](LaserScan* s) { s->range_max_m += 1; },
      [](LaserScan* s) { s->ranges_m[4] = 3.5; },
      [](LaserScan* s) { s->ranges_m.pop_back(); },
  };
  for (std::size_t i = 0; i < changes.size(); ++i) {
    LaserScan changed = base;
    changes[i](&changed);
    EXPECT_FALSE(changed == base) << "change " << i << " not detected";
  }
}

TEST(ValidateScan, AcceptsAValidScan) { EXPECT_NO_THROW(ValidateScan(MakeScan(), "here")); }

TEST(ValidateScan, RejectsEachBadGeometryAndRangeNamingWhere) {
  struct Case {
    const char* name;
    std::function<void(LaserScan*)> change;
    const char* message_part;
  };
  const double nan = std::nan("");
  const std::vector<Case> cases = {
      {"t nan", [&](LaserScan* s) { s->t = nan; }, "scan time is not finite"},
      {"angle_min inf", [](LaserScan* s) { s->angle_min_rad = HUGE_VAL; }, "angle_min_rad"},
      {"increment zero",
       [](LaserScan* s) { s->angle_increment_rad = 0.0; },
       "must be finite and > 0"},
      {"increment negative",
       [](LaserScan* s) { s->angle_increment_rad = -0.01; },
       "angle_increment_rad -0.01"},
      {"increment nan", [&](LaserScan* s) { s->angle_increment_rad = nan; }, "angle_increment_rad"},
      {"increment inf",
       [](LaserScan* s) { s->angle_increment_rad = HUGE_VAL; },
       "angle_increment_rad"},
      {"range_min negative", [](LaserScan* s) { s->range_min_m = -0.1; }, "range limits"},
      {"range_max inf", [](LaserScan* s) { s->range_max_m = HUGE_VAL; }, "range limits"},
      {"range_min equals max",
       [](LaserScan* s) { s->range_min_m = 8.0; },
       "range_min_m < range_max_m"},
      {"range_min nan", [&](LaserScan* s) { s->range_min_m = nan; }, "range limits"},
      {"no beams", [](LaserScan* s) { s->ranges_m.clear(); }, "no beams"},
      {"range nan", [&](LaserScan* s) { s->ranges_m[2] = nan; }, "range 2 is nan"},
      {"range negative", [](LaserScan* s) { s->ranges_m[1] = -1.0; }, "range 1 is -1"},
      {"range inf", [](LaserScan* s) { s->ranges_m[4] = HUGE_VAL; }, "range 4 is inf"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    LaserScan scan = MakeScan();
    c.change(&scan);
    try {
      ValidateScan(scan, "scan at line 7");
      ADD_FAILURE() << "accepted: " << c.name;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("scan at line 7: ", 0), 0u) << what;
      EXPECT_NE(what.find(c.message_part), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace bcm::estimation

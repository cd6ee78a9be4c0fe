// DetectDynamicPeople on synthetic scans: person-sized groups of the
// returns off the map, pairs split, the range edge and bad input refused.
#include "bcm/estimation/people/dynamic_people_detector.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm::estimation {
namespace {

// A half-circle scan of 361 beams (0.5 degree apart, beam 180 straight
// ahead) without returns: every range at range_max_m.
LaserScan EmptyHalfCircleScan(double range_max_m) {
  LaserScan scan;
  scan.angle_min_rad = -M_PI / 2;
  scan.angle_increment_rad = M_PI / 360;
  scan.range_min_m = 0.02;
  scan.range_max_m = range_max_m;
  scan.ranges_m.assign(361, range_max_m);
  return scan;
}

TEST(DetectDynamicPeople, GroupsLegsAndSplitsPairs) {
  LaserScan scan = EmptyHalfCircleScan(20.0);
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

TEST(DetectDynamicPeople, IgnoresTheRangeEdge) {
  // Where the range circle cuts an unmapped wall the newest returns are
  // dynamic: returns within range_edge_margin_m of range_max_m give no person.
  LaserScan scan = EmptyHalfCircleScan(12.0);
  scan.ranges_m[180] = scan.ranges_m[181] = scan.ranges_m[182] = 11.5;
  const std::vector<char> dynamic(361, 0);
  DynamicPeopleOptions o;
  ASSERT_DOUBLE_EQ(o.range_edge_margin_m, 0.7);
  const auto edge = DetectDynamicPeople(scan, dynamic, Pose2(), o);
  ASSERT_TRUE(edge.has_value());
  EXPECT_TRUE(edge->empty());
  o.range_edge_margin_m = 0.4;  // 11.5 m is now inside
  const auto inside = DetectDynamicPeople(scan, dynamic, Pose2(), o);
  ASSERT_TRUE(inside.has_value());
  ASSERT_EQ(inside->size(), 1u);
  EXPECT_NEAR((*inside)[0].p_base.x(), 11.5 + 0.08, 0.05);
  o.range_edge_margin_m = -0.1;
  EXPECT_THROW(DetectDynamicPeople(scan, dynamic, Pose2(), o), std::invalid_argument);
}

}  // namespace
}  // namespace bcm::estimation

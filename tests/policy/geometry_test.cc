#include "bcm/policy/geometry.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/estimation/log/laser_scan.h"
#include "bcm/estimation/slam/occupancy_grid.h"

#include "room.h"

namespace bcm::policy {
namespace {

using testing::Person;
using testing::Room;

const std::vector<Eigen::Vector2d> kPath = {{1.0, 3.0}, {7.0, 3.0}};

TEST(PolicyGeometry, OptionsDefaultsValidAndBadFieldsRejected) {
  PolicyGeometry::Options o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  const auto rejects = [&](auto mutate, const char* field) {
    PolicyGeometry::Options bad;
    mutate(bad);
    std::string w;
    EXPECT_FALSE(bad.IsValid(&w)) << field;
    EXPECT_NE(w.find(field), std::string::npos) << w;
    EXPECT_THROW(PolicyGeometry(Room(), bad), std::invalid_argument);
  };
  rejects([](auto& b) { b.footprint_radius_m = 0.0; }, "footprint_radius_m");
  rejects([](auto& b) { b.footprint_radius_m = NAN; }, "footprint_radius_m");
  rejects([](auto& b) { b.footprint_polygon = {{0, 0}, {1, 0}}; }, "footprint_polygon");
  // Clockwise square.
  rejects(
      [](auto& b) {
        b.footprint_polygon = {{-1, -1}, {-1, 1}, {1, 1}, {1, -1}};
      },
      "footprint_polygon");
  // Not convex.
  rejects(
      [](auto& b) {
        b.footprint_polygon = {{-1, -1}, {1, -1}, {0, -0.5}, {1, 1}, {-1, 1}};
      },
      "footprint_polygon");
  rejects([](auto& b) { b.clearance_m = -0.1; }, "clearance_m");
  rejects([](auto& b) { b.person_radius_m = 0.0; }, "person_radius_m");
  rejects([](auto& b) { b.person_sigma = 6.0; }, "person_sigma");
  rejects([](auto& b) { b.corridor_half_width_m = 0.0; }, "corridor_half_width_m");
  rejects([](auto& b) { b.zones.intimate_m = 0.0; }, "zones.intimate_m");
  rejects([](auto& b) { b.zones.personal_m = 0.4; }, "zones.personal_m");
  rejects([](auto& b) { b.zones.social_m = 1.0; }, "zones.social_m");
  rejects([](auto& b) { b.approach_candidates = 3; }, "approach_candidates");
  rejects([](auto& b) { b.path_weight_per_m = -1.0; }, "path_weight_per_m");
  rejects([](auto& b) { b.turn_step_rad = 0.0; }, "turn_step_rad");
  rejects([](auto& b) { b.max_expansions = 0; }, "max_expansions");
}

TEST(ProxemicZone, NamesRoundTripAndApproachDistanceIsTheZoneEdge) {
  for (ProxemicZone z : {ProxemicZone::kIntimate, ProxemicZone::kPersonal, ProxemicZone::kSocial}) {
    EXPECT_EQ(ProxemicZoneFromString(ToString(z)), z);
  }
  EXPECT_THROW(ProxemicZoneFromString("public"), InputError);
  PolicyGeometry g(Room());
  EXPECT_DOUBLE_EQ(g.ApproachDistance(), 1.2);
  PolicyGeometry::Options o;
  o.keep_out_zone = ProxemicZone::kSocial;
  EXPECT_DOUBLE_EQ(PolicyGeometry(Room(), o).ApproachDistance(), 3.6);
}

TEST(ObstacleMap, RejectsEmptyAndMismatchedMaps) {
  EXPECT_THROW(ObstacleMap(0, 10, 0.05, Eigen::Vector2d::Zero()), InputError);
  EXPECT_THROW(ObstacleMap(10, 10, 0.0, Eigen::Vector2d::Zero()), InputError);
  EXPECT_THROW(ObstacleMap(10, 10, 0.05, Eigen::Vector2d(NAN, 0.0)), InputError);
  EXPECT_THROW(ObstacleMap(10, 10, 0.05, Eigen::Vector2d::Zero(), std::vector<std::uint8_t>(99)),
               InputError);
  estimation::OccupancyGrid empty;
  try {
    ObstacleMap::FromOccupancyGrid(empty);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos) << e.what();
  }
  ObstacleMap room = Room();
  const std::size_t before = room.occupied_cells();
  EXPECT_THROW(room.MarkBox({1.0, 1.0}, {0.0, 2.0}), InputError);
  EXPECT_THROW(room.SetOccupied(160, 0, true), InputError);
  EXPECT_EQ(room.occupied_cells(), before);
  // 2 rows of 160 and 2 columns of 116 more.
  EXPECT_EQ(before, 2u * 160u * 2u + 2u * 2u * 116u);
  EXPECT_TRUE(room.Occupied(0, 0));
  EXPECT_TRUE(room.Occupied(80, 1));
  EXPECT_FALSE(room.Occupied(80, 2));
  EXPECT_FALSE(room.Occupied(-1, 5));
}

TEST(ObstacleMap, FromOccupancyGridTakesTheOccupiedCells) {
  // One scan from (0, 0) facing +x at a wall x = 2.02: beams over +-0.5 rad.
  estimation::LaserScan scan;
  scan.angle_min_rad = -0.5;
  scan.angle_increment_rad = 0.01;
  scan.range_min_m = 0.1;
  scan.range_max_m = 10.0;
  for (int i = 0; i <= 100; ++i) scan.ranges_m.push_back(2.02 / std::cos(scan.BeamAngle(i)));
  estimation::OccupancyGrid grid;
  (void)grid.Build({scan}, {estimation::Pose2()});
  const ObstacleMap map = ObstacleMap::FromOccupancyGrid(grid);
  EXPECT_EQ(map.width(), grid.width());
  int ix = 0, iy = 0;
  ASSERT_TRUE(map.CellOf({2.02, 0.0}, &ix, &iy));
  EXPECT_TRUE(map.Occupied(ix, iy));
  ASSERT_TRUE(map.CellOf({1.0, 0.0}, &ix, &iy));
  EXPECT_FALSE(map.Occupied(ix, iy));  // traced free
  ASSERT_TRUE(map.CellOf({-0.5, 0.0}, &ix, &iy));
  EXPECT_FALSE(map.Occupied(ix, iy));  // unknown, not an obstacle by default
  const ObstacleMap careful = ObstacleMap::FromOccupancyGrid(grid, true);
  EXPECT_TRUE(careful.Occupied(ix, iy));
  EXPECT_GT(careful.occupied_cells(), map.occupied_cells());
}

TEST(PolicyGeometry, CorridorObstructionTrueAndFalse) {
  PolicyGeometry g(Room());  // corridor 0.4 m, person radius 0.25 + 1 sigma (0.1)
  // 0.5 m off the path: 0.5 - 0.35 < 0.4.
  auto hits = g.PathObstructions(kPath, {Person(1, 4.0, 3.5)});
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_EQ(hits[0].person_id, 1);
  EXPECT_NEAR(hits[0].s_m, 3.0, 1e-12);
  EXPECT_NEAR(hits[0].distance_m, 0.5, 1e-12);
  EXPECT_TRUE(hits[0].p_path_m.isApprox(Eigen::Vector2d(4.0, 3.0)));
  // 1.0 m off: 1.0 - 0.35 = 0.65 > 0.4, free...
  EXPECT_FALSE(g.PathObstructed(kPath, {Person(2, 4.0, 4.0)}));
  // ...unless the position is uncertain: sigma 0.4 makes the disc 0.65.
  TrackedPerson vague = Person(2, 4.0, 4.0);
  vague.covariance_map = 0.16 * Eigen::Matrix2d::Identity();
  EXPECT_TRUE(g.PathObstructed(kPath, {vague}));
  // Beyond the end of the path: measured to the end point.
  EXPECT_FALSE(g.PathObstructed(kPath, {Person(3, 7.8, 3.0)}));
  EXPECT_TRUE(g.PathObstructed(kPath, {Person(3, 7.7, 3.0)}));
  // A wider corridor catches more.
  PolicyGeometry::Options wide;
  wide.corridor_half_width_m = 0.7;
  EXPECT_TRUE(PolicyGeometry(Room(), wide).PathObstructed(kPath, {Person(2, 4.0, 4.0)}));
  // Several, in order along the path.
  hits = g.PathObstructions({{1.0, 3.0}, {4.0, 3.0}, {4.0, 5.0}},
                            {Person(5, 4.2, 4.5), Person(6, 2.0, 3.1), Person(7, 1.0, 1.0)});
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_EQ(hits[0].person_id, 6);
  EXPECT_EQ(hits[1].person_id, 5);
  EXPECT_EQ(hits[1].segment, 1);
  EXPECT_NEAR(hits[1].s_m, 3.0 + 1.5, 1e-12);
}

TEST(PolicyGeometry, BadPathsAndPeopleAreRejected) {
  PolicyGeometry g(Room());
  EXPECT_THROW((void)g.PathObstructions({{1.0, 1.0}}, {}), InputError);
  EXPECT_THROW((void)g.PathObstructions({{1.0, 1.0}, {NAN, 2.0}}, {}), InputError);
  TrackedPerson bad = Person(1, 4.0, 3.0);
  bad.p_map.x() = INFINITY;
  EXPECT_THROW((void)g.PathObstructions(kPath, {bad}), InputError);
  bad = Person(1, 4.0, 3.0);
  bad.body_probabilities = {0.5, 0.1, 0.1};
  EXPECT_THROW((void)g.SweepPath(kPath, {bad}), InputError);
  bad = Person(1, 4.0, 3.0);
  bad.covariance_map << 0.01, 0.0, 0.0, -0.01;
  EXPECT_THROW((void)g.ApproachPose(bad, estimation::Pose2(1, 3, 0), {}), InputError);
  EXPECT_THROW((void)g.ApproachPose(Person(1, 4, 3), estimation::Pose2(NAN, 3, 0), {}), InputError);
  EXPECT_THROW((void)g.SegmentFree({0, 0}, {NAN, 0}), InputError);
  EXPECT_THROW((void)g.PoseFree(estimation::Pose2(1, INFINITY, 0), {}), InputError);
}

TEST(PolicyGeometry, SweptCircleStopsAtThePersonAndAtTheWall) {
  PolicyGeometry g(Room());  // robot 0.3 + 0.1 clearance
  // A person at (4, 3) of radius 0.35: first contact with the robot centre at
  // x = 4 - 0.75, s = 2.25.
  SweepSummary s = g.SweepPath(kPath, {Person(9, 4.0, 3.0)});
  ASSERT_TRUE(s.collides) << s.BriefReport();
  EXPECT_EQ(s.person_id, 9);
  EXPECT_NEAR(s.s_m, 2.25, 2e-3);
  EXPECT_DOUBLE_EQ(s.path_length_m, 6.0);
  // Clear when the person stands 0.8 m aside (0.8 > 0.75).
  EXPECT_FALSE(g.SweepPath(kPath, {Person(9, 4.0, 3.8)}).collides);
  // A wall across the path at x in [5.0, 5.1]: contact at x = 4.6, s = 3.6.
  ObstacleMap walled = Room();
  walled.MarkBox({5.0, 2.0}, {5.1, 4.0});
  PolicyGeometry gw(walled);
  s = gw.SweepPath(kPath);
  ASSERT_TRUE(s.collides);
  EXPECT_EQ(s.person_id, -1);
  EXPECT_EQ(s.cell_ix, 100);
  EXPECT_NEAR(s.s_m, 3.6, 2e-3);
  EXPECT_NE(s.BriefReport().find("static obstacle"), std::string::npos);
  EXPECT_FALSE(gw.SegmentFree({1.0, 3.0}, {7.0, 3.0}));
  EXPECT_TRUE(gw.SegmentFree({1.0, 1.0}, {7.0, 1.0}));
  // Beside the wall's end (y = 4.0): 0.45 m above it is free, 0.35 m not.
  EXPECT_TRUE(gw.SegmentFree({1.0, 4.45}, {7.0, 4.45}));
  EXPECT_FALSE(gw.SegmentFree({1.0, 4.35}, {7.0, 4.35}));
  // People count for SegmentFree when given.
  EXPECT_FALSE(g.SegmentFree({1.0, 3.0}, {7.0, 3.0}, {Person(1, 3.0, 3.0)}));
}

TEST(PolicyGeometry, SweptPolygonUsesTheRealShape) {
  ObstacleMap walled = Room();
  walled.MarkBox({5.0, 2.0}, {5.1, 4.0});
  PolicyGeometry::Options o;
  o.clearance_m = 0.0;
  o.footprint_polygon = {{-0.25, -0.25}, {0.25, -0.25}, {0.25, 0.25}, {-0.25, 0.25}};
  PolicyGeometry g(walled, o);
  // A 0.5 m square: contact when its front reaches x = 5.0, s = 3.75.
  const SweepSummary s = g.SweepPath(kPath);
  ASSERT_TRUE(s.collides);
  EXPECT_NEAR(s.s_m, 3.75, 2e-3);
  // Beside the wall end, 0.3 m above: a square of half-width 0.25 passes,
  // its circumscribed circle (0.354) would not.
  EXPECT_TRUE(g.SegmentFree({1.0, 4.35}, {7.0, 4.35}));
  EXPECT_NEAR(g.InflatedRadius(), std::sqrt(2.0) * 0.25, 1e-12);
  // Turning in place: a long thin robot (1.2 m x 0.2 m) at (2, 1.0) can go
  // along x (0.1 m half-width, wall at 0.1), but turning to +y at that
  // vertex hits the south wall with its rear.
  PolicyGeometry::Options thin = o;
  thin.footprint_polygon = {{-0.6, -0.1}, {0.6, -0.1}, {0.6, 0.1}, {-0.6, 0.1}};
  PolicyGeometry gt(Room(), thin);
  EXPECT_FALSE(gt.SweepPath({{1.0, 0.5}, {3.0, 0.5}}).collides);
  const SweepSummary turn = gt.SweepPath({{1.0, 0.5}, {3.0, 0.5}, {3.0, 3.0}});
  ASSERT_TRUE(turn.collides);
  EXPECT_NEAR(turn.s_m, 2.0, 1e-9);
  EXPECT_EQ(turn.cell_iy, 1);
}

TEST(GridPlanner, FindsAPathAroundAWallAndReportsNoneWhenBlocked) {
  ObstacleMap walled = Room();
  walled.MarkBox({4.0, 0.0}, {4.1, 4.5});  // a wall from the south, gap above y = 4.5
  PolicyGeometry g(walled);
  const PlanSummary plan = g.ShortestPath({2.0, 2.0}, {6.0, 2.0});
  ASSERT_TRUE(plan.found) << plan.BriefReport();
  // Around the wall's end: at least 2 * hypot(2, 2.5 + 0.4).
  EXPECT_GT(plan.length_m, 2.0 * std::hypot(2.0, 2.9) - 0.1);
  EXPECT_LT(plan.length_m, 2.0 * std::hypot(2.0, 2.9) + 1.0);
  double max_y = 0.0;
  for (std::size_t i = 0; i < plan.path_m.size(); ++i) {
    EXPECT_TRUE(g.planner().IsFree(plan.path_m[i]) || i == 0);
    max_y = std::max(max_y, plan.path_m[i].y());
    // FCL agrees that each step of the path is collision-free.
    if (i > 0) {
      EXPECT_TRUE(g.SegmentFree(plan.path_m[i - 1], plan.path_m[i])) << i;
    }
  }
  EXPECT_GT(max_y, 4.5 + 0.4);
  // Closing the gap: no path, with the reason.
  walled.MarkBox({4.0, 4.5}, {4.1, 6.0});
  PolicyGeometry closed(walled);
  const PlanSummary none = closed.ShortestPath({2.0, 2.0}, {6.0, 2.0});
  EXPECT_FALSE(none.found);
  EXPECT_NE(none.message.find("not connected"), std::string::npos) << none.message;
  // A goal within the inflation of the wall, and one outside the map.
  EXPECT_FALSE(closed.ShortestPath({2.0, 2.0}, {4.3, 2.0}).found);
  EXPECT_NE(closed.ShortestPath({2.0, 2.0}, {4.3, 2.0}).message.find("within"), std::string::npos);
  EXPECT_FALSE(closed.ShortestPath({2.0, 2.0}, {9.0, 2.0}).found);
  EXPECT_THROW((void)closed.ShortestPath({NAN, 2.0}, {6.0, 2.0}), InputError);
  // A budget too small to reach the goal.
  GridPlanner tiny(walled, GridPlanner::Options{0.4, 10});
  const PlanSummary cut = tiny.ShortestPath({2.0, 2.0}, {3.0, 2.0});
  EXPECT_FALSE(cut.found);
  EXPECT_NE(cut.message.find("budget"), std::string::npos);
  // A straight, unobstructed path has the straight length.
  const PlanSummary straight = closed.ShortestPath({1.0, 1.025}, {3.0, 1.025});
  ASSERT_TRUE(straight.found);
  EXPECT_NEAR(straight.length_m, 2.0, 1e-9);
  EXPECT_THROW(GridPlanner(walled, GridPlanner::Options{-1.0, 10}), std::invalid_argument);
}

TEST(PolicyGeometry, FclAndTheGridAgreeOnCollisions) {
  ObstacleMap map = Room();
  map.MarkBox({2.0, 2.0}, {2.6, 2.3});
  map.MarkBox({5.0, 1.0}, {5.1, 4.0});
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> cell(0, 200);
  for (int i = 0; i < 60; ++i) {  // scattered single cells
    map.SetOccupied(20 + cell(rng) % 120, 20 + cell(rng) % 80, true);
  }
  PolicyGeometry::Options o;
  o.footprint_radius_m = 0.31;
  o.clearance_m = 0.0;
  PolicyGeometry g(map, o);
  std::uniform_int_distribution<int> ix(0, map.width() - 1), iy(0, map.height() - 1);
  int blocked = 0;
  for (int k = 0; k < 3000; ++k) {
    const int x = ix(rng), y = iy(rng);
    const estimation::Pose2 pose(map.CellCenter(x, y), 0.3);
    const bool fcl_free = g.PoseFree(pose, {});
    EXPECT_EQ(fcl_free, g.planner().CellFree(x, y)) << "cell " << x << ", " << y;
    blocked += fcl_free ? 0 : 1;
  }
  EXPECT_GT(blocked, 300);  // both outcomes sampled often
  EXPECT_LT(blocked, 2700);
}

TEST(PolicyGeometry, ApproachPoseAtSocialDistanceFacingThePerson) {
  PolicyGeometry g(Room());
  const TrackedPerson person = Person(4, 4.0, 3.0);
  const estimation::Pose2 robot(1.5, 3.0, 0.0);
  const ApproachSummary a = g.ApproachPose(person, robot, {person}, kPath);
  ASSERT_TRUE(a.pose) << a.BriefReport();
  EXPECT_EQ(a.failure, ApproachFailure::kNone);
  EXPECT_NEAR((a.pose->translation() - person.p_map).norm(), 1.2, 1e-9);
  const Eigen::Vector2d to_person = person.p_map - a.pose->translation();
  EXPECT_NEAR(
      estimation::WrapAngle(std::atan2(to_person.y(), to_person.x()) - a.pose->theta()), 0.0, 1e-9);
  // On the robot's side, on the path: (2.8, 3).
  EXPECT_NEAR(a.pose->x(), 2.8, 1e-9);
  EXPECT_NEAR(a.pose->y(), 3.0, 1e-9);
  EXPECT_TRUE(g.PoseFree(*a.pose, {person}));
  EXPECT_NEAR(a.path_length_m, 1.3, 0.06);
  // Another person standing there: the pose moves, still free and at 1.2 m.
  const TrackedPerson other = Person(5, 2.8, 3.0);
  const ApproachSummary b = g.ApproachPose(person, robot, {person, other}, kPath);
  ASSERT_TRUE(b.pose);
  EXPECT_TRUE(g.PoseFree(*b.pose, {person, other}));
  EXPECT_GT((b.pose->translation() - other.p_map).norm(), 0.3 + 0.1 + 0.35);
  EXPECT_NEAR((b.pose->translation() - person.p_map).norm(), 1.2, 1e-9);
}

TEST(PolicyGeometry, ApproachPoseNextToAWallPicksAnotherSide) {
  // A person 0.6 m from the east wall (face at x = 7.9), the robot north,
  // slightly east of them: the pose straight towards the robot, at
  // x = 7.3 + 1.2 cos(78.7 deg) = 7.54, is within 0.4 m of the wall.
  PolicyGeometry g(Room());
  const TrackedPerson person = Person(1, 7.3, 3.0);
  const estimation::Pose2 robot(7.48, 3.9, -M_PI / 2);
  ApproachSummary a = g.ApproachPose(person, robot, {person});
  ASSERT_TRUE(a.pose) << a.BriefReport();
  EXPECT_GT(a.colliding, 0);
  EXPECT_TRUE(g.PoseFree(*a.pose, {person}));
  EXPECT_NEAR((a.pose->translation() - person.p_map).norm(), 1.2, 1e-9);
  EXPECT_LE(a.pose->x(), 7.9 - 0.4);
  // Not the direction of the robot, but as near to it as the wall allows:
  // still north of the person.
  const Eigen::Vector2d u = a.pose->translation() - person.p_map;
  const Eigen::Vector2d v = robot.translation() - person.p_map;
  const double off = std::acos(u.dot(v) / (u.norm() * v.norm()));
  EXPECT_GT(off, 2.0 * M_PI / 180.0);
  EXPECT_LT(off, 15.0 * M_PI / 180.0);
  EXPECT_GT(a.pose->y(), 3.0);

  // Behind an inner wall: the robot west of the wall, the person east of it.
  // The western poses would talk through the wall: the robot goes around.
  ObstacleMap walled = Room();
  walled.MarkBox({5.0, 0.0}, {5.1, 4.5});
  PolicyGeometry gw(walled);
  const TrackedPerson behind = Person(2, 5.7, 2.0);
  a = gw.ApproachPose(behind, estimation::Pose2(3.0, 2.0, 0.0), {behind});
  ASSERT_TRUE(a.pose) << a.BriefReport();
  EXPECT_GT(a.occluded, 0);
  EXPECT_GT(a.pose->x(), 5.1 + 0.4);
  EXPECT_TRUE(gw.PoseFree(*a.pose, {behind}));
  EXPECT_GT(a.path_length_m, 2.0 * 2.5);  // around the wall's end at y = 4.5
}

TEST(PolicyGeometry, ApproachRefusesAPersonInsideAnObstacleOrUnreachable) {
  ObstacleMap walled = Room();
  walled.MarkBox({5.0, 0.0}, {5.1, 4.5});
  PolicyGeometry g(walled);
  const estimation::Pose2 robot(3.0, 2.0, 0.0);
  ApproachSummary a = g.ApproachPose(Person(3, 5.05, 2.0), robot, {});
  EXPECT_FALSE(a.pose);
  EXPECT_EQ(a.failure, ApproachFailure::kPersonInObstacle);
  EXPECT_NE(a.message.find("inside a static obstacle"), std::string::npos) << a.message;
  // Overlapping the wall with the body (centre 0.15 m off it).
  EXPECT_EQ(g.ApproachPose(Person(3, 5.25, 2.0), robot, {}).failure,
            ApproachFailure::kPersonInObstacle);
  EXPECT_EQ(g.ApproachPose(Person(3, 9.0, 2.0), robot, {}).failure,
            ApproachFailure::kPersonOutsideMap);

  // Inside a closed 3 m x 3 m pen: free poses exist, none reachable.
  ObstacleMap pen = Room();
  pen.MarkBox({4.0, 1.0}, {7.0, 1.1});
  pen.MarkBox({4.0, 4.0}, {7.0, 4.1});
  pen.MarkBox({4.0, 1.0}, {4.1, 4.1});
  pen.MarkBox({6.9, 1.0}, {7.0, 4.1});
  PolicyGeometry gp(pen);
  a = gp.ApproachPose(Person(1, 5.5, 2.5), robot, {});
  EXPECT_FALSE(a.pose);
  EXPECT_EQ(a.failure, ApproachFailure::kUnreachable) << a.BriefReport();
  EXPECT_GT(a.unreachable, 0);
  // In a 1.6 m box: every pose at 1.2 m is in, too near or behind a wall.
  ObstacleMap box = Room();
  box.MarkBox({4.7, 1.7}, {6.3, 1.8});
  box.MarkBox({4.7, 3.2}, {6.3, 3.3});
  box.MarkBox({4.7, 1.7}, {4.8, 3.3});
  box.MarkBox({6.2, 1.7}, {6.3, 3.3});
  PolicyGeometry gb(box);
  a = gb.ApproachPose(Person(1, 5.5, 2.5), robot, {});
  EXPECT_FALSE(a.pose);
  EXPECT_EQ(a.failure, ApproachFailure::kNoFreePose) << a.BriefReport();
  EXPECT_EQ(a.colliding + a.occluded, a.candidates);
}

}  // namespace
}  // namespace bcm::policy

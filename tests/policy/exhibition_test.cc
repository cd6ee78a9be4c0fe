// The policy's geometry in the simulator's exhibition room (the world the
// tour guide runs in): the tour path is free for the robot, visitors at the
// activity zones do not obstruct it, and anyone standing on it can be
// approached at 1.2 m.
#include <cmath>

#include <gtest/gtest.h>

#include "bcm/policy/geometry.h"
#include "bcm/policy/policy.h"
#include "bcm/simulation/world.h"

namespace bcm::policy {
namespace {

// A cell is an obstacle when a wall or an object touches its square (the
// disc around its centre through its corners: conservative).
ObstacleMap Rasterize(const simulation::World& world, double res) {
  const Eigen::Vector2d size = world.extent_max - world.extent_min;
  const int w = static_cast<int>(std::ceil(size.x() / res));
  const int h = static_cast<int>(std::ceil(size.y() / res));
  ObstacleMap map(w, h, res, world.extent_min);
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix) {
      if (!world.IsFree(map.CellCenter(ix, iy), 0.5 * std::sqrt(2.0) * res)) {
        map.SetOccupied(ix, iy, true);
      }
    }
  }
  return map;
}

TrackedPerson At(int id, const Eigen::Vector2d& p) {
  TrackedPerson person;
  person.id = id;
  person.p_map = p;
  return person;
}

class Exhibition : public ::testing::Test {
 protected:
  Exhibition() : world_(simulation::BuiltinExhibition()), geometry_(Rasterize(world_, 0.05)) {}
  simulation::World world_;
  PolicyGeometry geometry_;
};

TEST_F(Exhibition, TheTourPathIsFreeForTheRobot) {
  EXPECT_GT(geometry_.map().occupied_cells(), 500u);
  const SweepSummary s = geometry_.SweepPath(world_.tour_path);
  EXPECT_FALSE(s.collides) << s.BriefReport();
  EXPECT_TRUE(geometry_.PoseFree(world_.robot_post, {}));
}

TEST_F(Exhibition, VisitorsAtTheActivityZonesDoNotObstructThePath) {
  std::vector<TrackedPerson> visitors;
  for (const auto& object : world_.objects) {
    if (object.has_zone)
      visitors.push_back(At(static_cast<int>(visitors.size()), object.zone.p_map));
  }
  ASSERT_GE(visitors.size(), 8u);
  const auto hits = geometry_.PathObstructions(world_.tour_path, visitors);
  EXPECT_TRUE(hits.empty()) << "person " << hits[0].person_id << " at " << hits[0].distance_m
                            << " m";
  // But the robot's sweep along the path does not touch them either.
  EXPECT_FALSE(geometry_.SweepPath(world_.tour_path, visitors).collides);
}

TEST_F(Exhibition, AnyoneOnThePathCanBeApproached) {
  const double length = world_.TourPathLength();
  for (double f = 0.05; f < 0.96; f += 0.05) {
    const TrackedPerson person = At(1, world_.TourPathPoint(f));
    ASSERT_TRUE(geometry_.PathObstructed(world_.tour_path, {person})) << f;
    // The robot 1.5 m behind them on the path (or at its post).
    const double back = std::max(0.0, f - 1.5 / length);
    const Eigen::Vector2d p_robot =
        back > 0.0 ? world_.TourPathPoint(back) : world_.robot_post.translation();
    const ApproachSummary a =
        geometry_.ApproachPose(person, estimation::Pose2(p_robot, 0.0), {person}, world_.tour_path);
    ASSERT_TRUE(a.pose) << "f = " << f << ": " << a.BriefReport();
    EXPECT_NEAR((a.pose->translation() - person.p_map).norm(), 1.2, 1e-9);
    EXPECT_TRUE(geometry_.PoseFree(*a.pose, {person}));
    EXPECT_TRUE(world_.IsFree(a.pose->translation(), 0.3)) << f;  // the simulator agrees
  }
}

}  // namespace
}  // namespace bcm::policy

#include "bcm/estimation/slam/occupancy_grid.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/estimation/slam/likelihood_field.h"
#include "bcm/estimation/slam/ros_map.h"

#include "testing/test_data.h"

namespace bcm::estimation {
namespace {

constexpr double kHalf = 2.0;  // the room is [-2, 2] x [-2, 2] m

// A 360-beam scan from `T_world_scan` inside the square room: each range is
// the distance to the wall along the beam.
LaserScan RoomScan(const Pose2& T_world_scan) {
  LaserScan s;
  s.angle_min_rad = -M_PI;
  s.angle_increment_rad = 2.0 * M_PI / 360.0;
  s.range_min_m = 0.05;
  s.range_max_m = 20.0;
  for (int i = 0; i < 360; ++i) {
    const double a = T_world_scan.theta() + s.BeamAngle(i);
    const double c = std::cos(a), d = std::sin(a);
    double r = 1e9;
    if (std::abs(c) > 1e-12) r = std::min(r, ((c > 0 ? kHalf : -kHalf) - T_world_scan.x()) / c);
    if (std::abs(d) > 1e-12) r = std::min(r, ((d > 0 ? kHalf : -kHalf) - T_world_scan.y()) / d);
    s.ranges_m.push_back(r);
  }
  return s;
}

struct Room {
  std::vector<LaserScan> scans;
  std::vector<Pose2> poses;
};

Room MakeRoom() {
  Room room;
  for (int i = 0; i < 10; ++i) {
    const Pose2 T(0.9 * std::cos(i * 0.7), 0.9 * std::sin(i * 1.1), 0.3 * i);
    room.poses.push_back(T);
    room.scans.push_back(RoomScan(T));
  }
  return room;
}

TEST(OccupancyGrid, SyntheticRoomWallsOccupiedInteriorFreeOutsideUnknown) {
  const Room room = MakeRoom();
  OccupancyGrid grid;
  const OccupancyGridSummary s = grid.Build(room.scans, room.poses);
  EXPECT_EQ(s.scans, 10u);
  EXPECT_EQ(s.beams, 3600u);
  EXPECT_EQ(s.hits, 3600u);
  EXPECT_EQ(s.no_return, 0u);
  // Extent: the walls plus the 1 m margin, 5 cm cells.
  EXPECT_NEAR(grid.width() * 0.05, 6.0, 0.15);
  EXPECT_NEAR(grid.height() * 0.05, 6.0, 0.15);
  // Every beam endpoint (on a wall) is occupied.
  int endpoints_occupied = 0, endpoints = 0;
  for (std::size_t k = 0; k < room.scans.size(); ++k) {
    for (const Eigen::Vector2d& p : room.scans[k].Points()) {
      ++endpoints;
      endpoints_occupied += grid.StateAt(room.poses[k] * p) == CellState::kOccupied;
    }
  }
  EXPECT_EQ(endpoints_occupied, endpoints);
  // The interior (10 cm away from the walls) is free, every cell of it.
  int interior = 0, interior_free = 0;
  for (double x = -1.85; x <= 1.85; x += 0.05) {
    for (double y = -1.85; y <= 1.85; y += 0.05) {
      ++interior;
      interior_free += grid.StateAt({x, y}) == CellState::kFree;
    }
  }
  EXPECT_EQ(interior_free, interior);
  // Outside the walls: unknown, in the margin and beyond the grid.
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(2.5, 0.0),
                                   Eigen::Vector2d(-2.6, 1.0),
                                   Eigen::Vector2d(0.0, 2.4),
                                   Eigen::Vector2d(50.0, 0.0)}) {
    EXPECT_EQ(grid.StateAt(p), CellState::kUnknown) << p.transpose();
  }
  // Occupied cells are all on the walls.
  for (int y = 0; y < grid.height(); ++y) {
    for (int x = 0; x < grid.width(); ++x) {
      if (grid.State(x, y) != CellState::kOccupied) continue;
      const Eigen::Vector2d c = grid.CellCenter(x, y);
      EXPECT_NEAR(c.cwiseAbs().maxCoeff(), kHalf, 0.05) << c.transpose();
    }
  }
}

TEST(OccupancyGrid, NoReturnAndFarBeamsAreCountedAndNotHits) {
  Room room = MakeRoom();
  room.scans[0].ranges_m[0] = room.scans[0].range_max_m;  // no return
  room.scans[0].ranges_m[1] = 0.01;                       // below range_min: no return
  OccupancyGrid::Options o;
  o.max_range_m = 1.0;  // every wall return from near the centre is beyond
  OccupancyGrid grid(o);
  const OccupancyGridSummary s = grid.Build(room.scans, room.poses);
  EXPECT_EQ(s.no_return, 2u);
  EXPECT_EQ(s.hits + s.truncated + s.no_return, s.beams);
  // Every pose is at least 1.1 m from the walls: all returns are beyond 1 m.
  EXPECT_EQ(s.hits, 0u);
  EXPECT_EQ(s.truncated, 3598u);
  EXPECT_EQ(s.occupied_cells, 0u);
  EXPECT_GT(s.free_cells, 100u);
  EXPECT_EQ(grid.StateAt({kHalf - 0.01, 0.0}), CellState::kUnknown);
}

TEST(OccupancyGrid, BadInputThrowsAndLeavesTheGridUnchanged) {
  const Room room = MakeRoom();
  OccupancyGrid grid;
  grid.Build(room.scans, room.poses);
  const int w = grid.width();
  const double lo = grid.LogOdds(w / 2, grid.height() / 2);
  std::vector<Pose2> short_poses(room.poses.begin(), room.poses.end() - 1);
  try {
    grid.Build(room.scans, short_poses);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("10 scans but 9 poses"), std::string::npos) << e.what();
  }
  std::vector<Pose2> bad = room.poses;
  bad[3] = Pose2(std::nan(""), 0.0, 0.0);
  try {
    grid.Build(room.scans, bad);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pose 3"), std::string::npos) << e.what();
  }
  std::vector<LaserScan> nan_scan = room.scans;
  nan_scan[5].ranges_m[7] = std::nan("");
  EXPECT_THROW(grid.Build(nan_scan, room.poses), InputError);
  EXPECT_THROW(grid.Build({}, {}), InputError);
  std::vector<Pose2> far = room.poses;
  far[1] = Pose2(5000.0, 0.0, 0.0);  // 100 km wide at 5 cm
  EXPECT_THROW(grid.Build(room.scans, far), InputError);
  EXPECT_EQ(grid.width(), w);
  EXPECT_EQ(grid.LogOdds(w / 2, grid.height() / 2), lo);
  EXPECT_THROW(grid.LogOdds(-1, 0), InputError);
  EXPECT_THROW(grid.State(w, 0), InputError);
}

TEST(OccupancyGrid, OptionsDefaultsValidAndBadFieldsRejected) {
  std::string why;
  EXPECT_TRUE(OccupancyGrid::Options().IsValid(&why)) << why;
  auto rejects = [](auto edit, const std::string& field) {
    OccupancyGrid::Options o;
    edit(o);
    std::string w;
    EXPECT_FALSE(o.IsValid(&w)) << field;
    EXPECT_NE(w.find(field), std::string::npos) << w;
    EXPECT_THROW(OccupancyGrid{o}, std::invalid_argument);
  };
  rejects([](auto& o) { o.resolution_m = 0.0; }, "resolution_m");
  rejects([](auto& o) { o.hit_log_odds = -0.1; }, "hit_log_odds");
  rejects([](auto& o) { o.miss_log_odds = 0.1; }, "miss_log_odds");
  rejects([](auto& o) { o.min_log_odds = 1.0; }, "min_log_odds");
  rejects([](auto& o) { o.max_log_odds = std::nan(""); }, "max_log_odds");
  rejects([](auto& o) { o.free_threshold = 0.7; }, "free_threshold");
  rejects([](auto& o) { o.occupied_threshold = 1.0; }, "occupied_threshold");
  rejects([](auto& o) { o.max_range_m = 0.0; }, "max_range_m");
  rejects([](auto& o) { o.margin_m = -1.0; }, "margin_m");
}

TEST(CellState, StringRoundTripAndUnknownNameRejected) {
  for (CellState s : {CellState::kUnknown, CellState::kFree, CellState::kOccupied}) {
    EXPECT_EQ(CellStateFromString(ToString(s)), s);
  }
  EXPECT_THROW(CellStateFromString("wall"), InputError);
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(WriteRosMap, YamlFieldsAndPgmHeaderAndPixels) {
  const Room room = MakeRoom();
  OccupancyGrid grid;
  grid.Build(room.scans, room.poses);
  const std::string dir = bcm::testing::TempDir();
  WriteRosMap(grid, dir + "/map.pgm", dir + "/map.yaml");
  const std::string yaml = ReadAll(dir + "/map.yaml");
  EXPECT_NE(yaml.find("image: map.pgm\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("resolution: 0.050000\n"), std::string::npos) << yaml;
  char origin[128];
  std::snprintf(origin,
                sizeof(origin),
                "origin: [%.6f, %.6f, 0.0]\n",
                grid.origin_m().x(),
                grid.origin_m().y());
  EXPECT_NE(yaml.find(origin), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("negate: 0\n"), std::string::npos);
  EXPECT_NE(yaml.find("occupied_thresh: 0.650000\n"), std::string::npos);
  EXPECT_NE(yaml.find("free_thresh: 0.196000\n"), std::string::npos);

  const std::string pgm = ReadAll(dir + "/map.pgm");
  std::istringstream in(pgm);
  std::string magic, comment_hash;
  in >> magic;
  EXPECT_EQ(magic, "P5");
  in >> std::ws;
  std::string comment;
  std::getline(in, comment);
  EXPECT_EQ(comment[0], '#');
  int w = 0, h = 0, maxval = 0;
  in >> w >> h >> maxval;
  in.get();  // the single whitespace after maxval
  EXPECT_EQ(w, grid.width());
  EXPECT_EQ(h, grid.height());
  EXPECT_EQ(maxval, 255);
  const std::size_t header = static_cast<std::size_t>(in.tellg());
  ASSERT_EQ(pgm.size(), header + static_cast<std::size_t>(w) * h);
  // Row 0 of the image is the top (largest y) of the map.
  auto pixel = [&](int x, int iy) {
    return static_cast<unsigned char>(pgm[header + static_cast<std::size_t>(h - 1 - iy) * w + x]);
  };
  int ix = 0, iy = 0;
  ASSERT_TRUE(grid.CellOf({0.0, 1.0}, &ix, &iy));
  EXPECT_EQ(pixel(ix, iy), 254);  // free
  ASSERT_TRUE(grid.CellOf({2.5, 1.0}, &ix, &iy));
  EXPECT_EQ(pixel(ix, iy), 205);  // unknown
  const Eigen::Vector2d wall = room.poses[0] * room.scans[0].Points()[90];
  ASSERT_TRUE(grid.CellOf(wall, &ix, &iy));
  EXPECT_EQ(pixel(ix, iy), 0);  // occupied

  const Image image = RenderMap(grid, room.poses);
  EXPECT_EQ(image.width(), w);
  EXPECT_EQ(image.At(ix, h - 1 - iy), (Rgb{0, 0, 0}));
  EXPECT_THROW(WriteRosMap(OccupancyGrid(), dir + "/e.pgm", dir + "/e.yaml"), InputError);
  EXPECT_THROW(WriteRosMap(grid, "/nonexistent-dir/map.pgm", dir + "/x.yaml"), IoError);
}

TEST(LikelihoodField, DistancesToTheWallsAndValues) {
  const Room room = MakeRoom();
  OccupancyGrid grid;
  grid.Build(room.scans, room.poses);
  LikelihoodField::Options o;
  o.sigma_m = 0.1;
  o.max_distance_m = 3.0;
  const LikelihoodField field(grid, o);
  // The occupied cells straddle the walls at +-2 m (within a cell).
  EXPECT_NEAR(field.DistanceM({1.5, 0.0}), 0.5, 0.06);
  EXPECT_NEAR(field.DistanceM({0.0, 0.0}), 2.0, 0.06);
  EXPECT_NEAR(field.DistanceM({-1.0, 1.2}), 0.8, 0.06);
  EXPECT_NEAR(field.DistanceM({1.7, 1.6}), 0.3, 0.06);  // nearest: y = 2 wall at 0.4, x at 0.3
  const Eigen::Vector2d wall = room.poses[0] * room.scans[0].Points()[90];
  EXPECT_GT(field.Value(wall), 0.85);
  EXPECT_LT(field.Value({1.5, 0.0}), 1e-4);
  EXPECT_EQ(field.DistanceM({100.0, 0.0}), 3.0);  // outside: capped
  EXPECT_LT(field.Value({100.0, 0.0}), 1e-10);
  const OccupancyGrid empty_grid;
  EXPECT_THROW(LikelihoodField{empty_grid}, InputError);
  LikelihoodField::Options bad;
  bad.sigma_m = 0.0;
  EXPECT_THROW(LikelihoodField(grid, bad), std::invalid_argument);
  bad = LikelihoodField::Options();
  bad.max_distance_m = -1.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("max_distance_m"), std::string::npos);
}

}  // namespace
}  // namespace bcm::estimation

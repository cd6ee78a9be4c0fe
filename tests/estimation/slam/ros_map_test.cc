// ROS map_server files (ros_map.h): what WriteRosMap writes ReadRosMap reads
// back cell for cell; an ASCII PGM with negate; and the bad inputs, each
// naming the file, the line and the field.
#include "bcm/estimation/slam/ros_map.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/estimation/slam/occupancy_grid.h"

#include "testing/test_data.h"

namespace bcm::estimation {
namespace {

// One scan from the origin of a circular room of radius 1.5 m.
OccupancyGrid CircleGrid() {
  LaserScan s;
  s.angle_min_rad = -M_PI;
  s.angle_increment_rad = 2.0 * M_PI / 180.0;
  s.range_min_m = 0.05;
  s.range_max_m = 20.0;
  s.ranges_m.assign(180, 1.5);
  OccupancyGrid grid;
  grid.Build({s}, {Pose2(0.3, -0.2, 0.0)});
  return grid;
}

// The ParseError `read` throws, or a failure if it throws none.
template <typename Read>
ParseError ParseErrorOf(Read read) {
  try {
    read();
  } catch (const ParseError& e) {
    return e;
  }
  ADD_FAILURE() << "no ParseError";
  return ParseError("", 0, "", "");
}

const char kYaml[] = "image: map.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\n";

TEST(RosMap, WriteThenReadGivesTheOccupiedCells) {
  const OccupancyGrid grid = CircleGrid();
  const std::string dir = bcm::testing::TempDir();
  WriteRosMap(grid, dir + "/map.pgm", dir + "/map.yaml");
  const RosMap map = ReadRosMap(dir + "/map.yaml");
  ASSERT_EQ(map.width, grid.width());
  ASSERT_EQ(map.height, grid.height());
  EXPECT_NEAR(map.resolution_m, grid.resolution_m(), 1e-6);
  EXPECT_NEAR(map.origin_x_m, grid.origin_m().x(), 1e-6);
  EXPECT_NEAR(map.origin_y_m, grid.origin_m().y(), 1e-6);
  ASSERT_EQ(map.occupied.size(), static_cast<std::size_t>(grid.width()) * grid.height());
  std::size_t occupied = 0;
  for (int iy = 0; iy < grid.height(); ++iy) {
    for (int ix = 0; ix < grid.width(); ++ix) {
      const bool expected = grid.State(ix, iy) == CellState::kOccupied;
      EXPECT_EQ(map.occupied[static_cast<std::size_t>(iy) * map.width + ix], expected)
          << "cell " << ix << ", " << iy;
      occupied += expected ? 1 : 0;
    }
  }
  EXPECT_GT(occupied, 0u);
}

TEST(RosMap, ReadsAnAsciiPgmWithNegateAndComments) {
  // Top row first: the top row is the highest y (map row 1).
  bcm::testing::WriteTempFile("map.pgm", "P2\n# a comment\n3 2\n255\n0 255 0\n255 255 0\n");
  const std::string yaml = bcm::testing::WriteTempFile(
      "map.yaml", std::string(kYaml) + "negate: 1  # white is occupied\nother: ignored\n");
  const RosMap map = ReadRosMap(yaml);
  EXPECT_EQ(map.width, 3);
  EXPECT_EQ(map.height, 2);
  EXPECT_DOUBLE_EQ(map.resolution_m, 0.5);
  EXPECT_DOUBLE_EQ(map.origin_x_m, -1.0);
  EXPECT_DOUBLE_EQ(map.origin_y_m, 2.0);
  EXPECT_EQ(map.occupied, (std::vector<bool>{true, true, false, false, true, false}));
}

TEST(RosMap, MissingFilesAreInputErrors) {
  const std::string dir = bcm::testing::TempDir();
  EXPECT_THROW(ReadRosMap(dir + "/none.yaml"), InputError);
  const std::string yaml = bcm::testing::WriteTempFile("map.yaml", kYaml);  // no map.pgm
  EXPECT_THROW(ReadRosMap(yaml), InputError);
}

TEST(RosMap, BadKeysNameTheLineAndTheField) {
  const struct {
    std::string yaml, field;
    std::size_t line;
  } cases[] = {
      {"image: map.pgm\nresolution: -1\n", "resolution", 2},
      {"image: map.pgm\nresolution: abc\n", "resolution", 2},
      {"origin: [1, 2, 0.5]\n", "origin", 1},
      {"origin: [1, 2]\n", "origin", 1},
      {"origin: 1, 2, 0\n", "origin", 1},
      {std::string(kYaml) + "negate: 2\n", "negate", 4},
      {std::string(kYaml) + "occupied_thresh: 1.5\n", "occupied_thresh", 4},
      {"resolution: 0.5\norigin: [0, 0, 0]\n", "image", 0},
      {"image: map.pgm\norigin: [0, 0, 0]\n", "resolution", 0},
      {"image: map.pgm\nresolution: 0.5\n", "origin", 0},
  };
  for (const auto& c : cases) {
    const std::string path = bcm::testing::WriteTempFile("bad.yaml", c.yaml);
    const ParseError e = ParseErrorOf([&] { ReadRosMap(path); });
    EXPECT_EQ(e.path(), path) << c.yaml;
    EXPECT_EQ(e.field(), c.field) << c.yaml;
    EXPECT_EQ(e.line(), c.line) << c.yaml;
  }
}

TEST(RosMap, BadPgmsNameTheImageAndTheField) {
  const struct {
    std::string pgm, field;
  } cases[] = {
      {"P6\n1 1\n255\n\x01\x02\x03", "magic"},
      {"P5\n2 x\n255\n", "header"},
      {"P5\n2 2\n65535\n", "header"},
      {"P5\n0 2\n255\n", "header"},
      {"P5\n2 2\n255\nabc", "pixels"},
      {"P2\n2 1\n255\n7\n", "pixels"},
  };
  const std::string yaml = bcm::testing::WriteTempFile("map.yaml", kYaml);
  for (const auto& c : cases) {
    const std::string pgm = bcm::testing::WriteTempFile("map.pgm", c.pgm);
    const ParseError e = ParseErrorOf([&] { ReadRosMap(yaml); });
    EXPECT_EQ(e.path(), pgm) << c.pgm;
    EXPECT_EQ(e.field(), c.field) << c.pgm;
  }
}

// The pair is written through temporaries renamed over the old files: an
// older, larger map is replaced whole and no temporary stays behind.
TEST(RosMap, WriteReplacesAnOldMapWholeAndLeavesNoTemporary) {
  const std::string dir = bcm::testing::TempDir() + "/ros_map_replace";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/map.pgm") << std::string(100000, 'x');
  const OccupancyGrid grid = CircleGrid();
  WriteRosMap(grid, dir + "/map.pgm", dir + "/map.yaml");
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"map.pgm", "map.yaml"}));
  EXPECT_LT(std::filesystem::file_size(dir + "/map.pgm"), 100000u);
  EXPECT_EQ(ReadRosMap(dir + "/map.yaml").width, grid.width());
  EXPECT_THROW(WriteRosMap(grid, dir + "/missing/map.pgm", dir + "/missing/map.yaml"), IoError);
}

TEST(RosMap, WriteRefusesAnEmptyGrid) {
  const std::string dir = bcm::testing::TempDir();
  EXPECT_THROW(WriteRosMap(OccupancyGrid(), dir + "/e.pgm", dir + "/e.yaml"), InputError);
}

}  // namespace
}  // namespace bcm::estimation

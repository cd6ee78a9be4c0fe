// The ROS map_server files of an occupancy map: a YAML file with image,
// resolution, origin, negate, occupied_thresh, free_thresh, and a PGM image
// whose top row is the highest y. `bcm slam` and `bcm smooth` write them
// from an OccupancyGrid (occupancy_grid.h); `bcm map render` reads them
// back as the background of the cognitive map's figures.
//
//   WriteRosMap(grid, "out/map.pgm", "out/map.yaml");
//   const RosMap map = ReadRosMap("out/map.yaml");
//   bool wall = map.occupied[iy * map.width + ix];
#ifndef BCM_ESTIMATION_SLAM_ROS_MAP_H_
#define BCM_ESTIMATION_SLAM_ROS_MAP_H_

#include <string>
#include <vector>

#include "bcm/estimation/slam/occupancy_grid.h"

namespace bcm::estimation {

// Writes the ROS map_server format: `pgm_path` a binary P5 image, top row
// the largest y, occupied 0, free 254, unknown 205 (as map_saver writes);
// `yaml_path` with image (the pgm's file name), resolution, origin
// [x, y, 0.0], negate 0, occupied_thresh and free_thresh. Throws InputError
// for an empty grid, IoError if a file cannot be written.
void WriteRosMap(const OccupancyGrid& grid,
                 const std::string& pgm_path,
                 const std::string& yaml_path);

// An occupancy map as map_server reads it: occupied or not per cell. Cell
// (ix, iy) is occupied[iy * width + ix], iy = 0 the lowest y (the image's
// bottom row); its lower-left corner is at origin + (ix, iy) * resolution_m.
struct RosMap {
  double origin_x_m = 0.0, origin_y_m = 0.0;  // m
  double resolution_m = 0.05;                 // m per cell, > 0
  int width = 0, height = 0;                  // cells along x and y
  std::vector<bool> occupied;
};

// Reads the pair WriteRosMap writes, or map_server's: the YAML's image
// (relative to the YAML's folder unless absolute), resolution and origin
// are required, negate (0 or 1) and occupied_thresh (default 0.65) are
// read, other keys ignored; the image a binary (P5) or ASCII (P2) 8-bit PGM.
// Occupied: (max - v) / max > occupied_thresh (v inverted when negate is
// 1), as map_server reads it. Throws InputError if a file is missing,
// ParseError naming the file, line and field for a bad value (a rotated
// origin, a value out of range, a missing key, a bad or truncated PGM).
RosMap ReadRosMap(const std::string& yaml_path);

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_SLAM_ROS_MAP_H_

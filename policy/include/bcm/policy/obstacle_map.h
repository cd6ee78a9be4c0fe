// The static obstacles the policy plans around: a raster of occupied cells
// in the map frame, made from the SLAM occupancy grid (occupied cells, and
// optionally the unknown ones) or given directly. PolicyGeometry
// (geometry.h) turns it into FCL boxes and GridPlanner (grid_planner.h)
// into an inflated free space for A*.
//
//   auto obstacles = bcm::policy::ObstacleMap::FromOccupancyGrid(grid);
//   bcm::policy::ObstacleMap room(160, 120, 0.05, {0.0, 0.0});  // 8 m x 6 m, empty
//   room.MarkBox({0.0, 0.0}, {8.0, 0.1});                        // a wall
//   bool wall = room.Occupied(10, 0);
//
// Cell (ix, iy) covers [origin + ix * res, origin + (ix + 1) * res) in x and
// likewise in y (as estimation::OccupancyGrid): iy grows with map y.
// Outside the raster nothing is known; planners treat it as not traversable.
#ifndef BCM_POLICY_OBSTACLE_MAP_H_
#define BCM_POLICY_OBSTACLE_MAP_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/slam/occupancy_grid.h"

namespace bcm::policy {

class ObstacleMap {
 public:
  // A raster of width x height free cells. Throws InputError for a size < 1
  // (an empty map), more than 20000 x 20000 cells, a resolution not finite
  // and > 0, or a non-finite origin.
  ObstacleMap(int width, int height, double resolution_m, const Eigen::Vector2d& origin_m);
  // The same with the occupancy given, row-major (index iy * width + ix),
  // non-zero = occupied; InputError if its size is not width * height.
  ObstacleMap(int width,
              int height,
              double resolution_m,
              const Eigen::Vector2d& origin_m,
              std::vector<std::uint8_t> occupied);

  // Occupied cells of the grid are obstacles; with unknown_is_obstacle the
  // cells never observed are too (a conservative robot). InputError for an
  // empty grid (nothing built).
  static ObstacleMap FromOccupancyGrid(const estimation::OccupancyGrid& grid,
                                       bool unknown_is_obstacle = false);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution_m() const { return resolution_m_; }
  const Eigen::Vector2d& origin_m() const { return origin_m_; }
  // The upper-right corner of the raster.
  Eigen::Vector2d max_m() const;
  std::size_t occupied_cells() const { return occupied_cells_; }

  bool Contains(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width_ && iy < height_; }
  // The cell containing p_map; false (ix, iy untouched) outside the raster or non-finite.
  bool CellOf(const Eigen::Vector2d& p_map, int* ix, int* iy) const;
  Eigen::Vector2d CellCenter(int ix, int iy) const;
  // False outside the raster.
  bool Occupied(int ix, int iy) const;

  // Marks occupied every cell whose centre lies in the box [min, max]
  // (clipped to the raster). InputError for non-finite corners or min > max.
  void MarkBox(const Eigen::Vector2d& min_m, const Eigen::Vector2d& max_m);
  // Sets one cell; InputError outside the raster.
  void SetOccupied(int ix, int iy, bool occupied);

  // Row-major occupancy, 1 = occupied.
  const std::vector<std::uint8_t>& cells() const { return cells_; }

 private:
  int width_ = 0;
  int height_ = 0;
  double resolution_m_ = 0.05;
  Eigen::Vector2d origin_m_ = Eigen::Vector2d::Zero();
  std::vector<std::uint8_t> cells_;
  std::size_t occupied_cells_ = 0;
};

}  // namespace bcm::policy

#endif  // BCM_POLICY_OBSTACLE_MAP_H_

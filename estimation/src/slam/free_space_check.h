// The free-space check of a scan at a pose against an occupancy grid
// (private to estimation), shared by the relocaliser (its peaks against the
// whole map) and the laser-only keyframe placement of OnlineLaserSlam (the
// candidates against the keyframes near the guess).
#ifndef BCM_ESTIMATION_SLAM_FREE_SPACE_CHECK_H_
#define BCM_ESTIMATION_SLAM_FREE_SPACE_CHECK_H_

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/pose2.h"
#include "bcm/estimation/slam/occupancy_grid.h"

#include "slam/trace_line.h"

namespace bcm::estimation::internal {

// The cell holding p, also outside the grid.
inline std::pair<int, int> CellIndex(const OccupancyGrid& grid, const Eigen::Vector2d& p) {
  return {static_cast<int>(std::floor((p.x() - grid.origin_m().x()) / grid.resolution_m())),
          static_cast<int>(std::floor((p.y() - grid.origin_m().y()) / grid.resolution_m()))};
}

// Fractions of the scan points, in [0, 1]: see_through, the beams that
// cross a cell the grid saw occupied before `margin_m` of their end (the
// scan sees through a wall); unexpected, the points ending in a cell that
// the grid saw free, with its 8 neighbours (an obstacle where the grid's
// rays passed).
struct FreeSpace {
  double see_through = 0.0, unexpected = 0.0;
};

// The scan's points (in the laser frame) at T_world_scan against the grid.
inline FreeSpace CheckFreeSpace(const OccupancyGrid& grid,
                                const std::vector<Eigen::Vector2d>& points,
                                const Pose2& T_world_scan,
                                double margin_m) {
  const auto state = [&grid](int x, int y) {
    return grid.Contains(x, y) ? grid.State(x, y) : CellState::kUnknown;
  };
  const auto [ox, oy] = CellIndex(grid, T_world_scan.translation());
  std::size_t through = 0, unexpected = 0;
  for (const Eigen::Vector2d& p : points) {
    const double range = p.norm();
    if (range > margin_m) {
      const auto [ex, ey] = CellIndex(grid, T_world_scan * (p * ((range - margin_m) / range)));
      bool crossed = false;
      TraceLine(ox, oy, ex, ey, [&](int x, int y) {
        crossed = crossed || state(x, y) == CellState::kOccupied;
      });
      through += crossed ? 1 : 0;
    }
    const auto [qx, qy] = CellIndex(grid, T_world_scan * p);
    bool free = true;
    for (int dy = -1; dy <= 1 && free; ++dy) {
      for (int dx = -1; dx <= 1 && free; ++dx) free = state(qx + dx, qy + dy) == CellState::kFree;
    }
    unexpected += free ? 1 : 0;
  }
  const double n = static_cast<double>(std::max<std::size_t>(points.size(), 1));
  return {through / n, unexpected / n};
}

}  // namespace bcm::estimation::internal

#endif  // BCM_ESTIMATION_SLAM_FREE_SPACE_CHECK_H_

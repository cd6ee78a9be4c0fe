// The cells of a grid line (private to estimation): the occupancy grid's
// ray casting (occupancy_grid.cc) and the relocaliser's free-space check
// (relocalizer.cc) walk the same cells.
#ifndef BCM_ESTIMATION_SLAM_TRACE_LINE_H_
#define BCM_ESTIMATION_SLAM_TRACE_LINE_H_

#include <cstdlib>

namespace bcm::estimation::internal {

// Calls visit(ix, iy) for the cells on the line from (x0, y0) to (x1, y1),
// both ends included (Bresenham).
template <typename Visit>
void TraceLine(int x0, int y0, int x1, int y1, Visit visit) {
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  while (true) {
    visit(x0, y0);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
}

}  // namespace bcm::estimation::internal

#endif  // BCM_ESTIMATION_SLAM_TRACE_LINE_H_

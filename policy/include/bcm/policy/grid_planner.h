// Shortest collision-free paths for a round robot over an ObstacleMap: the
// free space is the set of cells whose centre is farther than
// inflation_radius_m from every occupied cell's square (the robot's
// circumscribed radius plus its clearance), searched by A* over the
// 8-connected cells (no corner cutting; octile heuristic, exact for the
// cell graph). PolicyGeometry (geometry.h) uses it to tell whether an
// approach pose is reachable; FCL and this grid agree on which cell centres
// a disc of that radius collides at (tests/policy/geometry_test.cc).
//
//   bcm::policy::GridPlanner::Options o;
//   o.inflation_radius_m = 0.4;
//   bcm::policy::GridPlanner planner(obstacles, o);
//   auto plan = planner.ShortestPath({1.0, 1.0}, {6.0, 4.0});
//   if (plan.found) follow(plan.path_m);  // cell centres, start and goal exact
#ifndef BCM_POLICY_GRID_PLANNER_H_
#define BCM_POLICY_GRID_PLANNER_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/policy/obstacle_map.h"

namespace bcm::policy {

struct PlanSummary {
  bool found = false;
  std::vector<Eigen::Vector2d> path_m;  // start, cell centres, goal (when found)
  double length_m = 0.0;                // polyline length of path_m
  std::size_t expanded = 0;             // cells taken from the open list
  std::string message;                  // why not found, or "path found"
  // "path found: 42 points, 5.31 m, 310 cells expanded".
  std::string BriefReport() const;
};

class GridPlanner {
 public:
  struct Options {
    // Cells within this distance of an obstacle are not traversable (m);
    // finite, >= 0 (the robot's circumscribed radius plus its clearance).
    double inflation_radius_m = 0.4;
    // Search budget: expansions before giving up; >= 1.
    std::size_t max_expansions = 4000000;
    bool IsValid(std::string* why) const;
  };

  // Throws std::invalid_argument for invalid options. Keeps a copy of the
  // inflated free space, not the map.
  GridPlanner(const ObstacleMap& map, const Options& options);

  const Options& options() const { return options_; }
  // True if p's cell is inside the raster and outside the inflated obstacles.
  bool IsFree(const Eigen::Vector2d& p_map) const;
  bool CellFree(int ix, int iy) const;

  // A* from start to goal. The start cell is allowed even if inflated (the
  // robot is already there); the goal cell must be free. Not found (with a
  // message) for a point outside the map, an inflated goal, no connection or
  // the budget exhausted. Throws InputError for non-finite points.
  [[nodiscard]] PlanSummary ShortestPath(const Eigen::Vector2d& start_m,
                                         const Eigen::Vector2d& goal_m) const;

 private:
  Options options_;
  int width_;
  int height_;
  double resolution_m_;
  Eigen::Vector2d origin_m_;
  std::vector<std::uint8_t> blocked_;  // row-major, 1 = within the inflation radius
};

}  // namespace bcm::policy

#endif  // BCM_POLICY_GRID_PLANNER_H_

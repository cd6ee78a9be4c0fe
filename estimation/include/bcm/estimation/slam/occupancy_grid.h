// Occupancy grid map (log-odds, ray casting) rebuilt from the optimised
// poses of the SLAM back end, and its PNG export (the ROS map_server files
// are in ros_map.h). It sits after LaserSlam (laser_slam.h):
// the graph gives T_world_scan, the grid turns the scans into the static map
// M of paper Eq. 14; LikelihoodField (likelihood_field.h) makes it a
// localisation model.
//
//   OccupancyGrid grid;  // 5 cm cells
//   OccupancyGridSummary s = grid.Build(scans, result.T_world_scan);
//   bcm::WritePng(RenderMap(grid), "out/map.png");
//
// Each beam with a return is traced from the sensor cell to the endpoint
// cell (Bresenham): every cell passed gets miss_log_odds, the endpoint cell
// hit_log_odds, each clamped to [min_log_odds, max_log_odds]. Returns at or
// beyond max_range_m are traced only to max_range_m, without a hit
// (counted as truncated); no-return beams (LaserScan::IsReturn false) are
// not traced (counted). A cell is occupied when its probability exceeds
// occupied_threshold, free below free_threshold, unknown otherwise (also
// the cells no ray touched).
//
// Cell (ix, iy) covers [origin + ix * res, origin + (ix + 1) * res) in x and
// likewise in y: iy grows with world y (row 0 is the bottom of the map).
#ifndef BCM_ESTIMATION_SLAM_OCCUPANCY_GRID_H_
#define BCM_ESTIMATION_SLAM_OCCUPANCY_GRID_H_

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/core/image.h"
#include "bcm/estimation/log/laser_scan.h"
#include "bcm/estimation/pose2.h"

namespace bcm::estimation {

enum class CellState { kUnknown, kFree, kOccupied };
const char* ToString(CellState state);
// Throws InputError for an unknown name ("unknown", "free", "occupied").
CellState CellStateFromString(const std::string& name);

struct OccupancyGridSummary {
  std::size_t scans = 0;
  std::size_t beams = 0;
  std::size_t hits = 0;       // beams traced to a hit
  std::size_t truncated = 0;  // returns at or beyond max_range_m: traced free, no hit
  std::size_t no_return = 0;  // not traced
  int width = 0;              // cells
  int height = 0;
  std::size_t occupied_cells = 0;
  std::size_t free_cells = 0;
  // "910 scans, 163800 beams: 150000 hits, ...; 800 x 700 cells".
  std::string BriefReport() const;
};

class OccupancyGrid {
 public:
  struct Options {
    // Cell size (m). > 0.
    double resolution_m = 0.05;
    // Log-odds added to the endpoint cell of a beam (> 0) and to each cell a
    // beam passes (< 0): p_hit 0.7, p_miss 0.4.
    double hit_log_odds = 0.85;
    double miss_log_odds = -0.4;
    // Clamping of the accumulated log-odds. min < 0 < max.
    double min_log_odds = -2.0;
    double max_log_odds = 3.5;
    // Probability thresholds for CellState and the exports; the ROS yaml
    // carries them. 0 < free_threshold < occupied_threshold < 1.
    double occupied_threshold = 0.65;
    double free_threshold = 0.196;
    // Returns at or beyond this are traced free up to it, without a hit (m). > 0.
    double max_range_m = 30.0;
    // Border of unknown cells around the traced area (m). >= 0.
    double margin_m = 1.0;

    bool IsValid(std::string* why) const;
  };

  OccupancyGrid();
  // Throws std::invalid_argument if the options are invalid.
  explicit OccupancyGrid(Options options);

  // Replaces the grid with the map of `scans` at `T_world_scan` (the scan
  // frame's pose in the world, one per scan). Throws InputError, with the
  // grid unchanged, for mismatched sizes, no scans, an invalid scan
  // (ValidateScan) or a non-finite pose (naming the index), or a map larger
  // than 20000 x 20000 cells.
  OccupancyGridSummary Build(const std::vector<LaserScan>& scans,
                             const std::vector<Pose2>& T_world_scan);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution_m() const { return options_.resolution_m; }
  // World position of the lower-left corner of cell (0, 0) (m).
  const Eigen::Vector2d& origin_m() const { return origin_m_; }
  bool empty() const { return width_ == 0; }

  // The cell containing p_world; false if outside the grid.
  bool CellOf(const Eigen::Vector2d& p_world, int* ix, int* iy) const;
  Eigen::Vector2d CellCenter(int ix, int iy) const;
  bool Contains(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width_ && iy < height_; }
  // Throw InputError outside the grid.
  double LogOdds(int ix, int iy) const;
  double Probability(int ix, int iy) const;
  CellState State(int ix, int iy) const;
  // kUnknown outside the grid.
  CellState StateAt(const Eigen::Vector2d& p_world) const;

  const Options& options() const { return options_; }

 private:
  Options options_;
  int width_ = 0;
  int height_ = 0;
  Eigen::Vector2d origin_m_ = Eigen::Vector2d::Zero();
  std::vector<float> log_odds_;  // row-major, row iy = 0 at the bottom
};

// The grid as an image, one pixel per cell, top row the largest y: occupied
// black, free white, unknown grey; with `trajectory`, the poses drawn as a
// blue polyline. Throws InputError for an empty grid.
Image RenderMap(const OccupancyGrid& grid, const std::vector<Pose2>& trajectory = {});

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_SLAM_OCCUPANCY_GRID_H_

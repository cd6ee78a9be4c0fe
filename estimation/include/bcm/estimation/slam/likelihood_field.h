// Likelihood field of an occupancy grid (Thrun et al., Probabilistic
// Robotics, 6.4): for localisation against the map that OccupancyGrid
// (occupancy_grid.h) rebuilt from the SLAM poses. Each cell holds the
// distance d to the nearest occupied cell (exact Euclidean distance
// transform, Felzenszwalb & Huttenlocher 2012) and the field value
// exp(-d^2 / 2 sigma^2) in [0, 1], read bilinearly between cell centres.
//
//   LikelihoodField field(grid);
//   double score = 0.0;
//   for (const auto& p : scan_points) score += field.Value(T_world_scan * p);
#ifndef BCM_ESTIMATION_SLAM_LIKELIHOOD_FIELD_H_
#define BCM_ESTIMATION_SLAM_LIKELIHOOD_FIELD_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/slam/occupancy_grid.h"

namespace bcm::estimation {

class LikelihoodField {
 public:
  struct Options {
    // Width of the field (m). > 0.
    double sigma_m = 0.1;
    // Distances are capped here (m); outside the grid a point is this far
    // from any obstacle. > 0.
    double max_distance_m = 2.0;

    bool IsValid(std::string* why) const;
  };

  // Throws std::invalid_argument for invalid options, InputError for an
  // empty grid.
  explicit LikelihoodField(const OccupancyGrid& grid);
  LikelihoodField(const OccupancyGrid& grid, Options options);

  // Distance from p_world to the nearest occupied cell centre (m), bilinear
  // between cell centres, capped at max_distance_m (also outside the grid
  // or when no cell is occupied).
  double DistanceM(const Eigen::Vector2d& p_world) const;
  // exp(-d^2 / 2 sigma^2), bilinear between cell centres; in [0, 1].
  double Value(const Eigen::Vector2d& p_world) const;

  int width() const { return width_; }
  int height() const { return height_; }
  const Options& options() const { return options_; }

 private:
  double Bilinear(const std::vector<float>& cells,
                  const Eigen::Vector2d& p_world,
                  double outside) const;

  Options options_;
  int width_ = 0;
  int height_ = 0;
  double resolution_m_ = 0.0;
  Eigen::Vector2d origin_m_ = Eigen::Vector2d::Zero();
  std::vector<float> distance_m_;  // row-major, row 0 at the bottom
  std::vector<float> value_;
};

}  // namespace bcm::estimation

#endif  // BCM_ESTIMATION_SLAM_LIKELIHOOD_FIELD_H_

// The correlative stage of ScanMatcher::Match (private to estimation): the
// likelihood field of the reference and the branch-and-bound search over a
// grid of poses around the guess (scan_matcher.h, stage 1), as
// Cartographer's real-time and fast correlative matchers.
//
//   const std::vector<Eigen::Vector2d> reference =
//       ReferenceWithinReach(reference_points, points, T_ref_scan_guess, options);
//   const LikelihoodGrid field = BuildLikelihoodGrid(reference, options.resolution_m,
//                                                    options.sigma_m);
//   const CorrelativeMatch best = CorrelativeSearch(field, points, T_ref_scan_guess, options);
#ifndef BCM_ESTIMATION_SLAM_CORRELATIVE_SEARCH_H_
#define BCM_ESTIMATION_SLAM_CORRELATIVE_SEARCH_H_

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/pose2.h"
#include "bcm/estimation/slam/scan_matcher.h"

namespace bcm::estimation::internal {

// A row-major grid over the plane; cell (ix, iy) holds the value at
// (origin_x + ix * resolution, origin_y + iy * resolution).
struct LikelihoodGrid {
  double origin_x = 0.0, origin_y = 0.0, resolution = 1.0;
  int width = 0, height = 0;
  std::vector<double> values;
  // 0 outside the grid.
  double At(int ix, int iy) const {
    if (ix < 0 || iy < 0 || ix >= width || iy >= height) return 0.0;
    return values[static_cast<std::size_t>(iy) * width + ix];
  }
};

// Each cell exp(-d^2 / 2 sigma^2), d the distance to the nearest reference
// point (the maximum over the points within 3 sigma), over the box of the
// reference grown by 4 sigma and 2 cells. `reference` is not empty.
LikelihoodGrid BuildLikelihoodGrid(const std::vector<Eigen::Vector2d>& reference,
                                   double resolution,
                                   double sigma);

// P(ix, iy) = max over a, b in [0, k) of F(ix + a, iy + b): an upper bound of
// the field over a k x k block of translations.
LikelihoodGrid SlidingMax(const LikelihoodGrid& f, int k);

// The reference points the scan can reach within the search window, in
// their order: the box of the scan at the guess and at both window angles,
// grown by the window, the field's reach (4 sigma), one cell, and the
// sagitta of the arcs between those angles. Exact: what is cut is farther
// than 4 sigma from every scan point of every searched pose.
std::vector<Eigen::Vector2d> ReferenceWithinReach(
    const std::vector<Eigen::Vector2d>& reference_points,
    const std::vector<Eigen::Vector2d>& points,
    const Pose2& T_ref_scan_guess,
    const ScanMatcher::Options& options);

struct CorrelativeMatch {
  Pose2 T_ref_scan;                   // the grid optimum
  double field_sum = 0.0;             // the summed field over the points there (no prior)
  std::size_t candidates_scored = 0;  // full-resolution poses scored
  std::size_t blocks_pruned = 0;      // coarse blocks cut by the bound
};

// The global optimum of the penalised grid score (the mean field value minus
// the prior toward the guess, ScanMatcher::Options) over angles
// guess.theta + j * angular_step_rad and translations guess.t + (ix, iy) *
// resolution_m within the window; ties go to the smaller motion from the
// guess. `points` is not empty.
CorrelativeMatch CorrelativeSearch(const LikelihoodGrid& field,
                                   const std::vector<Eigen::Vector2d>& points,
                                   const Pose2& T_ref_scan_guess,
                                   const ScanMatcher::Options& options);
// The same with the block bound given: `bound` is SlidingMax(field,
// options.coarse_factor) (a prepared reference computes it once).
CorrelativeMatch CorrelativeSearch(const LikelihoodGrid& field,
                                   const LikelihoodGrid& bound,
                                   const std::vector<Eigen::Vector2d>& points,
                                   const Pose2& T_ref_scan_guess,
                                   const ScanMatcher::Options& options);

}  // namespace bcm::estimation::internal

#endif  // BCM_ESTIMATION_SLAM_CORRELATIVE_SEARCH_H_

// The Ceres stage of ScanMatcher::Match (private to estimation): least
// squares on 1 - F(T p_i) over the scan points, F the likelihood field
// interpolated bicubically, from the correlative optimum (scan_matcher.h,
// stage 2), as Cartographer's ceres_scan_matcher_2d.
//
//   ScanRefinement refinement(field, points);
//   const RefinedMatch r = refinement.Refine(correlative.T_ref_scan, options);
//   const double cost = refinement.Cost(r.pose);  // for the covariance
#ifndef BCM_ESTIMATION_SLAM_SCAN_REFINEMENT_H_
#define BCM_ESTIMATION_SLAM_SCAN_REFINEMENT_H_

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <ceres/ceres.h>
#include <ceres/cubic_interpolation.h>

#include "bcm/estimation/pose2.h"
#include "bcm/estimation/slam/scan_matcher.h"

#include "slam/correlative_search.h"

namespace bcm::estimation::internal {

struct RefinedMatch {
  Pose2 T_ref_scan;  // the refined pose, or the start if the refinement was refused
  // The parameter values of T_ref_scan (theta as the solver left it, not
  // wrapped): the point the covariance is taken at.
  std::array<double, 3> pose = {0.0, 0.0, 0.0};
  double score = 0.0;  // mean bicubic field value at T_ref_scan
  int iterations = 0;
  bool converged = false;
  std::string message;  // "refined", or why the start was kept
};

class ScanRefinement {
 public:
  // `field` and `points` (scan frame, not empty) must outlive the object.
  ScanRefinement(const LikelihoodGrid& field, const std::vector<Eigen::Vector2d>& points);
  ScanRefinement(const ScanRefinement&) = delete;
  ScanRefinement& operator=(const ScanRefinement&) = delete;

  // Solves from `start` (at most options.max_refine_iterations). The
  // refinement must stay within the search cell it started from (2 cells,
  // 2 angular steps) and not lose score; otherwise the start is the answer.
  RefinedMatch Refine(const Pose2& start, const ScanMatcher::Options& options);

  // The cost 1/2 sum (1 - F(T p_i))^2 at pose (x, y, theta), as Ceres
  // evaluates it.
  double Cost(const std::array<double, 3>& pose);
  // The same, with its gradient in (x, y, theta) (the residuals' Jacobian
  // as the solver uses it).
  double Cost(const std::array<double, 3>& pose, std::array<double, 3>* gradient);

  // Mean of the bicubic field over the transformed points: the score the
  // refinement and the grid optimum are compared by (the grid score itself
  // is quantised to cells).
  double MeanScore(const Pose2& T_ref_scan) const;

 private:
  using Interpolator = ceres::BiCubicInterpolator<ceres::Grid2D<double, 1>>;

  const LikelihoodGrid& field_;
  const std::vector<Eigen::Vector2d>& points_;
  const ceres::Grid2D<double, 1> grid_;
  const Interpolator interpolator_;
  double pose_[3] = {0.0, 0.0, 0.0};  // the problem's parameter block
  ceres::Problem problem_;
};

}  // namespace bcm::estimation::internal

#endif  // BCM_ESTIMATION_SLAM_SCAN_REFINEMENT_H_

// The covariance stage of ScanMatcher::Match (private to estimation): the
// covariance of (x, y, theta) of the final pose, by ScanCovariance
// (scan_matcher.h). Each direction's variance is capped at max_variance: a
// direction the scan does not constrain (along a corridor) gets the cap, the
// others keep their values.
//
//   const MatchCovariance c = CostHessianCovariance(cost, r.pose, sigma_m, step_rad, n, 1e6);
//   if (c.computed) summary.covariance = c.covariance;
#ifndef BCM_ESTIMATION_SLAM_MATCH_COVARIANCE_H_
#define BCM_ESTIMATION_SLAM_MATCH_COVARIANCE_H_

#include <array>
#include <cstddef>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "bcm/estimation/pose2.h"

namespace bcm::estimation::internal {

struct MatchCovariance {
  bool computed = false;  // false: not computable, the caller keeps its default
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  // Every direction came from a positive curvature (none capped).
  bool from_hessian = false;
};

// ScanCovariance::kPointToLine: the point-to-line information of `points`
// (scan frame) at T_ref_scan against the lines of `reference` (reference
// frame) within 3 sigma.
MatchCovariance PointToLineCovariance(const std::vector<Eigen::Vector2d>& reference,
                                      const std::vector<Eigen::Vector2d>& points,
                                      const Pose2& T_ref_scan,
                                      double sigma,
                                      double resolution,
                                      double max_variance);

// ScanCovariance::kCostHessian: the Laplace approximation sigma^2 H^-1 of
// cost(x, y, theta) = 1/2 sum (1 - F)^2 over n points at `pose`, H its full
// Hessian by central differences of steps (sigma, sigma, 2 angular_step_rad).
MatchCovariance CostHessianCovariance(
    const std::function<double(const std::array<double, 3>&)>& cost,
    const std::array<double, 3>& pose,
    double sigma,
    double angular_step_rad,
    std::size_t n,
    double max_variance);

}  // namespace bcm::estimation::internal

#endif  // BCM_ESTIMATION_SLAM_MATCH_COVARIANCE_H_

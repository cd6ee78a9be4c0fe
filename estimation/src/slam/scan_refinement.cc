#include "slam/scan_refinement.h"

#include <cmath>
#include <cstddef>

namespace bcm::estimation::internal {
namespace {

// r_i = 1 - F(T_ref_scan * p_i) for every scan point: zero where the point
// lies on the reference. One block for all points, so that the rotation is
// evaluated once per evaluation, not once per point.
struct FieldResidual {
  const ceres::BiCubicInterpolator<ceres::Grid2D<double, 1>>* field;
  const std::vector<Eigen::Vector2d>* points;
  double origin_x, origin_y, inv_resolution;
  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(pose[2]), s = sin(pose[2]);
    for (std::size_t i = 0; i < points->size(); ++i) {
      const double px = (*points)[i].x(), py = (*points)[i].y();
      const T x = c * px - s * py + pose[0];
      const T y = s * px + c * py + pose[1];
      T value;
      field->Evaluate((y - origin_y) * inv_resolution, (x - origin_x) * inv_resolution, &value);
      residual[i] = 1.0 - value;
    }
    return true;
  }
};

}  // namespace

ScanRefinement::ScanRefinement(const LikelihoodGrid& field,
                               const std::vector<Eigen::Vector2d>& points)
    : field_(field),
      points_(points),
      grid_(field.values.data(), 0, field.height, 0, field.width),
      interpolator_(grid_) {
  problem_.AddResidualBlock(
      new ceres::AutoDiffCostFunction<FieldResidual, ceres::DYNAMIC, 3>(
          new FieldResidual{
              &interpolator_, &points_, field.origin_x, field.origin_y, 1.0 / field.resolution},
          static_cast<int>(points.size())),
      nullptr,
      pose_);
}

RefinedMatch ScanRefinement::Refine(const Pose2& start, const ScanMatcher::Options& options) {
  pose_[0] = start.x();
  pose_[1] = start.y();
  pose_[2] = start.theta();
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_refine_iterations;
  so.logging_type = ceres::SILENT;
  so.num_threads = 1;
  ceres::Solver::Summary cs;
  ceres::Solve(so, &problem_, &cs);
  RefinedMatch r;
  r.iterations = static_cast<int>(cs.iterations.size()) - 1;
  r.converged = cs.termination_type == ceres::CONVERGENCE;
  const Pose2 refined(pose_[0], pose_[1], pose_[2]);
  const double refined_score = MeanScore(refined);
  const double start_score = MeanScore(start);
  const bool stayed =
      (refined.translation() - start.translation()).norm() <= 2.0 * options.resolution_m &&
      std::abs(WrapAngle(refined.theta() - start.theta())) <= 2.0 * options.angular_step_rad;
  if (cs.IsSolutionUsable() && stayed && refined_score >= start_score - 1e-9) {
    r.T_ref_scan = refined;
    r.pose = {pose_[0], pose_[1], pose_[2]};
    r.score = refined_score;
    r.message = "refined";
  } else {
    r.T_ref_scan = start;
    r.pose = {start.x(), start.y(), start.theta()};
    r.score = start_score;
    r.message = stayed ? "refinement lost score; kept the grid optimum"
                       : "refinement left the search cell; kept the grid optimum";
  }
  return r;
}

double ScanRefinement::Cost(const std::array<double, 3>& pose) {
  pose_[0] = pose[0];
  pose_[1] = pose[1];
  pose_[2] = pose[2];
  double cost = 0.0;
  problem_.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
  return cost;
}

double ScanRefinement::MeanScore(const Pose2& T_ref_scan) const {
  double sum = 0.0;
  for (const auto& p : points_) {
    const Eigen::Vector2d q = T_ref_scan * p;
    double v = 0.0;
    interpolator_.Evaluate((q.y() - field_.origin_y) / field_.resolution,
                           (q.x() - field_.origin_x) / field_.resolution,
                           &v);
    sum += v;
  }
  return sum / points_.size();
}

}  // namespace bcm::estimation::internal

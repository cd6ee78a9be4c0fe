#include "slam/scan_refinement.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace bcm::estimation::internal {
namespace {

// r_i = 1 - F(T_ref_scan * p_i) for every scan point: zero where the point
// lies on the reference. One block for all points, so that the rotation is
// evaluated once per evaluation, not once per point. The Jacobian is the
// field's bicubic gradient times d(T p_i) / d(x, y, theta), written out
// (automatic differentiation computes the same through Jets, at about
// twice the cost: the refinement is the largest part of the tour guide's
// SLAMMOT step).
class FieldResidual : public ceres::CostFunction {
 public:
  FieldResidual(const ceres::BiCubicInterpolator<ceres::Grid2D<double, 1>>* field,
                const std::vector<Eigen::Vector2d>* points,
                double origin_x,
                double origin_y,
                double inv_resolution)
      : field_(field),
        points_(points),
        origin_x_(origin_x),
        origin_y_(origin_y),
        inv_resolution_(inv_resolution) {
    set_num_residuals(static_cast<int>(points->size()));
    mutable_parameter_block_sizes()->push_back(3);
  }

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    const double* pose = parameters[0];
    const double c = std::cos(pose[2]), s = std::sin(pose[2]);
    double* J = jacobians != nullptr ? jacobians[0] : nullptr;
    for (std::size_t i = 0; i < points_->size(); ++i) {
      const double px = (*points_)[i].x(), py = (*points_)[i].y();
      const double x = c * px - s * py + pose[0];
      const double y = s * px + c * py + pose[1];
      const double row = (y - origin_y_) * inv_resolution_;
      const double col = (x - origin_x_) * inv_resolution_;
      double value = 0.0;
      if (J == nullptr) {
        field_->Evaluate(row, col, &value);
        residuals[i] = 1.0 - value;
        continue;
      }
      double d_row = 0.0, d_col = 0.0;
      field_->Evaluate(row, col, &value, &d_row, &d_col);
      residuals[i] = 1.0 - value;
      // dF/dx = d_col / res, dF/dy = d_row / res; d(x, y)/dtheta =
      // (-(s px + c py), c px - s py).
      const double fx = d_col * inv_resolution_, fy = d_row * inv_resolution_;
      double* Ji = J + 3 * i;
      Ji[0] = -fx;
      Ji[1] = -fy;
      Ji[2] = -(fx * -(s * px + c * py) + fy * (c * px - s * py));
    }
    return true;
  }

 private:
  const ceres::BiCubicInterpolator<ceres::Grid2D<double, 1>>* field_;
  const std::vector<Eigen::Vector2d>* points_;
  double origin_x_, origin_y_, inv_resolution_;
};

}  // namespace

ScanRefinement::ScanRefinement(const LikelihoodGrid& field,
                               const std::vector<Eigen::Vector2d>& points)
    : field_(field),
      points_(points),
      grid_(field.values.data(), 0, field.height, 0, field.width),
      interpolator_(grid_) {
  problem_.AddResidualBlock(
      new FieldResidual(
          &interpolator_, &points_, field.origin_x, field.origin_y, 1.0 / field.resolution),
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

double ScanRefinement::Cost(const std::array<double, 3>& pose, std::array<double, 3>* gradient) {
  pose_[0] = pose[0];
  pose_[1] = pose[1];
  pose_[2] = pose[2];
  double cost = 0.0;
  std::vector<double> g;
  problem_.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, &g, nullptr);
  std::copy(g.begin(), g.end(), gradient->begin());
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

// The covariance stage of the scan matcher (estimation/src/slam/
// match_covariance.h): the point-to-line form leaves a corridor's axis at
// the cap and constrains a room; the cost Hessian form gives sigma^2 A^-1
// for a quadratic cost 1/2 x^T A x + c0 and caps a flat direction.
#include "slam/match_covariance.h"

#include <array>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace bcm::estimation::internal {
namespace {

constexpr double kCap = 1e6;

// Points every 2 cm on the segment from a to b.
void AddWall(const Eigen::Vector2d& a,
             const Eigen::Vector2d& b,
             std::vector<Eigen::Vector2d>* out) {
  const int n = static_cast<int>(std::ceil((b - a).norm() / 0.02));
  for (int i = 0; i <= n; ++i) out->push_back(a + (b - a) * (static_cast<double>(i) / n));
}

TEST(PointToLineCovariance, CapsTheCorridorAxisOnly) {
  std::vector<Eigen::Vector2d> corridor;
  AddWall({-5.0, -1.0}, {5.0, -1.0}, &corridor);
  AddWall({-5.0, 1.0}, {5.0, 1.0}, &corridor);
  const MatchCovariance c = PointToLineCovariance(corridor, corridor, Pose2(), 0.05, 0.05, kCap);
  ASSERT_TRUE(c.computed);
  EXPECT_FALSE(c.from_hessian);
  EXPECT_NEAR(c.covariance(0, 0), kCap, 1e-6 * kCap);
  EXPECT_LT(c.covariance(1, 1), 1e-4);
  EXPECT_LT(c.covariance(2, 2), 1e-4);

  std::vector<Eigen::Vector2d> room = corridor;
  AddWall({-5.0, -1.0}, {-5.0, 1.0}, &room);
  AddWall({5.0, -1.0}, {5.0, 1.0}, &room);
  const MatchCovariance r = PointToLineCovariance(room, room, Pose2(), 0.05, 0.05, kCap);
  ASSERT_TRUE(r.computed);
  EXPECT_TRUE(r.from_hessian);
  EXPECT_LT(r.covariance.diagonal().maxCoeff(), 1e-3);
  EXPECT_LT((r.covariance - r.covariance.transpose()).norm(), 1e-15);
}

TEST(PointToLineCovariance, TooFewLinesIsNotComputed) {
  const std::vector<Eigen::Vector2d> points = {{0.0, 0.0}, {1.0, 1.0}, {2.0, 0.0}};
  EXPECT_FALSE(PointToLineCovariance(points, points, Pose2(), 0.05, 0.05, kCap).computed);
}

TEST(CostHessianCovariance, IsSigmaSquaredTimesTheInverseHessian) {
  Eigen::Matrix3d A;
  A << 4.0, 1.0, 0.0, 1.0, 9.0, 0.5, 0.0, 0.5, 16.0;
  const double c0 = 5.0;
  const std::size_t n = 13;  // sigma^2 = 2 c0 / (n - 3) = 1
  const std::array<double, 3> at = {0.1, -0.2, 0.3};
  auto cost = [&](const std::array<double, 3>& x) {
    const Eigen::Vector3d d(x[0] - at[0], x[1] - at[1], x[2] - at[2]);
    return 0.5 * d.dot(A * d) + c0;
  };
  const MatchCovariance c = CostHessianCovariance(cost, at, 0.05, 0.01, n, kCap);
  ASSERT_TRUE(c.computed);
  EXPECT_TRUE(c.from_hessian);
  EXPECT_LT((c.covariance - A.inverse()).norm(), 1e-6) << c.covariance;

  // No curvature in x: that direction gets the cap.
  A.row(0).setZero();
  A.col(0).setZero();
  const MatchCovariance flat = CostHessianCovariance(cost, at, 0.05, 0.01, n, kCap);
  ASSERT_TRUE(flat.computed);
  EXPECT_FALSE(flat.from_hessian);
  EXPECT_NEAR(flat.covariance(0, 0), kCap, 1e-3 * kCap);
}

}  // namespace
}  // namespace bcm::estimation::internal

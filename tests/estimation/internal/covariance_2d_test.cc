// The 2x2 covariance symmetry rule (estimation/src/internal/covariance_2d.h)
// shared by ValidateDetection and the track manager.
#include "internal/covariance_2d.h"

#include <limits>

#include <Eigen/Core>
#include <gtest/gtest.h>

namespace bcm::estimation::internal {
namespace {

Eigen::Matrix2d Matrix(double xx, double xy, double yx, double yy) {
  Eigen::Matrix2d m;
  m << xx, xy, yx, yy;
  return m;
}

TEST(IsSymmetric2x2, AcceptsExactAndRoundingLevelAsymmetry) {
  EXPECT_TRUE(IsSymmetric2x2(Matrix(0.04, 0.01, 0.01, 0.09)));
  EXPECT_TRUE(IsSymmetric2x2(Matrix(0.04, 0.01, 0.01 + 1e-10, 0.09)));
  // Relative above 1: 1e-9 of (1 + 1e6) allows an off-diagonal gap of 1e-3.
  EXPECT_TRUE(IsSymmetric2x2(Matrix(1e6, 5.0, 5.0 + 9e-4, 1e6)));
}

TEST(IsSymmetric2x2, RejectsAGapAboveTheTolerance) {
  EXPECT_FALSE(IsSymmetric2x2(Matrix(0.04, 0.01, 0.01 + 2e-9, 0.09)));
  EXPECT_FALSE(IsSymmetric2x2(Matrix(1e6, 5.0, 5.0 + 2e-3, 1e6)));
  EXPECT_FALSE(IsSymmetric2x2(Matrix(0.04, std::numeric_limits<double>::quiet_NaN(), 0.01, 0.09)));
}

TEST(IsSymmetric2x2, AgreesWithTheLargestEntryOfTheTransposedDifference) {
  // The detections' check was written as |C - C^T|_max <= 1e-9 (1 + |C|_max).
  for (double gap : {0.0, 1e-12, 5e-10, 1e-9, 1.5e-9, 1e-6}) {
    const Eigen::Matrix2d c = Matrix(0.3, -0.02, -0.02 + gap, 0.5);
    const bool by_matrix =
        !((c - c.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + c.cwiseAbs().maxCoeff()));
    EXPECT_EQ(IsSymmetric2x2(c), by_matrix) << "gap " << gap;
  }
}

}  // namespace
}  // namespace bcm::estimation::internal

#include "slam/scan_refinement.h"

#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "slam/correlative_search.h"

namespace bcm::estimation::internal {
namespace {

// An L of reference points and a scan of them moved a little: the written-out
// Jacobian of the refinement's residuals against central differences of its
// cost, at poses off the optimum (where the gradient is not zero).
TEST(ScanRefinement, TheGradientIsTheCostsDerivative) {
  std::vector<Eigen::Vector2d> reference, scan;
  for (int i = 0; i < 60; ++i) {
    reference.emplace_back(0.05 * i, 0.0);
    reference.emplace_back(0.0, 0.05 * i);
    reference.emplace_back(3.0, 0.04 * i);
  }
  for (int i = 3; i < 55; i += 2) {
    scan.emplace_back(0.05 * i - 1.0, -0.5);
    scan.emplace_back(-1.0, 0.05 * i - 0.5);
  }
  const LikelihoodGrid field = BuildLikelihoodGrid(reference, 0.05, 0.1);
  ScanRefinement refinement(field, scan);
  for (const std::array<double, 3>& pose : {std::array<double, 3>{1.03, 0.48, 0.02},
                                            std::array<double, 3>{0.95, 0.55, -0.05},
                                            std::array<double, 3>{1.1, 0.4, 0.1}}) {
    std::array<double, 3> gradient{};
    const double cost = refinement.Cost(pose, &gradient);
    EXPECT_DOUBLE_EQ(cost, refinement.Cost(pose));
    double norm = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-6;
      std::array<double, 3> plus = pose, minus = pose;
      plus[k] += h;
      minus[k] -= h;
      const double numeric = (refinement.Cost(plus) - refinement.Cost(minus)) / (2 * h);
      EXPECT_NEAR(gradient[k], numeric, 1e-5 * (1.0 + std::abs(numeric))) << k;
      norm += gradient[k] * gradient[k];
    }
    EXPECT_GT(norm, 1e-4);  // off the optimum: a gradient to check
  }
}

}  // namespace
}  // namespace bcm::estimation::internal

// The built-in window solver (estimation/src/internal/normal_equations.h): the
// linearisation against finite differences of the cost (robust losses with
// and without curvature, a manifold block), Levenberg-Marquardt on a problem
// whose Gauss-Newton step overshoots (steps rejected, damping raised, the
// minimum reached), and the trailing covariances against the dense inverse.
#include "internal/normal_equations.h"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "internal/se2_ceres.h"

namespace bcm::estimation::internal {
namespace {

// r = (x0^3 - 1, x0 x1 - 2, sin(x1) + x2): a small nonlinear factor on a
// 3-vector (or on an SE(2) pose's ambient values).
class CubicFactor final : public ceres::SizedCostFunction<3, 3> {
 public:
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    const double* x = p[0];
    r[0] = x[0] * x[0] * x[0] - 1.0;
    r[1] = x[0] * x[1] - 2.0;
    r[2] = std::sin(x[1]) + x[2];
    if (J != nullptr && J[0] != nullptr) {
      const double j[9] = {3 * x[0] * x[0], 0, 0, x[1], x[0], 0, 0, std::cos(x[1]), 1};
      for (int i = 0; i < 9; ++i) J[0][i] = j[i];
    }
    return true;
  }
};

// r = A x + b on two 2-vectors (a linear coupling).
class LinearFactor final : public ceres::SizedCostFunction<2, 2, 2> {
 public:
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    r[0] = 2.0 * p[0][0] - p[1][0] + 0.5 * p[1][1] - 1.0;
    r[1] = p[0][1] + 3.0 * p[1][1] + 0.2;
    if (J != nullptr) {
      if (J[0] != nullptr) {
        const double j[4] = {2, 0, 0, 1};
        for (int i = 0; i < 4; ++i) J[0][i] = j[i];
      }
      if (J[1] != nullptr) {
        const double j[4] = {-1, 0.5, 0, 3};
        for (int i = 0; i < 4; ++i) J[1][i] = j[i];
      }
    }
    return true;
  }
};

// r = x - target on a 2-vector.
class PriorFactor final : public ceres::SizedCostFunction<2, 2> {
 public:
  explicit PriorFactor(Eigen::Vector2d target) : target_(std::move(target)) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    r[0] = p[0][0] - target_.x();
    r[1] = p[0][1] - target_.y();
    if (J != nullptr && J[0] != nullptr) {
      J[0][0] = J[0][3] = 1.0;
      J[0][1] = J[0][2] = 0.0;
    }
    return true;
  }

 private:
  Eigen::Vector2d target_;
};

// A cubic factor on an SE(2) pose (with a robust loss), and linear factors
// on two 2-vectors.
struct Problem {
  Se2Manifold se2;
  CubicFactor cubic;
  LinearFactor linear;
  PriorFactor prior{Eigen::Vector2d(0.3, -0.4)};
  std::unique_ptr<ceres::LossFunction> loss;
  double pose[3] = {0.4, 1.5, 0.2};
  double a[2] = {0.1, 0.2};
  double b[2] = {-0.3, 0.7};
  std::vector<FactorRef> factors;

  explicit Problem(ceres::LossFunction* l) : loss(l) {
    const BlockRef P{pose, 3, &se2}, A{a, 2, nullptr}, B{b, 2, nullptr};
    factors.push_back({&cubic, loss.get(), {P}});
    factors.push_back({&linear, nullptr, {A, B}});
    factors.push_back({&prior, nullptr, {A}});
  }
  std::vector<BlockRef> Blocks() const {
    return {factors[0].blocks[0], factors[1].blocks[0], factors[1].blocks[1]};
  }
};

// The gradient of the cost by central differences in each block's tangent
// space, in the solver's ordering (found by perturbing one coordinate).
TEST(NormalEquations, GradientAndCurvatureMatchFiniteDifferences) {
  for (const int which : {0, 1, 2}) {
    SCOPED_TRACE(which == 0 ? "no loss" : which == 1 ? "Huber" : "Cauchy");
    // The cubic residual is about 2.2 here: Huber 0.5 and Cauchy 1.0 act.
    Problem p(which == 0   ? nullptr
              : which == 1 ? static_cast<ceres::LossFunction*>(new ceres::HuberLoss(0.5))
                           : new ceres::CauchyLoss(1.0));
    NormalEquations ne;
    std::string why;
    ASSERT_TRUE(ne.SetStructure(p.factors, {p.Blocks()[0]}, &why)) << why;
    ASSERT_TRUE(ne.Linearize(&why)) << why;
    ASSERT_EQ(ne.tangent_size(), 7);
    double cost0 = 0.0;
    ASSERT_TRUE(ne.EvaluateCost(&cost0));
    EXPECT_NEAR(cost0, ne.cost(), 1e-12);
    const Eigen::VectorXd g = ne.gradient();
    const double h = 1e-6;
    for (int i = 0; i < 7; ++i) {
      Eigen::VectorXd dx = Eigen::VectorXd::Zero(7);
      dx[i] = h;
      ne.SaveValues();
      ASSERT_TRUE(ne.Plus(dx));
      double up = 0.0, down = 0.0;
      ASSERT_TRUE(ne.EvaluateCost(&up));
      ne.RestoreValues();
      ASSERT_TRUE(ne.Plus(-dx));
      ASSERT_TRUE(ne.EvaluateCost(&down));
      ne.RestoreValues();
      EXPECT_NEAR((up - down) / (2 * h), g[i], 1e-5 * (1.0 + std::abs(g[i]))) << "coordinate " << i;
    }
    // The quadratic model predicts a small step's decrease to second order
    // only for plain least squares; with a loss its curvature is Ceres'
    // corrected Gauss-Newton one, but the first-order term is exact.
    Eigen::VectorXd dx = -1e-4 * g;
    ne.SaveValues();
    ASSERT_TRUE(ne.Plus(dx));
    double moved = 0.0;
    ASSERT_TRUE(ne.EvaluateCost(&moved));
    ne.RestoreValues();
    EXPECT_NEAR(cost0 - moved, ne.ModelDecrease(dx), 1e-3 * std::abs(cost0 - moved));
  }
}

// Gauss-Newton from x0 = 0.1 on r = x^3 - 1 jumps to x = 33.4 (cost 1.9e7):
// the step is rejected, the damping raised until steps decrease the cost,
// and the minimum x = 1 is reached.
TEST(NormalEquations, LevenbergMarquardtRejectsOvershootingStepsAndConverges) {
  // Only the cubic factor, on a Euclidean 3-vector.
  CubicFactor cubic;
  double x[3] = {0.1, 1.0, 0.0};
  std::vector<FactorRef> factors{{&cubic, nullptr, {BlockRef{x, 3, nullptr}}}};
  NormalEquations ne;
  std::string why;
  ASSERT_TRUE(ne.SetStructure(factors, {}, &why)) << why;
  LmOptions o;
  o.max_iterations = 200;
  o.function_tolerance = 1e-16;
  o.initial_radius = 1e8;
  LmResult result;
  MinimizeLm(&ne, o, &result);
  EXPECT_FALSE(result.failed) << result.message;
  EXPECT_TRUE(result.converged) << result.message;
  EXPECT_LT(result.successful, result.iterations) << "no step was rejected";
  EXPECT_NEAR(x[0], 1.0, 1e-6);
  EXPECT_NEAR(x[1], 2.0, 1e-6);
  EXPECT_NEAR(x[2], -std::sin(2.0), 1e-6);
  EXPECT_LT(result.final_cost, 1e-12);
  EXPECT_GT(result.initial_cost, result.final_cost);
}

// With damping 0 the trailing block of the factor gives the marginal
// covariances: equal to the blocks of the dense inverse of H.
TEST(NormalEquations, TrailingCovariancesEqualTheDenseInverse) {
  Problem p(nullptr);
  const std::vector<BlockRef> blocks = p.Blocks();
  NormalEquations ne;
  std::string why;
  std::vector<Eigen::MatrixXd> covariances;
  EXPECT_FALSE(ne.TrailingCovariances(&covariances, &why));  // no structure yet
  // Wanted: b then the pose (ordered last, in that order); a first.
  ASSERT_TRUE(ne.SetStructure(p.factors, {blocks[2], blocks[0]}, &why)) << why;
  EXPECT_FALSE(ne.TrailingCovariances(&covariances, &why)) << "before any factorisation";
  ASSERT_TRUE(ne.Linearize(&why)) << why;
  ASSERT_TRUE(ne.Factorize(0.0));
  EXPECT_EQ(ne.factored_damping(), 0.0);
  ASSERT_TRUE(ne.TrailingCovariances(&covariances, &why)) << why;
  ASSERT_EQ(covariances.size(), 2u);
  // The dense H from the solver's own linear solves: H^-1 = Solve(I).
  const int n = ne.tangent_size();
  Eigen::MatrixXd H_inv(n, n);
  for (int i = 0; i < n; ++i) H_inv.col(i) = ne.Solve(Eigen::VectorXd::Unit(n, i));
  // Ordering: a (2), then b (2), then the pose (3, tangent).
  EXPECT_LT((covariances[0] - H_inv.block(2, 2, 2, 2)).cwiseAbs().maxCoeff(), 1e-10);
  // The pose's covariance is lifted to the ambient space by PlusJacobian.
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> P;
  ASSERT_TRUE(p.se2.PlusJacobian(p.pose, P.data()));
  const Eigen::MatrixXd pose_cov = P * H_inv.block(4, 4, 3, 3) * P.transpose();
  EXPECT_LT((covariances[1] - pose_cov).cwiseAbs().maxCoeff(), 1e-10);
  // Every block wanted, and a single block wanted alone (CAMD's constraint
  // sets must lie in 0..n-1): the same marginals.
  ASSERT_TRUE(ne.SetStructure(p.factors, blocks, &why)) << why;
  ASSERT_TRUE(ne.Linearize(&why) && ne.Factorize(0.0)) << why;
  ASSERT_TRUE(ne.TrailingCovariances(&covariances, &why)) << why;
  ASSERT_EQ(covariances.size(), 3u);
  EXPECT_LT((covariances[2] - H_inv.block(2, 2, 2, 2)).cwiseAbs().maxCoeff(), 1e-10);
  double single[2] = {0.3, 0.1};
  PriorFactor lone(Eigen::Vector2d(1.0, 2.0));
  const std::vector<FactorRef> one{{&lone, nullptr, {BlockRef{single, 2, nullptr}}}};
  ASSERT_TRUE(ne.SetStructure(one, {one[0].blocks[0]}, &why)) << why;
  ASSERT_TRUE(ne.Linearize(&why) && ne.Factorize(0.0)) << why;
  ASSERT_TRUE(ne.TrailingCovariances(&covariances, &why)) << why;
  EXPECT_LT((covariances[0] - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  // Refusals: a wanted block in no factor, one wanted twice.
  double lonely[2] = {0, 0};
  EXPECT_FALSE(ne.SetStructure(p.factors, {BlockRef{lonely, 2, nullptr}}, &why));
  EXPECT_NE(why.find("in no factor"), std::string::npos) << why;
  EXPECT_FALSE(ne.SetStructure(p.factors, {blocks[1], blocks[1]}, &why));
  EXPECT_NE(why.find("twice"), std::string::npos) << why;
}

}  // namespace
}  // namespace bcm::estimation::internal

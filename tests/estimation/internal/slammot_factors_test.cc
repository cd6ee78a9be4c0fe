// The SLAMMOT factors and the marginalisation (private, estimation/src):
// every analytic Jacobian against central differences, the process noise
// whitening, and the Schur complement against closed-form Gaussian results.
#include "internal/slammot_factors.h"

#include <cmath>
#include <random>
#include <unordered_set>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/QR>
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include "internal/marginalization.h"
#include "internal/se2_ceres.h"

namespace bcm::estimation::internal {
namespace {

using RowMajorXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Compares the analytic Jacobians of `cost` at `blocks` (ambient) with
// central differences (step 1e-6); the largest absolute difference must be
// below 1e-6 (relative to max(1, |J|)).
void ExpectJacobiansMatchCentralDifferences(const ceres::CostFunction& cost,
                                            std::vector<Eigen::VectorXd> blocks) {
  const int m = cost.num_residuals();
  const std::vector<int32_t>& sizes = cost.parameter_block_sizes();
  ASSERT_EQ(sizes.size(), blocks.size());
  std::vector<const double*> params;
  for (const auto& b : blocks) params.push_back(b.data());
  std::vector<RowMajorXd> J;
  std::vector<double*> J_ptrs;
  for (int32_t s : sizes) J.emplace_back(m, s);
  for (auto& j : J) J_ptrs.push_back(j.data());
  Eigen::VectorXd r(m);
  ASSERT_TRUE(cost.Evaluate(params.data(), r.data(), J_ptrs.data()));
  const double h = 1e-6;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    RowMajorXd N(m, sizes[k]);
    for (int i = 0; i < sizes[k]; ++i) {
      std::vector<Eigen::VectorXd> plus = blocks, minus = blocks;
      plus[k][i] += h;
      minus[k][i] -= h;
      std::vector<const double*> pp, pm;
      for (const auto& b : plus) pp.push_back(b.data());
      for (const auto& b : minus) pm.push_back(b.data());
      Eigen::VectorXd rp(m), rm(m);
      ASSERT_TRUE(cost.Evaluate(pp.data(), rp.data(), nullptr));
      ASSERT_TRUE(cost.Evaluate(pm.data(), rm.data(), nullptr));
      N.col(i) = (rp - rm) / (2.0 * h);
    }
    const double scale = std::max(1.0, J[k].cwiseAbs().maxCoeff());
    EXPECT_LT((J[k] - N).cwiseAbs().maxCoeff(), 1e-6 * scale) << "block " << k << "\nanalytic\n"
                                                              << J[k] << "\nnumeric\n"
                                                              << N;
  }
}

Eigen::VectorXd Vec(std::initializer_list<double> v) {
  Eigen::VectorXd x(v.size());
  int i = 0;
  for (double d : v) x[i++] = d;
  return x;
}

TEST(WhiteNoiseAcceleration, WhiteningSquaresToTheInverseCovariance) {
  for (double dt : {0.01, 0.1, 1.0, 3.7}) {
    for (double q : {0.0025, 0.25, 4.0}) {
      const Eigen::Matrix4d Q = WhiteNoiseAccelerationCovariance(dt, q);
      const Eigen::Matrix4d W = WhiteNoiseAccelerationWhitening(dt, q);
      // W Q W^T = I  <=>  W^T W = Q^-1.
      EXPECT_LT((W * Q * W.transpose() - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-9)
          << "dt " << dt << " q " << q;
      EXPECT_NEAR(Q(0, 0), q * dt * dt * dt / 3.0, 1e-15);
      EXPECT_NEAR(Q(1, 3), q * dt * dt / 2.0, 1e-15);
      EXPECT_NEAR(Q(3, 3), q * dt, 1e-15);
      EXPECT_EQ(Q(0, 1), 0.0);
    }
  }
}

TEST(PersonMotionFactor, ResidualIsWhitenedConstantVelocityError) {
  const PersonMotionFactor f(0.5, 0.25);
  const Eigen::Vector4d x_i(1.0, 2.0, 0.4, -0.2), x_j(1.3, 1.8, 0.5, -0.1);
  const double* p[2] = {x_i.data(), x_j.data()};
  Eigen::Vector4d r;
  ASSERT_TRUE(f.Evaluate(p, r.data(), nullptr));
  const Eigen::Vector4d e = x_j - ConstantVelocityTransition(0.5) * x_i;
  EXPECT_NEAR(
      r.squaredNorm(), e.dot(WhiteNoiseAccelerationCovariance(0.5, 0.25).inverse() * e), 1e-9);
  // A state exactly on the constant-velocity prediction costs nothing.
  const Eigen::Vector4d x_pred = ConstantVelocityTransition(0.5) * x_i;
  const double* p0[2] = {x_i.data(), x_pred.data()};
  ASSERT_TRUE(f.Evaluate(p0, r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-12);
}

TEST(PersonMotionFactor, JacobiansMatchCentralDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (double dt : {0.05, 0.1, 2.0}) {
    const PersonMotionFactor f(dt, 0.3);
    for (int n = 0; n < 5; ++n) {
      ExpectJacobiansMatchCentralDifferences(
          f, {Vec({u(rng), u(rng), u(rng), u(rng)}), Vec({u(rng), u(rng), u(rng), u(rng)})});
    }
  }
}

TEST(PersonObservationFactor, ResidualIsThePersonInTheBaseFrameMinusZ) {
  const Eigen::Matrix2d C = (Eigen::Matrix2d() << 0.04, 0.01, 0.01, 0.09).finished();
  const Eigen::Matrix2d L = C.llt().matrixL();
  const Eigen::Matrix2d W = L.inverse();
  const Eigen::Vector2d z(2.0, -0.5);
  const PersonObservationFactor f(z, W);
  const Pose2 T_map_base(1.0, 2.0, 0.7);
  const Eigen::Vector2d p_map = T_map_base * Eigen::Vector2d(2.1, -0.4);
  const Eigen::Vector3d pose = T_map_base.vector();
  const Eigen::Vector4d x(p_map.x(), p_map.y(), 0.3, 0.1);
  const double* p[2] = {pose.data(), x.data()};
  Eigen::Vector2d r;
  ASSERT_TRUE(f.Evaluate(p, r.data(), nullptr));
  const Eigen::Vector2d e(0.1, 0.1);  // (2.1, -0.4) - z
  EXPECT_NEAR(r.squaredNorm(), e.dot(C.inverse() * e), 1e-9);
}

TEST(PersonObservationFactor, JacobiansMatchCentralDifferences) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-5.0, 5.0), a(-M_PI, M_PI);
  const Eigen::Matrix2d C = (Eigen::Matrix2d() << 0.05, -0.02, -0.02, 0.03).finished();
  const Eigen::Matrix2d W = Eigen::Matrix2d(C.llt().matrixL()).inverse();
  for (int n = 0; n < 10; ++n) {
    const PersonObservationFactor f(Eigen::Vector2d(u(rng), u(rng)), W);
    ExpectJacobiansMatchCentralDifferences(
        f, {Vec({u(rng), u(rng), a(rng)}), Vec({u(rng), u(rng), u(rng), u(rng)})});
  }
}

TEST(PersonPriorFactor, JacobianMatchesCentralDifferences) {
  Eigen::Matrix4d S = Eigen::Matrix4d::Zero();
  S.diagonal() << 0.2, 0.2, 1.0, 1.0;
  const PersonPriorFactor f(Eigen::Vector4d(1, 2, 0, 0), S);
  ExpectJacobiansMatchCentralDifferences(f, {Vec({0.5, -1.0, 0.3, 0.2})});
}

TEST(PersonZeroVelocityFactor, ResidualAndJacobianMatchCentralDifferences) {
  const PersonZeroVelocityFactor f(0.05);
  const Eigen::Vector4d x(3.0, -1.0, 0.1, -0.02);
  const double* p[1] = {x.data()};
  Eigen::Vector2d r;
  ASSERT_TRUE(f.Evaluate(p, r.data(), nullptr));
  EXPECT_NEAR(r[0], 2.0, 1e-12);
  EXPECT_NEAR(r[1], -0.4, 1e-12);
  ExpectJacobiansMatchCentralDifferences(f, {Vec({3.0, -1.0, 0.1, -0.02})});
}

// The robot factors reused from se2_ceres.h in the shapes the smoother uses.
TEST(Se2FactorsInSlammot, JacobiansMatchCentralDifferences) {
  const Eigen::Matrix3d S = Eigen::Vector3d(10.0, 20.0, 50.0).asDiagonal();
  const Se2BetweenFactor between(Pose2(0.1, 0.02, 0.05), S);
  const Se2PriorFactor prior(Pose2(1.0, -1.0, 0.3), S);
  ExpectJacobiansMatchCentralDifferences(between, {Vec({1.0, 2.0, 0.4}), Vec({1.1, 2.05, 0.47})});
  ExpectJacobiansMatchCentralDifferences(prior, {Vec({1.1, -0.9, 0.25})});
}

// A marginal prior over an SE(2) pose and a person state, built by hand.
MarginalPrior HandMadePrior(const ceres::Manifold* pose_manifold, double* pose, double* person) {
  MarginalPrior prior;
  prior.blocks = {{pose, 3, pose_manifold}, {person, 4, nullptr}};
  prior.x0 = {Eigen::Map<Eigen::VectorXd>(pose, 3), Eigen::Map<Eigen::VectorXd>(person, 4)};
  const int n = prior.blocks[0].TangentSize() + 4;
  std::mt19937 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  prior.J = Eigen::MatrixXd::NullaryExpr(n, n, [&]() { return g(rng); });
  prior.b = Eigen::VectorXd::NullaryExpr(n, [&]() { return g(rng); });
  return prior;
}

TEST(LinearPriorFactor, ResidualMovesLinearlyInTheTangentDifference) {
  const Se2Manifold se2;
  Eigen::Vector3d pose(1.0, 2.0, 3.1);  // near +pi: the angle difference wraps
  Eigen::Vector4d person(4.0, 5.0, 0.5, -0.5);
  const MarginalPrior hand = HandMadePrior(&se2, pose.data(), person.data());
  const LinearPriorFactor f(hand);
  // At x0 the residual is b.
  const double* p0[2] = {pose.data(), person.data()};
  Eigen::VectorXd r(7);
  ASSERT_TRUE(f.Evaluate(p0, r.data(), nullptr));
  EXPECT_LT((r - hand.b).norm(), 1e-12);
  // At x0 [+] d it is b + J d, also across the +-pi seam.
  Eigen::VectorXd d(7);
  d << 0.3, -0.2, 0.1, 0.5, -0.4, 0.2, 0.1;
  Eigen::Vector3d pose_d;
  se2.Plus(pose.data(), d.data(), pose_d.data());
  ASSERT_LT(pose_d[2], 0.0);  // wrapped past +pi
  const Eigen::Vector4d person_d = person + d.tail<4>();
  const double* p1[2] = {pose_d.data(), person_d.data()};
  ASSERT_TRUE(f.Evaluate(p1, r.data(), nullptr));
  EXPECT_LT((r - (hand.b + hand.J * d)).norm(), 1e-9);
}

TEST(LinearPriorFactor, JacobiansMatchCentralDifferences) {
  const Se2Manifold se2;
  const ceres::SubsetManifold fixed_heading(3, {2});
  for (const ceres::Manifold* m : {static_cast<const ceres::Manifold*>(&se2),
                                   static_cast<const ceres::Manifold*>(&fixed_heading)}) {
    Eigen::Vector3d pose(1.0, 2.0, 0.4);
    Eigen::Vector4d person(4.0, 5.0, 0.5, -0.5);
    const LinearPriorFactor f(HandMadePrior(m, pose.data(), person.data()));
    ExpectJacobiansMatchCentralDifferences(f, {Vec({1.2, 1.9, 0.1}), Vec({4.3, 4.8, 0.2, -0.1})});
  }
}

// Person prior N(mu, P) on x1 and the motion x1 -> x2: eliminating x1 must
// leave N(F mu, F P F^T + Q) on x2, whatever the linearisation point.
TEST(Marginalize, EliminatingAStateGivesThePredictedGaussian) {
  const double dt = 0.4, q = 0.3;
  const Eigen::Vector4d mu(1.0, -2.0, 0.5, 0.25);
  const Eigen::Vector4d sd(0.3, 0.4, 0.2, 0.1);
  const PersonPriorFactor prior_f(mu, sd.cwiseInverse().asDiagonal());
  const PersonMotionFactor motion_f(dt, q);
  Eigen::Vector4d x1(0.7, -1.5, 0.0, 0.0), x2(3.0, 1.0, -1.0, 2.0);  // arbitrary point
  std::vector<FactorRef> factors = {
      {&prior_f, nullptr, {{x1.data(), 4, nullptr}}},
      {&motion_f, nullptr, {{x1.data(), 4, nullptr}, {x2.data(), 4, nullptr}}}};
  MarginalPrior prior;
  std::string why;
  ASSERT_TRUE(Marginalize(factors, {x1.data()}, MarginalizationOptions(), &prior, &why)) << why;
  ASSERT_EQ(prior.blocks.size(), 1u);
  EXPECT_EQ(prior.blocks[0].values, x2.data());
  EXPECT_EQ(prior.dropped_directions, 0);
  const Eigen::Matrix4d F = ConstantVelocityTransition(dt);
  const Eigen::Matrix4d P = Eigen::Matrix4d(sd.cwiseAbs2().asDiagonal());
  const Eigen::Matrix4d expected_cov =
      F * P * F.transpose() + WhiteNoiseAccelerationCovariance(dt, q);
  const Eigen::MatrixXd H = prior.J.transpose() * prior.J;
  EXPECT_LT((H.inverse() - expected_cov).cwiseAbs().maxCoeff(), 1e-9) << H.inverse();
  // The prior's minimum: J (x2 - x2_0) + b = 0.
  const Eigen::Vector4d x2_min = x2 - prior.J.colPivHouseholderQr().solve(prior.b);
  EXPECT_LT((x2_min - F * mu).norm(), 1e-9) << x2_min.transpose();
}

// A factor that leaves a direction unconstrained: the prior drops it and
// stays finite instead of dividing by a zero eigenvalue.
TEST(Marginalize, DropsNullDirectionsAndStaysFinite) {
  // Observation of a person from a pose: eliminating the pose (3 dof) with
  // a 2-dim observation and a pose prior leaves the person's velocity
  // (2 dof) without information.
  const Eigen::Matrix3d S = Eigen::Matrix3d::Identity() * 10.0;
  const Se2PriorFactor pose_prior(Pose2(0, 0, 0), S);
  const PersonObservationFactor obs(Eigen::Vector2d(2.0, 0.0), Eigen::Matrix2d::Identity() * 5.0);
  const Se2Manifold se2;
  Eigen::Vector3d pose(0.0, 0.0, 0.0);
  Eigen::Vector4d person(2.0, 0.0, 0.0, 0.0);
  std::vector<FactorRef> factors = {
      {&pose_prior, nullptr, {{pose.data(), 3, &se2}}},
      {&obs, nullptr, {{pose.data(), 3, &se2}, {person.data(), 4, nullptr}}}};
  MarginalPrior prior;
  std::string why;
  ASSERT_TRUE(Marginalize(factors, {pose.data()}, MarginalizationOptions(), &prior, &why));
  EXPECT_EQ(prior.dropped_directions, 2);
  EXPECT_EQ(prior.J.rows(), 2);
  EXPECT_TRUE(prior.J.allFinite());
  EXPECT_TRUE(prior.b.allFinite());
  // The velocity columns carry nothing.
  EXPECT_LT(prior.J.rightCols<2>().norm(), 1e-9);
  // Nothing staying: no prior.
  std::vector<FactorRef> only_pose = {factors[0]};
  EXPECT_FALSE(Marginalize(only_pose, {pose.data()}, MarginalizationOptions(), &prior, &why));
}

}  // namespace
}  // namespace bcm::estimation::internal

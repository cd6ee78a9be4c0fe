// The SE(2) manifold laws (as in ceres/manifold_test_utils.h) and every
// analytic Jacobian of the pose graph factors against central differences.
#include "internal/se2_ceres.h"

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <ceres/numeric_diff_cost_function.h>
#include <gtest/gtest.h>

namespace bcm::estimation::internal {
namespace {

using RowMajor3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

// Random poses, a third of them with headings within 1e-3 rad of +-pi.
std::vector<Eigen::Vector3d> RandomPoses(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-10.0, 10.0), ang(-M_PI, M_PI), eps(-1e-3, 1e-3);
  std::vector<Eigen::Vector3d> poses;
  for (int i = 0; i < n; ++i) {
    double theta = ang(rng);
    if (i % 3 == 1) theta = WrapAngle(M_PI + eps(rng));
    if (i % 3 == 2) theta = WrapAngle(-M_PI + eps(rng));
    poses.emplace_back(pos(rng), pos(rng), theta);
  }
  return poses;
}

// Angle-aware difference of two ambient vectors.
Eigen::Vector3d AmbientDiff(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return {a[0] - b[0], a[1] - b[1], WrapAngle(a[2] - b[2])};
}

TEST(Se2Manifold, PlusZeroIsIdentityAndMinusSelfIsZero) {
  const Se2Manifold m;
  for (const Eigen::Vector3d& x : RandomPoses(30, 1)) {
    Eigen::Vector3d y, d;
    const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
    ASSERT_TRUE(m.Plus(x.data(), zero.data(), y.data()));
    EXPECT_LT(AmbientDiff(y, x).norm(), 1e-12);
    ASSERT_TRUE(m.Minus(x.data(), x.data(), d.data()));
    EXPECT_LT(d.norm(), 1e-12);
  }
}

TEST(Se2Manifold, MinusInvertsPlusAndPlusInvertsMinus) {
  const Se2Manifold m;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> step(-3.0, 3.0);
  const std::vector<Eigen::Vector3d> xs = RandomPoses(30, 3), ys = RandomPoses(30, 4);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const Eigen::Vector3d& x = xs[i];
    const Eigen::Vector3d delta(step(rng), step(rng), step(rng));  // |d_theta| < pi
    Eigen::Vector3d x_plus, back;
    m.Plus(x.data(), delta.data(), x_plus.data());
    m.Minus(x_plus.data(), x.data(), back.data());
    EXPECT_LT((back - delta).norm(), 1e-9) << "x " << x.transpose() << " d " << delta.transpose();
    // Plus(x, Minus(y, x)) = y.
    Eigen::Vector3d y_minus_x, y_again;
    m.Minus(ys[i].data(), x.data(), y_minus_x.data());
    m.Plus(x.data(), y_minus_x.data(), y_again.data());
    EXPECT_LT(AmbientDiff(y_again, ys[i]).norm(), 1e-9);
    // The wrapped angle stays in (-pi, pi].
    EXPECT_GT(x_plus[2], -M_PI);
    EXPECT_LE(x_plus[2], M_PI);
  }
}

TEST(Se2Manifold, PlusAndMinusJacobiansMatchCentralDifferences) {
  const Se2Manifold m;
  const double h = 1e-6;
  for (const Eigen::Vector3d& x : RandomPoses(30, 5)) {
    RowMajor3 J_plus, J_minus;
    ASSERT_TRUE(m.PlusJacobian(x.data(), J_plus.data()));
    ASSERT_TRUE(m.MinusJacobian(x.data(), J_minus.data()));
    RowMajor3 N_plus, N_minus;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d dp = Eigen::Vector3d::Zero(), dm = Eigen::Vector3d::Zero();
      dp[k] = h;
      dm[k] = -h;
      Eigen::Vector3d yp, ym;
      m.Plus(x.data(), dp.data(), yp.data());
      m.Plus(x.data(), dm.data(), ym.data());
      N_plus.col(k) = AmbientDiff(yp, ym) / (2 * h);
      // Minus(y, x) differentiated in y at y = x.
      Eigen::Vector3d xp = x, xm = x, rp, rm;
      xp[k] += h;
      xm[k] -= h;
      m.Minus(xp.data(), x.data(), rp.data());
      m.Minus(xm.data(), x.data(), rm.data());
      N_minus.col(k) = (rp - rm) / (2 * h);
    }
    EXPECT_LT((J_plus - N_plus).cwiseAbs().maxCoeff(), 1e-8) << x.transpose();
    EXPECT_LT((J_minus - N_minus).cwiseAbs().maxCoeff(), 1e-8) << x.transpose();
    // The law MinusJacobian * PlusJacobian = I.
    EXPECT_LT((J_minus * J_plus - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  }
}

TEST(Se2Manifold, StepIsInTheBodyFrame) {
  const Se2Manifold m;
  const Eigen::Vector3d x(1.0, 2.0, M_PI / 2), delta(1.0, 0.0, 0.0);
  Eigen::Vector3d y;
  m.Plus(x.data(), delta.data(), y.data());
  // Facing +y in the world: a forward step moves +y.
  EXPECT_NEAR(y[0], 1.0, 1e-12);
  EXPECT_NEAR(y[1], 3.0, 1e-12);
}

// Functors for ceres::NumericDiffCostFunction (central differences).
struct BetweenNumeric {
  const Se2BetweenFactor* factor;
  bool operator()(const double* a, const double* b, double* r) const {
    const double* p[2] = {a, b};
    return factor->Evaluate(p, r, nullptr);
  }
};
struct PriorNumeric {
  const Se2PriorFactor* factor;
  bool operator()(const double* a, double* r) const {
    const double* p[1] = {a};
    return factor->Evaluate(p, r, nullptr);
  }
};

Eigen::Matrix3d RandomSqrtInformation(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix3d A;
  for (int i = 0; i < 9; ++i) A(i) = u(*rng);
  const Eigen::Matrix3d info = A * A.transpose() + 0.5 * Eigen::Matrix3d::Identity();
  Eigen::Matrix3d S;
  EXPECT_TRUE(SqrtInformation(info, &S));
  EXPECT_LT((S.transpose() * S - info).norm(), 1e-9);
  return S;
}

TEST(Se2BetweenFactor, ResidualIsZeroAtTheMeasurementAndWeighted) {
  const Pose2 T_w_i(1.0, -2.0, 3.0), T_i_j(0.5, 0.2, 0.3);
  const Pose2 T_w_j = T_w_i * T_i_j;
  const Eigen::Matrix3d S = Eigen::Vector3d(10.0, 10.0, 100.0).asDiagonal();
  const Se2BetweenFactor f(T_i_j, S);
  const Eigen::Vector3d xi = T_w_i.vector(), xj = T_w_j.vector();
  const double* p[2] = {xi.data(), xj.data()};
  Eigen::Vector3d r;
  ASSERT_TRUE(f.Evaluate(p, r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-12);
  // Move j 0.1 m forward along the measurement's x: e = (0.1, 0, 0), r = 10 e.
  const Pose2 T_w_j2 = T_w_j * Pose2(0.1, 0.0, 0.0);
  const Eigen::Vector3d xj2 = T_w_j2.vector();
  const double* p2[2] = {xi.data(), xj2.data()};
  f.Evaluate(p2, r.data(), nullptr);
  EXPECT_NEAR(r[0], 1.0, 1e-12);
  EXPECT_NEAR(r[1], 0.0, 1e-12);
  EXPECT_NEAR(r[2], 0.0, 1e-12);
}

TEST(Se2BetweenFactor, JacobiansMatchNumericDifferentiationIncludingNearPi) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  const std::vector<Eigen::Vector3d> poses = RandomPoses(60, 8);
  for (std::size_t k = 0; k + 1 < poses.size(); k += 2) {
    const Pose2 T_w_i(poses[k][0], poses[k][1], poses[k][2]);
    const Pose2 T_w_j(poses[k + 1][0], poses[k + 1][1], poses[k + 1][2]);
    // A measurement near the true relative pose (so the error angle is far
    // from the wrap), itself with a heading near +-pi for every third case.
    const Pose2 T_i_j = T_w_i.between(T_w_j) * Pose2(noise(rng), noise(rng), noise(rng));
    const Se2BetweenFactor f(T_i_j, RandomSqrtInformation(&rng));
    ceres::NumericDiffCostFunction<BetweenNumeric, ceres::CENTRAL, 3, 3, 3> numeric(
        new BetweenNumeric{&f}, ceres::TAKE_OWNERSHIP);
    const Eigen::Vector3d xi = T_w_i.vector(), xj = T_w_j.vector();
    const double* p[2] = {xi.data(), xj.data()};
    Eigen::Vector3d r_a, r_n;
    RowMajor3 Ja_i, Ja_j, Jn_i, Jn_j;
    double* ja[2] = {Ja_i.data(), Ja_j.data()};
    double* jn[2] = {Jn_i.data(), Jn_j.data()};
    ASSERT_TRUE(f.Evaluate(p, r_a.data(), ja));
    ASSERT_TRUE(numeric.Evaluate(p, r_n.data(), jn));
    EXPECT_LT((r_a - r_n).norm(), 1e-12);
    const double scale = 1.0 + Ja_i.cwiseAbs().maxCoeff();
    EXPECT_LT((Ja_i - Jn_i).cwiseAbs().maxCoeff(), 1e-6 * scale) << "i " << xi.transpose() << "\n"
                                                                 << Ja_i << "\n"
                                                                 << Jn_i;
    EXPECT_LT((Ja_j - Jn_j).cwiseAbs().maxCoeff(), 1e-6 * scale) << "j " << xj.transpose() << "\n"
                                                                 << Ja_j << "\n"
                                                                 << Jn_j;
  }
}

TEST(Se2PriorFactor, JacobianMatchesNumericDifferentiationIncludingNearPi) {
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (const Eigen::Vector3d& x : RandomPoses(30, 10)) {
    const Pose2 T(x[0], x[1], x[2]);
    const Pose2 P = T * Pose2(noise(rng), noise(rng), noise(rng));
    const Se2PriorFactor f(P, RandomSqrtInformation(&rng));
    ceres::NumericDiffCostFunction<PriorNumeric, ceres::CENTRAL, 3, 3> numeric(
        new PriorNumeric{&f}, ceres::TAKE_OWNERSHIP);
    const double* p[1] = {x.data()};
    Eigen::Vector3d r_a, r_n;
    RowMajor3 Ja, Jn;
    double* ja[1] = {Ja.data()};
    double* jn[1] = {Jn.data()};
    ASSERT_TRUE(f.Evaluate(p, r_a.data(), ja));
    ASSERT_TRUE(numeric.Evaluate(p, r_n.data(), jn));
    EXPECT_LT((r_a - r_n).norm(), 1e-12);
    EXPECT_LT((Ja - Jn).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + Ja.cwiseAbs().maxCoeff()))
        << x.transpose();
  }
}

TEST(Se2PriorFactor, ResidualWrapsTheAngleAcrossPi) {
  const Se2PriorFactor f(Pose2(0.0, 0.0, M_PI - 0.01), Eigen::Matrix3d::Identity());
  const Eigen::Vector3d x(0.0, 0.0, -M_PI + 0.01);
  const double* p[1] = {x.data()};
  Eigen::Vector3d r;
  f.Evaluate(p, r.data(), nullptr);
  EXPECT_NEAR(r[2], 0.02, 1e-12);  // not -2 pi + 0.02
}

TEST(SqrtInformation, RejectsNonSymmetricIndefiniteAndNonFinite) {
  Eigen::Matrix3d S;
  Eigen::Matrix3d bad = Eigen::Matrix3d::Identity();
  bad(0, 1) = 0.5;
  EXPECT_FALSE(SqrtInformation(bad, &S));
  EXPECT_FALSE(SqrtInformation(Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal(), &S));
  EXPECT_FALSE(SqrtInformation(Eigen::Vector3d(1.0, 0.0, 1.0).asDiagonal(), &S));
  EXPECT_FALSE(SqrtInformation(Eigen::Matrix3d::Zero(), &S));
  bad = Eigen::Matrix3d::Identity();
  bad(2, 2) = NAN;
  EXPECT_FALSE(SqrtInformation(bad, &S));
  ASSERT_TRUE(SqrtInformation(Eigen::Vector3d(4.0, 9.0, 16.0).asDiagonal(), &S));
  EXPECT_NEAR(S(0, 0), 2.0, 1e-12);
  EXPECT_NEAR(S(2, 2), 4.0, 1e-12);
}

}  // namespace
}  // namespace bcm::estimation::internal

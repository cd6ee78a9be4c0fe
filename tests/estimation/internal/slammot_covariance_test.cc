// The window covariances of the SLAMMOT smoother (internal::MarginalCovariances,
// estimation/src/internal/marginalization.h) against ceres::Covariance on the same
// problem: a small window of robot poses and people with every factor type
// of the smoother (robust losses in and beyond their quadratic region, a
// marginalisation prior, a coasting gap), on the SE(2) manifold and with the
// heading held, and the refusals (rank-deficient window, unknown block).
#include <cmath>
#include <deque>
#include <memory>
#include <random>
#include <string>
#include <unordered_set>
#include <vector>

#include <Eigen/Core>
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "internal/marginalization.h"
#include "internal/se2_ceres.h"
#include "internal/slammot_factors.h"

namespace bcm::estimation::internal {
namespace {

using RowMajorXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A window like the smoother's after one marginalisation: poses 1..5 (pose
// 0 eliminated into a LinearPriorFactor), people 0..2 with states per step.
class Window {
 public:
  // fix_heading: poses on SubsetManifold(3, {2}) instead of Se2Manifold.
  // anchored = false: no absolute pose and no new-track priors, so the
  // gauge of the whole window is free (rank-deficient).
  Window(bool fix_heading, bool anchored)
      : manifold_(fix_heading ? static_cast<const ceres::Manifold*>(&subset_)
                              : static_cast<const ceres::Manifold*>(&se2_)) {
    std::mt19937 rng(7);
    std::normal_distribution<double> n01(0.0, 1.0);
    const int steps = 6;
    const double dt = 0.1;
    std::vector<Pose2> truth;
    for (int k = 0; k < steps; ++k) truth.emplace_back(0.3 * k, 0.1 * k, 0.05 * k);
    for (int k = 0; k < steps; ++k) {
      // Off the optimum: the covariance is the one at the current values.
      poses_.push_back({truth[k].x() + 0.02 * n01(rng),
                        truth[k].y() + 0.02 * n01(rng),
                        fix_heading ? truth[k].theta() : truth[k].theta() + 0.01 * n01(rng)});
    }
    if (anchored) {
      Add(std::make_unique<Se2PriorFactor>(truth[0], Eigen::Matrix3d::Identity() * 100.0),
          nullptr,
          {Pose(0)});
      Add(std::make_unique<Se2PriorFactor>(truth[3], Eigen::Vector3d(20, 20, 50).asDiagonal()),
          nullptr,
          {Pose(3)});
    }
    for (int k = 1; k < steps; ++k) {
      const Pose2 d = truth[k - 1].inverse() * truth[k];
      Add(std::make_unique<Se2BetweenFactor>(
              Pose2(d.x() + 0.01 * n01(rng), d.y() + 0.01 * n01(rng), d.theta()),
              Eigen::Vector3d(100, 100, 200).asDiagonal()),
          nullptr,
          {Pose(k - 1), Pose(k)});
    }
    // People: person p at (2 + p, 1 - p) walking with (0.5, 0.2 p).
    const Eigen::Matrix2d W = Eigen::Matrix2d::Identity() / 0.05;
    for (int p = 0; p < 3; ++p) {
      const int born = p == 1 ? 1 : 0;
      Eigen::Vector4d* prev = nullptr;
      int prev_k = -1;
      for (int k = born; k < steps; ++k) {
        if (p == 2 && k == 2) continue;  // coasting gap: the motion factor spans 2 steps
        const Eigen::Vector2d p_true(2.0 + p + 0.5 * k * dt, 1.0 - p + 0.2 * p * k * dt);
        people_.emplace_back(p_true.x() + 0.03 * n01(rng),
                             p_true.y() + 0.03 * n01(rng),
                             0.5 + 0.1 * n01(rng),
                             0.2 * p + 0.1 * n01(rng));
        Eigen::Vector4d* x = &people_.back();
        if (prev == nullptr) {
          if (anchored) {
            Add(std::make_unique<PersonPriorFactor>(
                    *x, Eigen::Vector4d(0.2, 0.2, 1.0, 1.0).asDiagonal()),
                nullptr,
                {{x->data(), 4, nullptr}});
          }
        } else {
          Add(std::make_unique<PersonMotionFactor>((k - prev_k) * dt, 0.25),
              nullptr,
              {{prev->data(), 4, nullptr}, {x->data(), 4, nullptr}});
        }
        if (p == 0 && k >= 3) {
          Add(std::make_unique<PersonZeroVelocityFactor>(0.05), nullptr, {{x->data(), 4, nullptr}});
        }
        // The observation in the base frame; one far off (the Huber loss in
        // its linear region), one with a loss whose rho'' > 0 (Ceres'
        // curvature correction).
        const Eigen::Vector2d z =
            truth[k].inverse() * p_true + Eigen::Vector2d(0.05 * n01(rng), 0.05 * n01(rng)) +
            (p == 1 && k == 4 ? Eigen::Vector2d(1.0, 0.0) : Eigen::Vector2d::Zero());
        std::unique_ptr<ceres::LossFunction> loss;
        if (p == 2 && k == 3) {
          loss = std::make_unique<ceres::TolerantLoss>(3.0, 1.0);
        } else {
          loss = std::make_unique<ceres::HuberLoss>(2.0);
        }
        Add(std::make_unique<PersonObservationFactor>(z, W),
            std::move(loss),
            {Pose(k), {x->data(), 4, nullptr}});
        if (p == 1 && k == 4) outlier_ = factors_.size() - 1;
        latest_[p] = x;
        prev = x;
        prev_k = k;
      }
    }
    // Eliminate pose 0 and the people's states at step 0 into a prior.
    std::unordered_set<const double*> leaving = {poses_[0].data()};
    for (const FactorRef& f : factors_) {
      for (const BlockRef& b : f.blocks) {
        if (b.values != poses_[0].data() && IsStepZeroPerson(b.values)) leaving.insert(b.values);
      }
    }
    std::vector<FactorRef> touching, staying;
    for (const FactorRef& f : factors_) {
      bool touches = false;
      for (const BlockRef& b : f.blocks) touches = touches || leaving.count(b.values) != 0;
      (touches ? touching : staying).push_back(f);
    }
    MarginalPrior prior;
    std::string why;
    EXPECT_TRUE(Marginalize(touching, leaving, MarginalizationOptions(), &prior, &why)) << why;
    prior_ = std::make_unique<LinearPriorFactor>(prior);
    staying.push_back({prior_.get(), nullptr, prior.blocks});
    window_ = staying;

    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_ = std::make_unique<ceres::Problem>(po);
    for (int k = 1; k < steps; ++k) {
      problem_->AddParameterBlock(
          poses_[k].data(), 3, const_cast<ceres::Manifold*>(manifold_));  // NOLINT
    }
    for (const FactorRef& f : window_) {
      std::vector<double*> blocks;
      for (const BlockRef& b : f.blocks) blocks.push_back(b.values);
      problem_->AddResidualBlock(const_cast<ceres::CostFunction*>(f.cost),
                                 const_cast<ceres::LossFunction*>(f.loss),
                                 blocks);
    }
  }

  BlockRef Pose(int k) { return {poses_[k].data(), 3, manifold_}; }
  BlockRef Latest(int person) { return {latest_[person]->data(), 4, nullptr}; }
  BlockRef PersonState(int i) { return {people_[i].data(), 4, nullptr}; }
  const std::vector<FactorRef>& factors() const { return window_; }
  const FactorRef& outlier() const { return factors_[outlier_]; }
  ceres::Problem* problem() { return problem_.get(); }

 private:
  bool IsStepZeroPerson(const double* v) const {
    // States created at step 0: person 0's (index 0) and person 2's first
    // (person 0 has 6 states, person 1 five, from step 1).
    return v == people_[0].data() || v == people_[11].data();
  }
  void Add(std::unique_ptr<ceres::CostFunction> cost,
           std::unique_ptr<ceres::LossFunction> loss,
           std::vector<BlockRef> blocks) {
    factors_.push_back({cost.get(), loss.get(), std::move(blocks)});
    costs_.push_back(std::move(cost));
    losses_.push_back(std::move(loss));
  }

  Se2Manifold se2_;
  ceres::SubsetManifold subset_{3, {2}};
  const ceres::Manifold* manifold_;
  std::deque<Eigen::Vector3d> poses_;
  std::deque<Eigen::Vector4d> people_;
  Eigen::Vector4d* latest_[3] = {nullptr, nullptr, nullptr};
  std::vector<std::unique_ptr<ceres::CostFunction>> costs_;
  std::vector<std::unique_ptr<ceres::LossFunction>> losses_;
  std::vector<FactorRef> factors_;
  std::size_t outlier_ = 0;
  std::unique_ptr<LinearPriorFactor> prior_;
  std::vector<FactorRef> window_;
  std::unique_ptr<ceres::Problem> problem_;
};

// ceres::Covariance (SPARSE_QR, as the smoother used before) of `blocks`.
bool CeresCovariances(ceres::Problem* problem,
                      const std::vector<BlockRef>& blocks,
                      std::vector<Eigen::MatrixXd>* out) {
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::SPARSE_QR;
  co.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  ceres::Covariance covariance(co);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (const BlockRef& b : blocks) pairs.emplace_back(b.values, b.values);
  if (!covariance.Compute(pairs, problem)) return false;
  out->clear();
  for (const BlockRef& b : blocks) {
    RowMajorXd c(b.ambient_size, b.ambient_size);
    if (!covariance.GetCovarianceBlock(b.values, b.values, c.data())) return false;
    out->push_back(c);
  }
  return true;
}

void ExpectEqualsCeres(bool fix_heading) {
  Window w(fix_heading, /*anchored=*/true);
  // The latest pose and people (what the smoother asks for), and interior
  // states (an older pose, the states next to the prior and the gap).
  const std::vector<BlockRef> wanted = {w.Pose(5),
                                        w.Latest(0),
                                        w.Latest(1),
                                        w.Latest(2),
                                        w.Pose(2),
                                        w.PersonState(1),
                                        w.PersonState(13)};
  std::vector<Eigen::MatrixXd> ours, reference;
  std::string why;
  ASSERT_TRUE(MarginalCovariances(w.factors(), wanted, &ours, &why)) << why;
  ASSERT_TRUE(CeresCovariances(w.problem(), wanted, &reference));
  ASSERT_EQ(ours.size(), wanted.size());
  for (std::size_t k = 0; k < wanted.size(); ++k) {
    const double scale = std::max(1e-6, reference[k].cwiseAbs().maxCoeff());
    EXPECT_LT((ours[k] - reference[k]).cwiseAbs().maxCoeff(), 1e-9 * scale)
        << "block " << k << "\nours\n"
        << ours[k] << "\nceres::Covariance\n"
        << reference[k];
    EXPECT_GT(ours[k].trace(), 0.0);
  }
  if (fix_heading) {
    // The held heading has no variance.
    EXPECT_EQ(ours[0](2, 2), 0.0);
  }
}

TEST(MarginalCovariances, EqualsCeresCovarianceOnAWindow) { ExpectEqualsCeres(false); }

TEST(MarginalCovariances, EqualsCeresCovarianceWithTheHeadingHeld) { ExpectEqualsCeres(true); }

// The outlier's Huber weight enters: without its loss the information of
// that person is larger, so the covariance is smaller.
TEST(MarginalCovariances, RobustLossWeightEnters) {
  Window w(false, true);
  std::vector<FactorRef> without_loss = w.factors();
  bool found = false;
  for (FactorRef& f : without_loss) {
    if (f.cost == w.outlier().cost) {
      f.loss = nullptr;
      found = true;
    }
  }
  ASSERT_TRUE(found);
  std::vector<Eigen::MatrixXd> with, without;
  std::string why;
  // The outlier is person 1's observation at step 4: its state there is
  // PersonState(9) (person 0 has states 0-5, person 1 states 6-10 from step 1).
  ASSERT_TRUE(MarginalCovariances(w.factors(), {w.PersonState(9)}, &with, &why)) << why;
  ASSERT_TRUE(MarginalCovariances(without_loss, {w.PersonState(9)}, &without, &why)) << why;
  const double var_with = with[0](0, 0) + with[0](1, 1);
  const double var_without = without[0](0, 0) + without[0](1, 1);
  EXPECT_GT(var_with, 1.1 * var_without);
}

// The order of the wanted blocks changes nothing.
TEST(MarginalCovariances, WantedOrderDoesNotMatter) {
  Window w(false, true);
  std::vector<Eigen::MatrixXd> a, b;
  std::string why;
  ASSERT_TRUE(MarginalCovariances(w.factors(), {w.Pose(5), w.Latest(0), w.Latest(2)}, &a, &why));
  ASSERT_TRUE(MarginalCovariances(w.factors(), {w.Latest(2), w.Pose(5), w.Latest(0)}, &b, &why));
  EXPECT_LT((a[0] - b[1]).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((a[1] - b[2]).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((a[2] - b[0]).cwiseAbs().maxCoeff(), 1e-12);
}

// Without any absolute pose information the robot's gauge is free: both
// this and ceres::Covariance refuse.
TEST(MarginalCovariances, RankDeficientWindowIsRefused) {
  Window w(false, /*anchored=*/false);
  std::vector<Eigen::MatrixXd> ours, reference;
  std::string why;
  EXPECT_FALSE(MarginalCovariances(w.factors(), {w.Pose(5), w.Latest(0)}, &ours, &why));
  EXPECT_FALSE(why.empty());
  EXPECT_FALSE(CeresCovariances(w.problem(), {w.Pose(5), w.Latest(0)}, &reference));
}

TEST(MarginalCovariances, BlockInNoFactorIsRefused) {
  Window w(false, true);
  Eigen::Vector4d lonely(0, 0, 0, 0);
  std::vector<Eigen::MatrixXd> out;
  std::string why;
  EXPECT_FALSE(MarginalCovariances(w.factors(), {{lonely.data(), 4, nullptr}}, &out, &why));
  EXPECT_NE(why.find("in no factor"), std::string::npos) << why;
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace bcm::estimation::internal

#include "bcm/estimation/slam/scan_matcher.h"

#include <cmath>
#include <functional>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "bcm/core/error.h"
#include "bcm/evaluation/datasets/carmen_reader.h"

#include "testing/synthetic_scan.h"
#include "testing/test_data.h"

namespace bcm::estimation {
namespace {

using testing::Wall;

// An 8 m x 6 m room with a 1 m x 0.6 m box and a short wall: no symmetry.
std::vector<Wall> Room() {
  std::vector<Wall> room = testing::Box(-4.0, -3.0, 4.0, 3.0);
  for (const Wall& s : testing::Box(1.0, 0.5, 2.0, 1.1)) room.push_back(s);
  room.push_back({{-2.0, -3.0}, {-2.0, -1.5}});
  return room;
}

// A 361-beam scan over 180 degrees from T_world_laser, by ray casting.
LaserScan Simulate(const std::vector<Wall>& world, const Pose2& T_world_laser) {
  return testing::CastScan(world, T_world_laser, 361, 0.01, 50.0);
}

TEST(ScanMatcher, RecoversAKnownOffsetInASyntheticRoom) {
  const std::vector<Wall> room = Room();
  const Pose2 T_world_a(-1.0, -0.5, 0.3);
  const Pose2 T_a_b(0.23, -0.17, 0.12);  // the truth
  const PreprocessedScan a = PreprocessScan(Simulate(room, T_world_a), ScanFilterOptions());
  const PreprocessedScan b = PreprocessScan(Simulate(room, T_world_a * T_a_b), ScanFilterOptions());
  ASSERT_GT(a.points.size(), 100u);
  const ScanMatcher matcher;
  // Start from identity: the whole offset must be found by the search.
  const ScanMatchSummary m = matcher.Match(a.points, b.points, Pose2());
  std::cout << "truth (" << T_a_b.x() << ", " << T_a_b.y() << ", " << T_a_b.theta() << "); "
            << m.BriefReport() << "\n";
  ASSERT_TRUE(m.ok) << m.message;
  EXPECT_NEAR(m.T_ref_scan.x(), T_a_b.x(), 0.01);
  EXPECT_NEAR(m.T_ref_scan.y(), T_a_b.y(), 0.01);
  EXPECT_NEAR(m.T_ref_scan.theta(), T_a_b.theta(), 0.005);
  EXPECT_GT(m.score, 0.8);
  EXPECT_GE(m.score, m.correlative_score - 1e-9);
  EXPECT_GT(m.blocks_pruned, 0u);  // the bound did cut
  // A covariance: symmetric positive definite, small.
  EXPECT_LT((m.covariance - m.covariance.transpose()).norm(), 1e-12);
  EXPECT_GT(m.covariance.eigenvalues().real().minCoeff(), 0.0);
  EXPECT_LT(m.covariance(0, 0), 1e-3);
}

// A prepared reference answers as the points do, match after match, and
// refuses what it was not prepared for.
TEST(ScanMatcher, PreparedReferenceMatchesLikeThePoints) {
  const std::vector<Wall> room = Room();
  const Pose2 T_world_a(-1.0, -0.5, 0.3);
  const PreprocessedScan a = PreprocessScan(Simulate(room, T_world_a), ScanFilterOptions());
  const ScanMatcher matcher;
  const ScanReference reference = matcher.Prepare(a.points);
  EXPECT_FALSE(reference.empty());
  EXPECT_EQ(reference.num_points(), a.points.size());
  for (const Pose2& T_a_b : {Pose2(0.23, -0.17, 0.12), Pose2(-0.1, 0.3, -0.2), Pose2(0.4, 0, 0)}) {
    const PreprocessedScan b =
        PreprocessScan(Simulate(room, T_world_a * T_a_b), ScanFilterOptions());
    const ScanMatchSummary direct = matcher.Match(a.points, b.points, Pose2());
    const ScanMatchSummary prepared = matcher.Match(reference, b.points, Pose2());
    ASSERT_TRUE(prepared.ok) << prepared.message;
    EXPECT_NEAR(prepared.T_ref_scan.x(), T_a_b.x(), 0.01);
    EXPECT_NEAR(prepared.T_ref_scan.y(), T_a_b.y(), 0.01);
    EXPECT_NEAR(prepared.T_ref_scan.theta(), T_a_b.theta(), 0.005);
    EXPECT_NEAR(prepared.score, direct.score, 0.02);
    EXPECT_TRUE(prepared.covariance_from_hessian);
  }
  // Too few reference points: every match is a normal no-match.
  const std::vector<Eigen::Vector2d> few(a.points.begin(), a.points.begin() + 5);
  const ScanMatchSummary none = matcher.Match(matcher.Prepare(few), a.points, Pose2());
  EXPECT_FALSE(none.ok);
  EXPECT_NE(none.message.find("5 reference points"), std::string::npos) << none.message;
  // Refused: an empty reference, another field, a non-finite guess.
  EXPECT_THROW((void)matcher.Match(ScanReference(), a.points, Pose2()), InputError);
  ScanMatcher::Options other;
  other.sigma_m = 0.1;
  try {
    (void)ScanMatcher(other).Match(reference, a.points, Pose2());
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sigma_m 0.05"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)matcher.Match(reference, a.points, Pose2(NAN, 0, 0)), InputError);
  std::vector<Eigen::Vector2d> bad = a.points;
  bad[3].x() = INFINITY;
  EXPECT_THROW((void)matcher.Prepare(bad), InputError);
}

TEST(ScanMatcher, BranchAndBoundFindsTheSameOptimumAsExhaustiveSearch) {
  const std::vector<Wall> room = Room();
  const Pose2 T_world_a(0.5, 1.0, -2.0), T_a_b(-0.3, 0.12, -0.2);
  const PreprocessedScan a = PreprocessScan(Simulate(room, T_world_a), ScanFilterOptions());
  const PreprocessedScan b = PreprocessScan(Simulate(room, T_world_a * T_a_b), ScanFilterOptions());
  // The bound is exact, so every block size must find the same grid optimum
  // (coarse_factor 1 makes each block a single translation).
  ScanMatcher::Options o;
  o.refine = false;
  o.coarse_factor = 1;
  const ScanMatchSummary one = ScanMatcher(o).Match(a.points, b.points, Pose2());
  ASSERT_TRUE(one.ok);
  const int num_poses = 71 * 21 * 21;  // +-0.35 rad / 0.01, +-0.5 m / 0.05
  for (int k : {2, 3, 4, 8}) {
    o.coarse_factor = k;
    const ScanMatchSummary m = ScanMatcher(o).Match(a.points, b.points, Pose2());
    ASSERT_TRUE(m.ok);
    EXPECT_DOUBLE_EQ(m.correlative_score, one.correlative_score) << k;
    EXPECT_EQ(m.T_ref_scan, one.T_ref_scan) << k;
    EXPECT_LT(m.candidates_scored, num_poses / 10) << k;
    EXPECT_GT(m.blocks_pruned, 0u) << k;
  }
  EXPECT_NEAR(one.T_ref_scan.x(), T_a_b.x(), 0.05);
  EXPECT_NEAR(one.T_ref_scan.y(), T_a_b.y(), 0.05);
  EXPECT_NEAR(one.T_ref_scan.theta(), T_a_b.theta(), 0.01);
}

TEST(ScanMatcher, FarReferencePointsDoNotChangeTheResult) {
  // The field is built only from reference points within reach of the
  // search; points 100 m away must not change anything.
  const std::vector<Wall> room = Room();
  const Pose2 T_world_a(-1.0, -0.5, 0.3), T_a_b(0.1, 0.05, -0.05);
  const PreprocessedScan a = PreprocessScan(Simulate(room, T_world_a), ScanFilterOptions());
  const PreprocessedScan b = PreprocessScan(Simulate(room, T_world_a * T_a_b), ScanFilterOptions());
  std::vector<Eigen::Vector2d> padded = a.points;
  for (int i = 0; i < 50; ++i) padded.emplace_back(100.0 + 0.1 * i, -100.0);
  const ScanMatcher matcher;
  const ScanMatchSummary m1 = matcher.Match(a.points, b.points, Pose2());
  const ScanMatchSummary m2 = matcher.Match(padded, b.points, Pose2());
  ASSERT_TRUE(m1.ok && m2.ok);
  EXPECT_NEAR(m1.T_ref_scan.x(), m2.T_ref_scan.x(), 1e-9);
  EXPECT_NEAR(m1.T_ref_scan.y(), m2.T_ref_scan.y(), 1e-9);
  EXPECT_NEAR(m1.T_ref_scan.theta(), m2.T_ref_scan.theta(), 1e-9);
  EXPECT_DOUBLE_EQ(m1.correlative_score, m2.correlative_score);
}

TEST(ScanMatcher, CovarianceIsLargestAlongACorridor) {
  // Two long parallel walls: the scan fixes y and theta, not x.
  const std::vector<Wall> corridor = {{{-40.0, -1.0}, {40.0, -1.0}}, {{-40.0, 1.0}, {40.0, 1.0}}};
  const PreprocessedScan a = PreprocessScan(Simulate(corridor, Pose2()), ScanFilterOptions());
  const PreprocessedScan b =
      PreprocessScan(Simulate(corridor, Pose2(0.0, 0.1, 0.02)), ScanFilterOptions());
  const ScanMatchSummary m = ScanMatcher().Match(a.points, b.points, Pose2());
  ASSERT_TRUE(m.ok) << m.message;
  std::cout << m.BriefReport() << "\ncovariance\n" << m.covariance << "\n";
  EXPECT_NEAR(m.T_ref_scan.y(), 0.1, 0.01);
  EXPECT_NEAR(m.T_ref_scan.theta(), 0.02, 0.005);
  // The least constrained translation is along the corridor (measured: x
  // variance 7x the y variance; the range cut of the walls at 30 m and the
  // field's ripple between reference points still hold x a little).
  EXPECT_GT(m.covariance(0, 0), 3.0 * m.covariance(1, 1));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(m.covariance.topLeftCorner<2, 2>());
  EXPECT_GT(std::abs(eig.eigenvectors().col(1).x()), std::cos(10.0 * M_PI / 180));
}

TEST(ScanMatcher, BranchAndBoundIsExactWithThePriorTowardTheGuess) {
  // The penalised bound (block bound minus the block's smallest penalty)
  // must still find the exhaustive optimum of the penalised score.
  const std::vector<Wall> room = Room();
  const Pose2 T_world_a(0.5, 1.0, -2.0), T_a_b(-0.3, 0.12, -0.2);
  const PreprocessedScan a = PreprocessScan(Simulate(room, T_world_a), ScanFilterOptions());
  const PreprocessedScan b = PreprocessScan(Simulate(room, T_world_a * T_a_b), ScanFilterOptions());
  ScanMatcher::Options o;
  o.refine = false;
  o.translation_delta_cost = 0.3;
  o.rotation_delta_cost = 1.0;
  o.coarse_factor = 1;
  const ScanMatchSummary one = ScanMatcher(o).Match(a.points, b.points, Pose2());
  ASSERT_TRUE(one.ok);
  for (int k : {2, 4, 8}) {
    o.coarse_factor = k;
    const ScanMatchSummary m = ScanMatcher(o).Match(a.points, b.points, Pose2());
    ASSERT_TRUE(m.ok);
    EXPECT_EQ(m.T_ref_scan, one.T_ref_scan) << k;
    EXPECT_DOUBLE_EQ(m.correlative_score, one.correlative_score) << k;
    EXPECT_GT(m.blocks_pruned, 0u) << k;
  }
  // A mild prior does not pull a well-constrained match off the truth by
  // more than a grid step (measured: x, y on the truth's cell, theta one
  // 0.01 rad step toward the guess).
  EXPECT_NEAR(one.T_ref_scan.x(), T_a_b.x(), 0.05);
  EXPECT_NEAR(one.T_ref_scan.y(), T_a_b.y(), 0.05);
  EXPECT_NEAR(one.T_ref_scan.theta(), T_a_b.theta(), 0.015);
  // A strong one does: the guess (identity) wins over the fit.
  o.translation_delta_cost = 100.0;
  const ScanMatchSummary pulled = ScanMatcher(o).Match(a.points, b.points, Pose2());
  ASSERT_TRUE(pulled.ok);
  EXPECT_LT(pulled.T_ref_scan.translation().norm(), 0.1);
}

TEST(ScanMatcher, PriorTowardTheGuessDecidesAlongACorridor) {
  // Two parallel walls 80 m long seen from x = 0.3: x is not observable, the
  // scan fits equally well anywhere along the corridor; the prior keeps the
  // guess (the odometry) there.
  const std::vector<Wall> corridor = {{{-40.0, -1.0}, {40.0, -1.0}}, {{-40.0, 1.0}, {40.0, 1.0}}};
  const PreprocessedScan a = PreprocessScan(Simulate(corridor, Pose2()), ScanFilterOptions());
  const PreprocessedScan b =
      PreprocessScan(Simulate(corridor, Pose2(0.3, 0.1, 0.02)), ScanFilterOptions());
  ScanMatcher::Options o;
  o.translation_delta_cost = 0.3;
  const Pose2 guess(0.3, 0.0, 0.0);
  const ScanMatchSummary m = ScanMatcher(o).Match(a.points, b.points, guess);
  ASSERT_TRUE(m.ok) << m.message;
  std::cout << m.BriefReport() << "\n";
  EXPECT_NEAR(m.T_ref_scan.x(), 0.3, 0.1);  // the guess, within the refinement's 2 cells
  EXPECT_NEAR(m.T_ref_scan.y(), 0.1, 0.01);
  EXPECT_NEAR(m.T_ref_scan.theta(), 0.02, 0.005);
}

TEST(ScanMatcher, InformationIsPositiveDefiniteAndGrowsWithStructure) {
  // The room (walls in every direction) constrains the pose in every
  // direction; the corridor leaves x loose. The information (inverse
  // covariance) is positive definite in both, and larger in the room along
  // the corridor's loose direction.
  const std::vector<Wall> room = Room();
  const std::vector<Wall> corridor = {{{-40.0, -1.0}, {40.0, -1.0}}, {{-40.0, 1.0}, {40.0, 1.0}}};
  const Pose2 T_a_b(0.1, 0.05, 0.02);
  const PreprocessedScan ra = PreprocessScan(Simulate(room, Pose2()), ScanFilterOptions());
  const PreprocessedScan rb = PreprocessScan(Simulate(room, T_a_b), ScanFilterOptions());
  const PreprocessedScan ca = PreprocessScan(Simulate(corridor, Pose2()), ScanFilterOptions());
  const PreprocessedScan cb = PreprocessScan(Simulate(corridor, T_a_b), ScanFilterOptions());
  const ScanMatchSummary mr = ScanMatcher().Match(ra.points, rb.points, Pose2());
  const ScanMatchSummary mc = ScanMatcher().Match(ca.points, cb.points, Pose2());
  ASSERT_TRUE(mr.ok && mc.ok);
  EXPECT_TRUE(mr.covariance_from_hessian) << mr.BriefReport();
  const Eigen::Matrix3d info_room = mr.covariance.inverse();
  const Eigen::Matrix3d info_corridor = mc.covariance.inverse();
  std::cout << "room information\n"
            << info_room << "\ncorridor information\n"
            << info_corridor << "\n";
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(info_room).eigenvalues().minCoeff(),
            0.0);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(info_corridor).eigenvalues().minCoeff(),
            0.0);
  EXPECT_GT(info_room(0, 0), 3.0 * info_corridor(0, 0));
  // Fewer points of the same room: less information.
  std::vector<Eigen::Vector2d> half;
  for (std::size_t i = 0; i < rb.points.size(); i += 2) half.push_back(rb.points[i]);
  const ScanMatchSummary mh = ScanMatcher().Match(ra.points, half, Pose2());
  ASSERT_TRUE(mh.ok);
  EXPECT_GT(info_room.trace(), mh.covariance.inverse().trace());
}

ScanMatcher::Options PointToLine(double resolution_m, double sigma_m) {
  ScanMatcher::Options o;
  o.resolution_m = resolution_m;
  o.sigma_m = sigma_m;
  o.search_window_m = 0.1;
  o.search_window_rad = 0.05;
  o.covariance = ScanCovariance::kPointToLine;
  return o;
}

TEST(ScanMatcher, PointToLineCovarianceIsDefinedWhereTheCostHessianIsNot) {
  // The online mapper's field (0.1 m cells, sigma 0.1 m): on a noise-free
  // room the cost Hessian by central differences is indefinite (its
  // covariance has a direction at the cap), the point-to-line form is not.
  const std::vector<Wall> room = Room();
  const PreprocessedScan a = PreprocessScan(Simulate(room, Pose2()), ScanFilterOptions());
  ScanMatcher::Options hessian = PointToLine(0.1, 0.1);
  hessian.covariance = ScanCovariance::kCostHessian;
  const Pose2 guess(0.02, -0.01, 0.005);
  const ScanMatchSummary mh = ScanMatcher(hessian).Match(a.points, a.points, guess);
  const ScanMatchSummary ml = ScanMatcher(PointToLine(0.1, 0.1)).Match(a.points, a.points, guess);
  ASSERT_TRUE(mh.ok && ml.ok);
  EXPECT_EQ(mh.T_ref_scan.x(), ml.T_ref_scan.x());  // the pose does not depend on it
  EXPECT_EQ(mh.T_ref_scan.theta(), ml.T_ref_scan.theta());
  EXPECT_FALSE(mh.covariance_from_hessian) << mh.covariance;
  EXPECT_TRUE(ml.covariance_from_hessian) << ml.covariance;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(ml.covariance);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  EXPECT_LT(std::sqrt(ml.covariance(0, 0)), 0.01);
  EXPECT_LT(std::sqrt(ml.covariance(2, 2)), 0.005);
}

TEST(ScanMatcher, PointToLineCovarianceMatchesTheScatterOfTheEstimates) {
  // 40 scans of the room with 1 cm range noise, each matched against the
  // noise-free scan from the same pose: the predicted standard deviations
  // agree with the spread of the estimates about their mean within a
  // factor of 2 (measured: 0.98, 0.99, 0.81 for x, y, theta). The mean
  // itself is off by a few mm (the voxel filter's centroids of a noisy scan
  // and the field's ripple), a bias no covariance describes.
  const std::vector<Wall> room = Room();
  const LaserScan exact = Simulate(room, Pose2());
  const PreprocessedScan ref = PreprocessScan(exact, ScanFilterOptions());
  std::vector<Eigen::Vector3d> estimates;
  Eigen::Vector3d predicted = Eigen::Vector3d::Zero();
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  const int n = 40;
  for (int k = 0; k < n; ++k) {
    LaserScan noisy = exact;
    for (double& r : noisy.ranges_m) r += noise(rng);
    const PreprocessedScan b = PreprocessScan(noisy, ScanFilterOptions());
    const ScanMatchSummary m =
        ScanMatcher(PointToLine(0.05, 0.05)).Match(ref.points, b.points, Pose2());
    ASSERT_TRUE(m.ok && m.covariance_from_hessian) << m.BriefReport();
    estimates.emplace_back(m.T_ref_scan.x(), m.T_ref_scan.y(), m.T_ref_scan.theta());
    predicted += m.covariance.diagonal() / n;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& e : estimates) mean += e / n;
  EXPECT_LT(mean.head<2>().norm(), 0.01);
  EXPECT_LT(std::abs(mean(2)), 0.002);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& e : estimates) scatter += (e - mean) * (e - mean).transpose() / (n - 1);
  for (int i = 0; i < 3; ++i) {
    const double ratio = std::sqrt(scatter(i, i) / predicted(i));
    std::cout << "spread / predicted sd, "
              << "xyt"[i] << ": " << ratio << "\n";
    EXPECT_GT(ratio, 0.5) << i << " scatter " << scatter(i, i) << " predicted " << predicted(i);
    EXPECT_LT(ratio, 2.0) << i << " scatter " << scatter(i, i) << " predicted " << predicted(i);
  }
}

TEST(ScanMatcher, PointToLineCovarianceIsLooseOnlyAlongACorridor) {
  const std::vector<Wall> corridor = {{{-40.0, -1.0}, {40.0, -1.0}}, {{-40.0, 1.0}, {40.0, 1.0}}};
  const PreprocessedScan a = PreprocessScan(Simulate(corridor, Pose2()), ScanFilterOptions());
  const PreprocessedScan b =
      PreprocessScan(Simulate(corridor, Pose2(0.0, 0.05, 0.01)), ScanFilterOptions());
  const ScanMatchSummary m =
      ScanMatcher(PointToLine(0.05, 0.05)).Match(a.points, b.points, Pose2());
  ASSERT_TRUE(m.ok) << m.message;
  EXPECT_NEAR(m.T_ref_scan.y(), 0.05, 0.01);
  // The walls' normals fix y and theta; nothing fixes x: the cap.
  EXPECT_FALSE(m.covariance_from_hessian);
  EXPECT_LT(std::sqrt(m.covariance(1, 1)), 0.01);
  EXPECT_LT(std::sqrt(m.covariance(2, 2)), 0.005);
  EXPECT_GT(m.covariance(0, 0), 1e5);
}

TEST(ScanMatcher, TooFewPointsIsANormalNoMatch) {
  const std::vector<Eigen::Vector2d> few = {{1.0, 0.0}, {0.0, 1.0}};
  const ScanMatchSummary m = ScanMatcher().Match(few, few, Pose2());
  EXPECT_FALSE(m.ok);
  EXPECT_NE(m.message.find("need at least 20"), std::string::npos) << m.message;
}

TEST(ScanMatcher, NonFiniteInputThrows) {
  std::vector<Eigen::Vector2d> pts(30, Eigen::Vector2d(1.0, 2.0));
  EXPECT_THROW((void)ScanMatcher().Match(pts, pts, Pose2(NAN, 0.0, 0.0)), InputError);
  pts[7].x() = INFINITY;
  try {
    (void)ScanMatcher().Match(
        std::vector<Eigen::Vector2d>(30, Eigen::Vector2d(1, 1)), pts, Pose2());
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scan point 7"), std::string::npos) << e.what();
  }
}

TEST(PreprocessScan, CountsEachDroppedBeamAndMergesVoxels) {
  LaserScan scan;
  scan.angle_min_rad = 0.0;
  scan.angle_increment_rad = 1e-3;
  scan.range_min_m = 0.01;
  scan.range_max_m = 50.0;
  // 0.05: too near (min 0.1); 50: no return; 40: too far (max 30);
  // 0.005: below the sensor minimum, no return; three beams 1e-3 rad apart
  // at 2 m fall into one 5 cm voxel.
  scan.ranges_m = {0.05, 50.0, 40.0, 0.005, 2.0, 2.0, 2.0};
  const PreprocessedScan p = PreprocessScan(scan, ScanFilterOptions());
  EXPECT_EQ(p.summary.beams, 7u);
  EXPECT_EQ(p.summary.too_near, 1u);
  EXPECT_EQ(p.summary.no_return, 2u);
  EXPECT_EQ(p.summary.too_far, 1u);
  EXPECT_EQ(p.summary.voxel_merged, 2u);
  ASSERT_EQ(p.points.size(), 1u);
  EXPECT_NEAR(p.points[0].x(), 2.0 * (std::cos(4e-3) + std::cos(5e-3) + std::cos(6e-3)) / 3, 1e-12);
  ScanFilterOptions no_voxel;
  no_voxel.voxel_size_m = 0.0;
  EXPECT_EQ(PreprocessScan(scan, no_voxel).points.size(), 3u);
}

TEST(PreprocessScan, RejectsBadScansAndOptions) {
  LaserScan scan;
  scan.angle_increment_rad = 0.01;
  scan.range_max_m = 10.0;
  scan.ranges_m = {1.0, NAN};
  EXPECT_THROW((void)PreprocessScan(scan, ScanFilterOptions()), InputError);
  scan.ranges_m = {1.0, 2.0};
  ScanFilterOptions bad;
  bad.max_range_m = 0.05;
  try {
    (void)PreprocessScan(scan, bad);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_range_m"), std::string::npos) << e.what();
  }
}

TEST(ScanMatcherOptions, DefaultsAreValidAndEachBadFieldIsRejected) {
  std::string why;
  EXPECT_TRUE(ScanMatcher::Options().IsValid(&why)) << why;
  EXPECT_TRUE(ScanFilterOptions().IsValid(&why)) << why;
  using O = ScanMatcher::Options;
  const std::vector<std::pair<std::function<void(O*)>, const char*>> cases = {
      {[](O* o) { o->resolution_m = 0.0; }, "resolution_m"},
      {[](O* o) { o->sigma_m = -1.0; }, "sigma_m"},
      {[](O* o) { o->search_window_m = NAN; }, "search_window_m"},
      {[](O* o) { o->search_window_rad = 4.0; }, "search_window_rad"},
      {[](O* o) { o->angular_step_rad = 0.0; }, "angular_step_rad"},
      {[](O* o) { o->coarse_factor = 0; }, "coarse_factor"},
      {[](O* o) { o->max_refine_iterations = 0; }, "max_refine_iterations"},
      {[](O* o) { o->min_points = 2; }, "min_points"},
      {[](O* o) { o->translation_delta_cost = -1.0; }, "translation_delta_cost"},
      {[](O* o) { o->rotation_delta_cost = NAN; }, "rotation_delta_cost"},
      {[](O* o) { o->covariance = static_cast<ScanCovariance>(7); }, "covariance"},
  };
  for (const auto& [change, field] : cases) {
    O o;
    change(&o);
    EXPECT_FALSE(o.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
    EXPECT_THROW(ScanMatcher{o}, std::invalid_argument);
  }
  ScanFilterOptions f;
  f.voxel_size_m = -0.1;
  EXPECT_FALSE(f.IsValid(&why));
  EXPECT_NE(why.find("voxel_size_m"), std::string::npos);
}

// Real Intel scans: the match must be closer to the reference relative pose
// than odometry is (the reference is read here as ground truth only).
TEST(ScanMatcher, BeatsOdometryOnConsecutiveIntelScans) {
  evaluation::CarmenReader::Options ro;
  ro.allow_time_regressions = true;
  const evaluation::CarmenLog log = evaluation::CarmenReader(ro).Read(
      bcm::testing::SharedData("slam/intel/intel_910_flaser_abs_time.log"));
  ASSERT_GE(log.scans.size(), 200u);
  const ScanMatcher matcher;
  double odo_t = 0, odo_r = 0, match_t = 0, match_r = 0;
  int pairs = 0;
  for (std::size_t i = 0; i + 1 < 200; i += 2) {
    const evaluation::CarmenScan& s0 = log.scans[i];
    const evaluation::CarmenScan& s1 = log.scans[i + 1];
    const Pose2 truth = s0.reference_T_world_base.between(s1.reference_T_world_base);
    const Pose2 odometry = s0.T_odom_base.between(s1.T_odom_base);
    const PreprocessedScan a = PreprocessScan(s0.scan, ScanFilterOptions());
    const PreprocessedScan b = PreprocessScan(s1.scan, ScanFilterOptions());
    const ScanMatchSummary m = matcher.Match(a.points, b.points, odometry);
    ASSERT_TRUE(m.ok) << i << ": " << m.message;
    const Pose2 e_odo = truth.between(odometry), e_match = truth.between(m.T_ref_scan);
    odo_t += e_odo.translation().norm();
    odo_r += std::abs(e_odo.theta());
    match_t += e_match.translation().norm();
    match_r += std::abs(e_match.theta());
    ++pairs;
  }
  std::cout << pairs << " Intel pairs, mean error vs reference: odometry " << odo_t / pairs << " m "
            << odo_r / pairs * 180 / M_PI << " deg; matcher " << match_t / pairs << " m "
            << match_r / pairs * 180 / M_PI << " deg\n";
  EXPECT_LT(match_t, odo_t);
  EXPECT_LT(match_r, odo_r);
}

}  // namespace
}  // namespace bcm::estimation

// The correlative stage of the scan matcher (estimation/src/slam/
// correlative_search.h): the likelihood field peaks on the reference, the
// sliding max bounds every block, the reference crop keeps what the window
// can reach, and the search finds a grid-aligned offset from the identity.
#include "slam/correlative_search.h"

#include <cmath>
#include <iostream>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

namespace bcm::estimation::internal {
namespace {

// Points every 2 cm on the walls of a 6 m x 4 m room with a 1 m inner wall:
// no symmetry.
std::vector<Eigen::Vector2d> RoomPoints() {
  std::vector<Eigen::Vector2d> out;
  auto wall = [&out](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const int n = static_cast<int>(std::ceil((b - a).norm() / 0.02));
    for (int i = 0; i <= n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
  };
  wall({-3.0, -2.0}, {3.0, -2.0});
  wall({3.0, -2.0}, {3.0, 2.0});
  wall({3.0, 2.0}, {-3.0, 2.0});
  wall({-3.0, 2.0}, {-3.0, -2.0});
  wall({1.0, -2.0}, {1.0, -1.0});
  return out;
}

TEST(LikelihoodGrid, PeaksOnTheReferenceAndBoundsByTheSlidingMax) {
  const std::vector<Eigen::Vector2d> reference = RoomPoints();
  const LikelihoodGrid field = BuildLikelihoodGrid(reference, 0.05, 0.05);
  ASSERT_GT(field.width, 0);
  ASSERT_EQ(field.values.size(), static_cast<std::size_t>(field.width) * field.height);
  // The cell nearest a reference point is within half a cell diagonal (< sigma) of it.
  const Eigen::Vector2d p = reference[10];
  const int ix = static_cast<int>(std::lround((p.x() - field.origin_x) / field.resolution));
  const int iy = static_cast<int>(std::lround((p.y() - field.origin_y) / field.resolution));
  EXPECT_GT(field.At(ix, iy), std::exp(-0.5));
  EXPECT_EQ(field.At(-1, 0), 0.0);
  EXPECT_EQ(field.At(0, field.height), 0.0);
  // The room's centre is 2 m from every wall.
  const int cx = static_cast<int>(std::lround(-field.origin_x / field.resolution));
  const int cy = static_cast<int>(std::lround(-field.origin_y / field.resolution));
  EXPECT_EQ(field.At(cx, cy), 0.0);

  const int k = 4;
  const LikelihoodGrid bound = SlidingMax(field, k);
  for (int y = 0; y < field.height; y += 7) {
    for (int x = 0; x < field.width; x += 5) {
      double m = 0.0;
      for (int b = 0; b < k; ++b) {
        for (int a = 0; a < k; ++a) m = std::max(m, field.At(x + a, y + b));
      }
      ASSERT_EQ(bound.At(x, y), m) << x << ", " << y;
    }
  }
}

TEST(ReferenceWithinReach, KeepsWhatTheWindowCanReach) {
  const std::vector<Eigen::Vector2d> reference = RoomPoints();
  // A scan of the left wall only, seen from the room's centre.
  std::vector<Eigen::Vector2d> points;
  for (const auto& p : reference) {
    if (p.x() == -3.0) points.push_back(p);
  }
  ScanMatcher::Options options;
  options.search_window_rad = 0.0;
  const std::vector<Eigen::Vector2d> kept =
      ReferenceWithinReach(reference, points, Pose2(), options);
  const double reach = options.search_window_m + 4.0 * options.sigma_m + options.resolution_m;
  EXPECT_LT(kept.size(), reference.size());
  std::size_t expected = 0;
  for (const auto& p : reference) expected += p.x() <= -3.0 + reach ? 1 : 0;
  EXPECT_EQ(kept.size(), expected);
  for (const auto& p : kept) EXPECT_LE(p.x(), -3.0 + reach);
}

TEST(CorrelativeSearch, FindsAGridAlignedOffsetFromTheIdentity) {
  const std::vector<Eigen::Vector2d> reference = RoomPoints();
  ScanMatcher::Options options;
  // On the search grid: 3 and -2 cells, 5 angular steps.
  const Pose2 T_ref_scan(
      3 * options.resolution_m, -2 * options.resolution_m, 5 * options.angular_step_rad);
  std::vector<Eigen::Vector2d> points;
  const Pose2 T_scan_ref = T_ref_scan.inverse();
  for (std::size_t i = 0; i < reference.size(); i += 3) points.push_back(T_scan_ref * reference[i]);
  const LikelihoodGrid field =
      BuildLikelihoodGrid(reference, options.resolution_m, options.sigma_m);
  const CorrelativeMatch m = CorrelativeSearch(field, points, Pose2(), options);
  std::cout << "truth (" << T_ref_scan.x() << ", " << T_ref_scan.y() << ", " << T_ref_scan.theta()
            << "), found (" << m.T_ref_scan.x() << ", " << m.T_ref_scan.y() << ", "
            << m.T_ref_scan.theta() << "), " << m.candidates_scored << " scored, "
            << m.blocks_pruned << " pruned\n";
  EXPECT_NEAR(m.T_ref_scan.x(), T_ref_scan.x(), 1e-9);
  EXPECT_NEAR(m.T_ref_scan.y(), T_ref_scan.y(), 1e-9);
  EXPECT_NEAR(m.T_ref_scan.theta(), T_ref_scan.theta(), 1e-9);
  EXPECT_GT(m.field_sum / points.size(), 0.8);
  EXPECT_GT(m.blocks_pruned, 0u);
  EXPECT_GT(m.candidates_scored, 0u);
}

}  // namespace
}  // namespace bcm::estimation::internal

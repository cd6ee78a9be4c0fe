#include "bcm/estimation/people/assignment.h"

#include <algorithm>
#include <functional>
#include <numeric>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace bcm::estimation {
namespace {

// Brute force over all injective maps rows -> columns or -1: the best
// (most pairs, then least cost).
std::pair<int, double> BruteForce(const Eigen::MatrixXd& cost) {
  const int rows = static_cast<int>(cost.rows()), cols = static_cast<int>(cost.cols());
  std::pair<int, double> best{-1, 0.0};
  std::vector<int> choice(rows, -1);
  std::vector<char> taken(cols, 0);
  std::function<void(int, int, double)> go = [&](int r, int pairs, double sum) {
    if (r == rows) {
      if (pairs > best.first || (pairs == best.first && sum < best.second - 1e-12)) {
        best = {pairs, sum};
      }
      return;
    }
    go(r + 1, pairs, sum);
    for (int c = 0; c < cols; ++c) {
      if (taken[c] || !std::isfinite(cost(r, c))) continue;
      taken[c] = 1;
      go(r + 1, pairs + 1, sum + cost(r, c));
      taken[c] = 0;
    }
  };
  go(0, 0, 0.0);
  return best;
}

std::pair<int, double> Score(const Eigen::MatrixXd& cost, const std::vector<int>& a) {
  int pairs = 0;
  double sum = 0.0;
  std::vector<int> seen;
  for (int r = 0; r < static_cast<int>(a.size()); ++r) {
    if (a[r] < 0) continue;
    EXPECT_TRUE(std::isfinite(cost(r, a[r]))) << "forbidden pair chosen";
    EXPECT_EQ(std::count(seen.begin(), seen.end(), a[r]), 0) << "column used twice";
    seen.push_back(a[r]);
    ++pairs;
    sum += cost(r, a[r]);
  }
  return {pairs, sum};
}

TEST(AssignmentTest, HandExample) {
  Eigen::MatrixXd cost(2, 3);
  cost << 0.1, 0.9, kForbidden, 0.5, 0.2, 0.3;
  EXPECT_EQ(SolveAssignment(cost), (std::vector<int>{0, 1}));
}

TEST(AssignmentTest, PrefersMorePairsOverLowerCost) {
  // Row 0 alone would take column 0 (cost 0), leaving row 1 unassigned;
  // two pairs (1 + 1) beat one.
  Eigen::MatrixXd cost(2, 2);
  cost << 0.0, 1.0, 1.0, kForbidden;
  EXPECT_EQ(SolveAssignment(cost), (std::vector<int>{1, 0}));
}

TEST(AssignmentTest, EmptyAndAllForbidden) {
  EXPECT_TRUE(SolveAssignment(Eigen::MatrixXd(0, 4)).empty());
  EXPECT_EQ(SolveAssignment(Eigen::MatrixXd(3, 0)), (std::vector<int>{-1, -1, -1}));
  Eigen::MatrixXd forbidden = Eigen::MatrixXd::Constant(2, 2, kForbidden);
  EXPECT_EQ(SolveAssignment(forbidden), (std::vector<int>{-1, -1}));
}

TEST(AssignmentTest, RejectsNanAndMinusInfinity) {
  Eigen::MatrixXd cost = Eigen::MatrixXd::Zero(2, 2);
  cost(1, 0) = std::nan("");
  EXPECT_THROW(SolveAssignment(cost), std::invalid_argument);
  cost(1, 0) = -kForbidden;
  EXPECT_THROW(SolveAssignment(cost), std::invalid_argument);
}

TEST(AssignmentTest, MatchesBruteForceOnRandomProblems) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> value(-2.0, 5.0);
  std::uniform_int_distribution<int> size(1, 6);
  std::bernoulli_distribution forbid(0.3);
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::MatrixXd cost(size(rng), size(rng));
    for (int r = 0; r < cost.rows(); ++r) {
      for (int c = 0; c < cost.cols(); ++c) cost(r, c) = forbid(rng) ? kForbidden : value(rng);
    }
    const auto expected = BruteForce(cost);
    const auto got = Score(cost, SolveAssignment(cost));
    ASSERT_EQ(got.first, expected.first) << "trial " << trial << "\n" << cost;
    ASSERT_NEAR(got.second, expected.second, 1e-9) << "trial " << trial << "\n" << cost;
  }
}

}  // namespace
}  // namespace bcm::estimation

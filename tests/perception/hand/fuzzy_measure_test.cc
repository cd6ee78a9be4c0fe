#include "bcm/perception/hand/fuzzy_measure.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm::perception {
namespace {

std::vector<double> RandomDensities(std::mt19937* rng, int n, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> g(n);
  for (double& x : g) x = u(*rng);
  return g;
}

// lambda solves (18) to rounding: |prod(1 + l g) - (1 + l)| is at the
// rounding level of the larger side. (When the root is within 1e-13 of -1,
// 1 + lambda as a double keeps only a few digits, so a relative test on
// 1 + lambda would test the rounding; near the root the residual's slope is
// about -1, so an absolute 1e-15 pins lambda to about 1e-15.)
bool SolvesEquation18(const std::vector<double>& g, double l) {
  double p = 1.0;
  for (double gi : g) p *= 1.0 + l * gi;
  return std::abs(p - (1.0 + l)) <= 1e-12 * std::max(p, 1.0 + l) + 1e-15;
}

std::vector<int> All(int n) {
  std::vector<int> a(n);
  std::iota(a.begin(), a.end(), 0);
  return a;
}

TEST(LambdaFuzzyMeasure, HandComputedPositiveLambda) {
  // (1 + .2l)(1 + .3l)(1 + .4l) = 1 + l  <=>  .024 l^2 + .26 l - .1 = 0.
  const double expected = (-0.26 + std::sqrt(0.26 * 0.26 + 4 * 0.024 * 0.1)) / (2 * 0.024);
  LambdaFuzzyMeasure m({0.2, 0.3, 0.4});
  EXPECT_NEAR(m.lambda(), expected, 1e-12);
  EXPECT_GT(m.lambda(), 0.0);
  // h = (0.9, 0.6, 0.3): A_(1) = {0}, A_(2) = {0, 1}, A_(3) = all.
  const double g2 = 0.2 + 0.3 + expected * 0.2 * 0.3;
  EXPECT_NEAR(m.Measure({0, 1}), g2, 1e-12);
  const std::vector<double> h = {0.9, 0.6, 0.3};
  // Sugeno: max(min(.9, .2), min(.6, g2), min(.3, 1)) = g2 (g2 ~ 0.522).
  EXPECT_NEAR(m.Integrate(h, FuzzyIntegral::kSugeno), g2, 1e-12);
  // Choquet: (.9 - .6) .2 + (.6 - .3) g2 + .3 * 1.
  EXPECT_NEAR(m.Integrate(h, FuzzyIntegral::kChoquet), 0.06 + 0.3 * g2 + 0.3, 1e-12);
}

TEST(LambdaFuzzyMeasure, HandComputedNegativeLambda) {
  // (1 + .5l)(1 + .6l)(1 + .7l) = 1 + l  <=>  .21 l^2 + 1.07 l + .8 = 0.
  const double expected = (-1.07 + std::sqrt(1.07 * 1.07 - 4 * 0.21 * 0.8)) / (2 * 0.21);
  LambdaFuzzyMeasure m({0.5, 0.6, 0.7});
  EXPECT_NEAR(m.lambda(), expected, 1e-12);
  EXPECT_GT(m.lambda(), -1.0);
  EXPECT_LT(m.lambda(), 0.0);
  EXPECT_NEAR(m.Measure({0, 1, 2}), 1.0, 1e-12);
  // h = (0.2, 0.8, 0.5): order 1, 2, 0: g({1}) = .6, g({1, 2}) = 1.3 + .42 l.
  const double g12 = 0.6 + 0.7 + expected * 0.42;
  const double sugeno = std::max({std::min(0.8, 0.6), std::min(0.5, g12), std::min(0.2, 1.0)});
  EXPECT_NEAR(m.Integrate({0.2, 0.8, 0.5}), sugeno, 1e-12);
}

TEST(SolveLambda, SignRuleAndNormalisation) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + trial % 21;
    const auto g = RandomDensities(&rng, n, 0.0, trial % 2 ? 0.9 : 2.0 / n);
    const double sum = std::accumulate(g.begin(), g.end(), 0.0);
    if (!HasLambdaMeasure(g)) continue;
    const double l = SolveLambda(g);
    if (sum > 1.0) {
      EXPECT_GT(l, -1.0);
      EXPECT_LT(l, 0.0);
    } else {
      EXPECT_GT(l, 0.0);
    }
    EXPECT_TRUE(SolvesEquation18(g, l)) << "lambda " << l;
    LambdaFuzzyMeasure m(g);
    EXPECT_NEAR(m.Measure(All(n)), 1.0, 1e-9) << "n " << n << " sum " << sum << " lambda " << l;
  }
}

TEST(SolveLambda, PaperLikeTwentyTwoDensitiesGiveLambdaNearMinusOne) {
  std::mt19937 rng(2019);
  for (int trial = 0; trial < 50; ++trial) {
    const auto g = RandomDensities(&rng, 22, 0.5, 0.9);
    LambdaFuzzyMeasure m(g);
    EXPECT_GT(m.lambda(), -1.0);
    EXPECT_LT(m.lambda(), 0.0);
    // Far above 1, the root is very close to -1 (the paper's -0.99999998).
    EXPECT_LT(m.lambda(), -0.999);
    EXPECT_NEAR(m.Measure(All(22)), 1.0, 1e-9);
    EXPECT_TRUE(SolvesEquation18(g, m.lambda())) << "lambda " << m.lambda();
  }
}

TEST(SolveLambda, SpecialCases) {
  EXPECT_EQ(SolveLambda({0.25, 0.25, 0.5}), 0.0);  // sum = 1: additive
  EXPECT_EQ(SolveLambda({1.0}), 0.0);
  EXPECT_EQ(SolveLambda({1.0, 0.0, 0.0}), 0.0);
  EXPECT_EQ(SolveLambda({1.0, 0.3, 0.6}), -1.0);  // a density of 1
  LambdaFuzzyMeasure one({1.0, 0.3, 0.6});
  EXPECT_NEAR(one.Measure({0, 1, 2}), 1.0, 1e-12);
  EXPECT_NEAR(one.Measure({1, 2}), 0.3 + 0.6 - 0.18, 1e-12);
  // Zero densities do not change the root.
  EXPECT_NEAR(SolveLambda({0.5, 0.6, 0.7, 0.0}), SolveLambda({0.5, 0.6, 0.7}), 1e-15);
  // Sums just off 1: tiny roots of the right sign, still normalised.
  for (double eps : {1e-10, -1e-10, 1e-6, -1e-6}) {
    const std::vector<double> g = {0.25, 0.25, 0.5 + eps};
    LambdaFuzzyMeasure m(g);
    EXPECT_EQ(m.lambda() < 0.0, eps > 0.0) << eps;
    EXPECT_LT(std::abs(m.lambda()), 1e3 * std::abs(eps)) << eps;
    EXPECT_NEAR(m.Measure({0, 1, 2}), 1.0, 1e-12) << eps;
  }
  // Two tiny densities: lambda is huge but the measure still reaches 1.
  LambdaFuzzyMeasure tiny({1e-4, 1e-4});
  EXPECT_GT(tiny.lambda(), 1e7);
  EXPECT_NEAR(tiny.Measure({0, 1}), 1.0, 1e-9);
}

TEST(SolveLambda, RejectsBadDensities) {
  try {
    SolveLambda({0.5, 1.5});
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("density 1 = 1.5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[0, 1]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SolveLambda({-0.1, 0.5}), InputError);
  EXPECT_THROW(SolveLambda({std::nan(""), 0.5}), InputError);
  EXPECT_THROW(SolveLambda({}), InputError);
  try {
    SolveLambda({0.0, 0.0, 0.0});
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("all 3 densities are 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SolveLambda({0.4, 0.0}), InputError);  // one nonzero below 1: g(all) < 1
  EXPECT_FALSE(HasLambdaMeasure({0.4, 0.0}));
  EXPECT_FALSE(HasLambdaMeasure({0.0}));
  EXPECT_TRUE(HasLambdaMeasure({0.4, 0.1}));
  EXPECT_TRUE(HasLambdaMeasure({1.0}));
}

TEST(LambdaFuzzyMeasure, MonotoneOverNestedSets) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    const int n = 2 + trial % 21;
    const auto g = RandomDensities(&rng, n, 0.01, 0.95);
    LambdaFuzzyMeasure m(g);
    std::vector<int> order = All(n);
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<int> subset;
    double previous = m.Measure(subset);
    EXPECT_EQ(previous, 0.0);
    for (int i : order) {
      subset.push_back(i);
      const double now = m.Measure(subset);
      EXPECT_GE(now, previous - 1e-15);
      EXPECT_LE(now, 1.0 + 1e-9);
      previous = now;
    }
    EXPECT_NEAR(previous, 1.0, 1e-9);
  }
}

TEST(LambdaFuzzyMeasure, IntegralIsPermutationInvariant) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const int n = 2 + trial % 21;
    auto g = RandomDensities(&rng, n, 0.05, 0.9);
    std::vector<double> h(n);
    for (double& x : h) x = u(rng);
    const double sugeno = LambdaFuzzyMeasure(g).Integrate(h, FuzzyIntegral::kSugeno);
    const double choquet = LambdaFuzzyMeasure(g).Integrate(h, FuzzyIntegral::kChoquet);
    std::vector<int> perm = All(n);
    std::shuffle(perm.begin(), perm.end(), rng);
    std::vector<double> gp(n), hp(n);
    for (int i = 0; i < n; ++i) {
      gp[i] = g[perm[i]];
      hp[i] = h[perm[i]];
    }
    EXPECT_NEAR(LambdaFuzzyMeasure(gp).Integrate(hp, FuzzyIntegral::kSugeno), sugeno, 1e-12);
    EXPECT_NEAR(LambdaFuzzyMeasure(gp).Integrate(hp, FuzzyIntegral::kChoquet), choquet, 1e-12);
    // Both lie between the smallest and the largest h.
    const auto [lo, hi] = std::minmax_element(h.begin(), h.end());
    EXPECT_GE(sugeno, *lo - 1e-12);
    EXPECT_LE(sugeno, *hi + 1e-12);
    EXPECT_GE(choquet, *lo - 1e-9);
    EXPECT_LE(choquet, *hi + 1e-9);
  }
}

TEST(LambdaFuzzyMeasure, AllEqualValuesIntegrateToThatValue) {
  std::mt19937 rng(3);
  const auto g = RandomDensities(&rng, 22, 0.5, 0.9);
  LambdaFuzzyMeasure m(g);
  for (double v : {0.0, 0.13, 0.5, 0.77, 1.0}) {
    const std::vector<double> h(22, v);
    EXPECT_NEAR(m.Integrate(h, FuzzyIntegral::kSugeno), v, 1e-12);
    EXPECT_NEAR(m.Integrate(h, FuzzyIntegral::kChoquet), v, 1e-9);
  }
}

TEST(LambdaFuzzyMeasure, RejectsBadArguments) {
  LambdaFuzzyMeasure m({0.5, 0.6, 0.7});
  EXPECT_THROW(m.Measure({0, 0}), InputError);
  EXPECT_THROW(m.Measure({3}), InputError);
  EXPECT_THROW(m.Measure({-1}), InputError);
  EXPECT_THROW(m.Integrate({0.5, 0.5}), InputError);
  EXPECT_THROW(m.Integrate({0.5, 1.5, 0.5}), InputError);
  EXPECT_THROW(m.Integrate({0.5, std::nan(""), 0.5}), InputError);
  EXPECT_THROW(LambdaFuzzyMeasure({0.5, 2.0}), InputError);
}

TEST(FuseWithMissing, RebuildsTheMeasureOverThePresentFeatures) {
  const std::vector<double> g = {0.2, 0.9, 0.2, 0.2};
  const std::vector<std::optional<double>> h = {0.9, std::nullopt, 0.8, 0.7};
  const auto fused = FuseWithMissing(h, g);
  ASSERT_TRUE(fused.has_value());
  const double direct = LambdaFuzzyMeasure({0.2, 0.2, 0.2}).Integrate({0.9, 0.8, 0.7});
  EXPECT_NEAR(*fused, direct, 1e-15);
  EXPECT_NEAR(*fused, 0.7, 1e-12);  // g(all present) = 1 reaches the smallest h
  // Not the same as counting the missing one as similarity 0.
  const double as_zero = LambdaFuzzyMeasure(g).Integrate({0.9, 0.0, 0.8, 0.7});
  EXPECT_GT(std::abs(*fused - as_zero), 0.05);
  const auto choquet = FuseWithMissing(h, g, FuzzyIntegral::kChoquet);
  ASSERT_TRUE(choquet.has_value());
  EXPECT_NEAR(
      *choquet,
      LambdaFuzzyMeasure({0.2, 0.2, 0.2}).Integrate({0.9, 0.8, 0.7}, FuzzyIntegral::kChoquet),
      1e-15);
}

TEST(FuseWithMissing, NotComputableWithoutAMeasure) {
  EXPECT_FALSE(FuseWithMissing({std::nullopt, std::nullopt}, {0.5, 0.6}).has_value());
  // Only one present feature, density below 1: no normalised measure.
  EXPECT_FALSE(FuseWithMissing({0.8, std::nullopt}, {0.5, 0.6}).has_value());
  EXPECT_FALSE(FuseWithMissing({0.8, 0.3}, {0.0, 0.0}).has_value());
  EXPECT_THROW(FuseWithMissing({0.8}, {0.5, 0.6}), InputError);
  EXPECT_THROW(FuseWithMissing({0.8, 1.2}, {0.5, 0.6}), InputError);
  EXPECT_THROW(FuseWithMissing({0.8, 0.2}, {0.5, -0.6}), InputError);
}

TEST(FuzzyIntegral, NamesRoundTrip) {
  for (auto k : {FuzzyIntegral::kSugeno, FuzzyIntegral::kChoquet}) {
    EXPECT_EQ(FuzzyIntegralFromString(ToString(k)), k);
  }
  EXPECT_THROW(FuzzyIntegralFromString("mean"), InputError);
}

}  // namespace
}  // namespace bcm::perception

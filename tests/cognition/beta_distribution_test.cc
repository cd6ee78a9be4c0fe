#include "bcm/cognition/beta_distribution.h"

#include <cmath>
#include <random>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm::cognition {
namespace {

TEST(BetaDistribution, KnownValues) {
  // Binomial identity: I_x(2, 3) = sum_{j=2}^{4} C(4, j) x^j (1 - x)^(4 - j).
  EXPECT_NEAR(RegularizedIncompleteBeta(2.0, 3.0, 0.4), 0.5248, 1e-14);
  // Arcsine distribution: I_x(1/2, 1/2) = 2 / pi asin(sqrt(x)).
  EXPECT_NEAR(
      RegularizedIncompleteBeta(0.5, 0.5, 0.3), 2.0 / M_PI * std::asin(std::sqrt(0.3)), 1e-14);
  for (double x : {0.001, 0.1, 0.5, 0.77, 0.999}) {
    EXPECT_NEAR(RegularizedIncompleteBeta(1.0, 1.0, x), x, 1e-14);
    EXPECT_NEAR(RegularizedIncompleteBeta(3.7, 1.0, x), std::pow(x, 3.7), 1e-13);
    EXPECT_NEAR(RegularizedIncompleteBeta(1.0, 2.5, x), 1.0 - std::pow(1.0 - x, 2.5), 1e-13);
  }
  // Symmetric shapes have their median at 1/2, also when very concentrated.
  for (double a : {0.05, 1.0, 7.0, 250.0, 1e5}) {
    EXPECT_NEAR(RegularizedIncompleteBeta(a, a, 0.5), 0.5, 1e-12) << a;
  }
  // scipy.special.betainc(5, 10, 0.2) = 0.30172...: check via the sum form.
  double sum = 0.0;  // I_x(5, 10) = sum_{j=5}^{14} C(14, j) x^j (1-x)^(14-j)
  for (int j = 5; j <= 14; ++j) {
    sum += std::tgamma(15.0) / (std::tgamma(j + 1.0) * std::tgamma(15.0 - j)) * std::pow(0.2, j) *
           std::pow(0.8, 14 - j);
  }
  EXPECT_NEAR(RegularizedIncompleteBeta(5.0, 10.0, 0.2), sum, 1e-13);
  // Larger shapes (long continued fractions): I_x(k, n - k + 1) =
  // P(Binomial(n, x) >= k), summed in logs.
  for (const auto& [n, k, x] : std::vector<std::tuple<int, int, double>>{
           {60, 20, 0.3}, {200, 150, 0.7}, {400, 5, 0.02}, {1000, 30, 0.025}}) {
    double tail = 0.0;
    for (int j = k; j <= n; ++j) {
      tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(j + 1.0) - std::lgamma(n - j + 1.0) +
                       j * std::log(x) + (n - j) * std::log1p(-x));
    }
    EXPECT_NEAR(RegularizedIncompleteBeta(k, n - k + 1.0, x), tail, 1e-10 * std::max(tail, 1e-3))
        << n << " " << k << " " << x;
  }
  EXPECT_EQ(RegularizedIncompleteBeta(2.0, 3.0, 0.0), 0.0);
  EXPECT_EQ(RegularizedIncompleteBeta(2.0, 3.0, 1.0), 1.0);
}

TEST(BetaDistribution, ReflectionSymmetry) {
  for (double a : {0.3, 2.0, 40.0}) {
    for (double b : {0.7, 5.0, 300.0}) {
      for (double x : {0.01, 0.2, 0.6, 0.95}) {
        EXPECT_NEAR(RegularizedIncompleteBeta(a, b, x),
                    1.0 - RegularizedIncompleteBeta(b, a, 1.0 - x),
                    1e-12);
      }
    }
  }
}

TEST(BetaDistribution, QuantileInvertsTheCdf) {
  for (double a : {0.02, 0.5, 1.0, 3.0, 80.0, 5000.5}) {
    for (double b : {0.05, 0.5, 2.0, 30.0, 12000.0}) {
      for (double p : {1e-6, 0.025, 0.3, 0.5, 0.9, 0.975, 1.0 - 1e-6}) {
        const double x = BetaQuantile(a, b, p);
        ASSERT_GE(x, 0.0);
        ASSERT_LE(x, 1.0);
        // x is the quantile to within one representable step: the CDF of
        // tiny shapes jumps across the doubles nearest 0 and 1.
        const double below = RegularizedIncompleteBeta(a, b, std::nextafter(x, 0.0));
        const double above = RegularizedIncompleteBeta(a, b, std::nextafter(x, 1.0));
        EXPECT_LE(below, p + 1e-9) << "a " << a << " b " << b << " p " << p << " x " << x;
        EXPECT_GE(above, p - 1e-9) << "a " << a << " b " << b << " p " << p << " x " << x;
        if (a >= 0.5 && b >= 0.5 && p >= 0.025 && p <= 0.975) {
          EXPECT_NEAR(RegularizedIncompleteBeta(a, b, x), p, 1e-9) << a << " " << b << " " << p;
        }
      }
    }
  }
  EXPECT_NEAR(BetaQuantile(4.0, 1.0, 0.3), std::pow(0.3, 0.25), 1e-13);
  EXPECT_NEAR(BetaQuantile(2.0, 3.0, 0.5248), 0.4, 1e-12);
  EXPECT_EQ(BetaQuantile(2.0, 3.0, 0.0), 0.0);
  EXPECT_EQ(BetaQuantile(2.0, 3.0, 1.0), 1.0);
}

// Reference quantile: plain bisection on the CDF (no guess, no Newton).
double BisectionQuantile(double a, double b, double p) {
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200 && hi - lo > 1e-17; ++i) {
    const double mid = 0.5 * (lo + hi);
    (RegularizedIncompleteBeta(a, b, mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(BetaDistribution, FastQuantileEqualsBisectionReference) {
  // The first guess, Halley steps and early stop must not change the
  // quantile beyond what the CDF itself resolves.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> log_shape(std::log(0.5), std::log(3000.0));
  std::uniform_real_distribution<double> prob(0.01, 0.99);
  for (int i = 0; i < 300; ++i) {
    const double a = std::exp(log_shape(rng)), b = std::exp(log_shape(rng)), p = prob(rng);
    const double x = BetaQuantile(a, b, p);
    const double ref = BisectionQuantile(a, b, p);
    // Both within the CDF's own rounding (about 1e-14 for shapes of 1e3).
    EXPECT_NEAR(RegularizedIncompleteBeta(a, b, x), p, 1e-12) << a << " " << b << " " << p;
    EXPECT_NEAR(x, ref, 1e-12 * std::max(ref, 1e-3)) << a << " " << b << " " << p;
  }
}

TEST(BetaDistribution, CentralIntervalEqualsTwoQuantiles) {
  for (double a : {0.3, 1.0, 6.5, 250.0}) {
    for (double b : {0.5, 2.0, 19.0, 4000.0}) {
      for (double level : {0.5, 0.9, 0.95}) {
        const BetaInterval ci = BetaCentralInterval(a, b, level);
        const double tail = 0.5 * (1.0 - level);
        EXPECT_EQ(ci.lower, BetaQuantile(a, b, tail));
        EXPECT_EQ(ci.upper, BetaQuantile(a, b, 1.0 - tail));
        EXPECT_LT(ci.lower, ci.upper);
      }
    }
  }
  EXPECT_THROW(BetaCentralInterval(1.0, 1.0, 1.0), InputError);
  EXPECT_THROW(BetaCentralInterval(0.0, 1.0, 0.9), InputError);
}

TEST(BetaDistribution, RejectsBadArguments) {
  EXPECT_THROW(RegularizedIncompleteBeta(0.0, 1.0, 0.5), InputError);
  EXPECT_THROW(RegularizedIncompleteBeta(1.0, -2.0, 0.5), InputError);
  EXPECT_THROW(RegularizedIncompleteBeta(1.0, 1.0, 1.5), InputError);
  EXPECT_THROW(RegularizedIncompleteBeta(1.0, 1.0, std::nan("")), InputError);
  EXPECT_THROW(BetaQuantile(INFINITY, 1.0, 0.5), InputError);
  try {
    BetaQuantile(1.0, 1.0, -0.1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("p = -0.1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bcm::cognition

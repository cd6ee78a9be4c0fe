#include "bcm/core/format.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace bcm {
namespace {

TEST(Format, NumberPrintsAsAStreamWithTheGivenDigits) {
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(1.0 / 3.0), "0.333333");
  EXPECT_EQ(FormatNumber(1e-7), "1e-07");
  EXPECT_EQ(FormatNumber(1000000), "1000000");  // an integer stays an integer
  EXPECT_EQ(FormatNumber(0.1, 17), "0.10000000000000001");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(FormatNumber(-std::numeric_limits<double>::infinity()), "-inf");
}

TEST(Format, SeventeenDigitsReadBackToTheSameDouble) {
  for (const double v : {0.1, 1.0 / 3.0, M_PI, 1e-300, 123456.789e10, -2.5e-17}) {
    std::istringstream in(FormatNumber(v, 17));
    double back = 0.0;
    in >> back;
    EXPECT_EQ(back, v) << FormatNumber(v, 17);
  }
}

TEST(Format, FixedAndPoint) {
  EXPECT_EQ(FormatFixed(3.14159, 2), "3.14");
  EXPECT_EQ(FormatFixed(-0.5, 0), "-0");
  EXPECT_EQ(FormatFixed(2.0, 3), "2.000");
  EXPECT_EQ(FormatPoint(Eigen::Vector2d(1.5, -2.0)), "(1.5, -2)");
}

}  // namespace
}  // namespace bcm

#include "bcm/core/option_check.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string FirstFailure(double a, int n, double p) {
  std::string why = "unchanged";
  OptionCheck check(&why);
  check.Positive("a_m", a);
  check.AtLeast("n", n, 1);
  check.InRange("p", p, 0.0, 1.0, "[0, 1]");
  return check.ok() ? "ok:" + why : why;
}

TEST(OptionCheck, PassesValidValuesAndLeavesTheMessageAlone) {
  EXPECT_EQ(FirstFailure(0.5, 1, 0.0), "ok:unchanged");
  EXPECT_EQ(FirstFailure(1e300, 7, 1.0), "ok:unchanged");
}

TEST(OptionCheck, NamesTheFirstFieldThatBreaksItsRule) {
  EXPECT_EQ(FirstFailure(0.0, 0, 2.0), "a_m 0 must be finite and > 0");
  EXPECT_EQ(FirstFailure(1.0, 0, 2.0), "n 0 must be >= 1");
  EXPECT_EQ(FirstFailure(1.0, 1, 2.0), "p 2 must be in [0, 1]");
  EXPECT_EQ(FirstFailure(1.0, 1, -0.25), "p -0.25 must be in [0, 1]");
}

TEST(OptionCheck, RejectsNanAndInfinityWhereTheRuleSaysFinite) {
  EXPECT_EQ(FirstFailure(kNan, 1, 0.5), "a_m nan must be finite and > 0");
  EXPECT_EQ(FirstFailure(kInf, 1, 0.5), "a_m inf must be finite and > 0");
  EXPECT_EQ(FirstFailure(1.0, 1, kNan), "p nan must be in [0, 1]");
  std::string why;
  EXPECT_FALSE(OptionCheck(&why).NonNegative("s", -kInf).ok());
  EXPECT_EQ(why, "s -inf must be finite and >= 0");
  EXPECT_FALSE(OptionCheck(&why).Finite("x", kNan).ok());
  EXPECT_EQ(why, "x nan must be finite");
  EXPECT_TRUE(OptionCheck(&why).NonNegative("s", 0.0).ok());
}

TEST(OptionCheck, OpenAndClosedEndsAreTheOnesNamed) {
  std::string why;
  EXPECT_TRUE(OptionCheck(&why).InLeftOpenRange("q", 1.0, 0.0, 1.0, "(0, 1]").ok());
  EXPECT_FALSE(OptionCheck(&why).InLeftOpenRange("q", 0.0, 0.0, 1.0, "(0, 1]").ok());
  EXPECT_EQ(why, "q 0 must be in (0, 1]");
  EXPECT_TRUE(OptionCheck(&why).InRightOpenRange("q", 0.0, 0.0, 1.0, "[0, 1)").ok());
  EXPECT_FALSE(OptionCheck(&why).InRightOpenRange("q", 1.0, 0.0, 1.0, "[0, 1)").ok());
  EXPECT_EQ(why, "q 1 must be in [0, 1)");
  EXPECT_FALSE(OptionCheck(&why).InOpenRange("q", 1.0, 0.0, 1.0, "(0, 1)").ok());
  EXPECT_FALSE(OptionCheck(&why).InOpenRange("q", 0.0, 0.0, 1.0, "(0, 1)").ok());
  EXPECT_TRUE(OptionCheck(&why).InOpenRange("q", 0.5, 0.0, 1.0, "(0, 1)").ok());
}

TEST(OptionCheck, TheGenericRuleAndANullMessage) {
  std::string why;
  OptionCheck check(&why);
  check.Rule(true, "a", 1, "never shown").Rule(false, "b_m", 2.5, "must be >= a_m (3)");
  check.Rule(false, "c", 3, "not reached: the first failure is kept");
  EXPECT_FALSE(check.ok());
  EXPECT_EQ(why, "b_m 2.5 must be >= a_m (3)");
  OptionCheck quiet(nullptr);
  EXPECT_FALSE(quiet.Positive("x", -1.0).ok());
}

struct Range {
  double lo = 0.0, hi = 1.0;
  bool IsValid(std::string* why) const {
    return OptionCheck(why).Finite("lo", lo).Rule(hi > lo, "hi", hi, "must be > lo").ok();
  }
};

TEST(OptionCheck, ThrowIfInvalidThrowsAnInputErrorWithThePrefix) {
  EXPECT_NO_THROW(ThrowIfInvalid(Range{}, "Range: "));
  try {
    ThrowIfInvalid(Range{0.0, -1.0}, "Range: ");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "Range: hi -1 must be > lo");
  }
  EXPECT_THROW(ThrowIfInvalid(Range{kNan, 1.0}, ""), std::invalid_argument);
}

TEST(OptionCheck, ThrowIfInvalidCanThrowThePlainInvalidArgument) {
  EXPECT_NO_THROW(ThrowIfInvalid<std::invalid_argument>(Range{}, "Range: "));
  try {
    ThrowIfInvalid<std::invalid_argument>(Range{0.0, -1.0}, "Range: ");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    FAIL() << "an InputError: " << e.what();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "Range: hi -1 must be > lo");
  }
}

TEST(OptionCheck, AStyleWritesThePrefixAndTheSeparators) {
  std::string why;
  EXPECT_FALSE(OptionCheck(&why, {"", " = "}).AtLeast("n", 0, 1).ok());
  EXPECT_EQ(why, "n = 0 must be >= 1");
  EXPECT_FALSE(OptionCheck(&why, {"Reader::Options: ", " = ", ": "}).NonNegative("s", -2.5).ok());
  EXPECT_EQ(why, "Reader::Options: s = -2.5: must be finite and >= 0");
  EXPECT_FALSE(OptionCheck(&why, {"Planner::Options: "}).Require(false, "text must be set").ok());
  EXPECT_EQ(why, "Planner::Options: text must be set");
  EXPECT_FALSE(OptionCheck(&why, {"Map::", " = ", ": ", 17}).Positive("w_m", -0.1).ok());
  EXPECT_EQ(why, "Map::w_m = -0.10000000000000001: must be finite and > 0");
}

TEST(OptionCheck, IntegerRangesPrintIntegers) {
  std::string why;
  EXPECT_TRUE(OptionCheck(&why).InRange("people", 100000, 1, 100000, "[1, 100000]").ok());
  EXPECT_FALSE(OptionCheck(&why).InRange("people", 1000000, 1, 100000, "[1, 100000]").ok());
  EXPECT_EQ(why, "people 1000000 must be in [1, 100000]");
  EXPECT_FALSE(OptionCheck(&why).InRange("people", 0, 1, 100000, "[1, 100000]").ok());
  EXPECT_EQ(why, "people 0 must be in [1, 100000]");
}

TEST(OptionCheck, FormatNumberPrintsAsAStream) {
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(1e6), "1e+06");
  EXPECT_EQ(FormatNumber(1.0 / 3.0), "0.333333");
  EXPECT_EQ(FormatNumber(-7), "-7");
}

TEST(OptionCheck, RequireAndNestedKeepTheFirstFailure) {
  std::string why;
  OptionCheck check(&why, {"Outer: "});
  check.Nested(Range{}, "range.").Require(true, "never shown");
  EXPECT_TRUE(check.ok());
  check.Nested(Range{0.0, -1.0}, "range.").Require(false, "not reached");
  EXPECT_FALSE(check.ok());
  EXPECT_EQ(why, "Outer: range.hi -1 must be > lo");
  EXPECT_FALSE(OptionCheck(nullptr).Nested(Range{kNan, 1.0}, "range: ").ok());
}

}  // namespace
}  // namespace bcm

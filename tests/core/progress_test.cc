// The progress line of long runs (core/progress.h): what it prints on
// stderr when enabled, nothing when not.
#include "bcm/core/progress.h"

#include <iostream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace bcm {
namespace {

// Runs `f` with std::cerr captured.
template <typename F>
std::string Captured(F f) {
  std::ostringstream out;
  std::streambuf* old = std::cerr.rdbuf(out.rdbuf());
  f();
  std::cerr.rdbuf(old);
  return out.str();
}

TEST(ProgressLine, ShowsThePercentageTheRateAndTheTimeLeft) {
  const std::string s = Captured([] {
    ProgressLine p("smooth", true, 0.0);
    p.Update(30.0, 120.0);
    p.Update(60.0, 120.0);
    p.Finish();
  });
  EXPECT_NE(s.find("\rsmooth: 30 / 120 s (25%)"), std::string::npos) << s;
  EXPECT_NE(s.find("\rsmooth: 60 / 120 s (50%)"), std::string::npos) << s;
  EXPECT_NE(s.find("x real time"), std::string::npos) << s;
  EXPECT_NE(s.find(" s left"), std::string::npos) << s;
  EXPECT_EQ(s.back(), '\n');
}

TEST(ProgressLine, WithoutATotalShowsTheSecondsDoneAndTheRate) {
  const std::string s = Captured([] {
    ProgressLine p("tour_guide", true, 0.0);
    p.Update(12.0, 0.0);
    p.Finish();
  });
  EXPECT_NE(s.find("tour_guide: 12 s, "), std::string::npos) << s;
  EXPECT_EQ(s.find("left"), std::string::npos) << s;
}

TEST(ProgressLine, DisabledOrRateLimitedItPrintsNothingMore) {
  EXPECT_TRUE(Captured([] {
                ProgressLine p("x", false, 0.0);
                p.Update(1.0, 2.0);
                p.Finish();
              }).empty());
  const std::string s = Captured([] {
    ProgressLine p("x", true, 3600.0);
    p.Update(1.0, 10.0);
    p.Update(2.0, 10.0);  // within the hour: not printed
  });
  EXPECT_EQ(s.find("2 / 10"), std::string::npos) << s;
  EXPECT_NE(s.find("1 / 10"), std::string::npos) << s;
}

}  // namespace
}  // namespace bcm

#include "bcm/estimation/people/person_detection.h"

#include <cmath>

#include <gtest/gtest.h>

namespace bcm::estimation {
namespace {

TEST(PersonDetectionTest, DefaultIsValid) { EXPECT_EQ(ValidateDetection(PersonDetection{}), ""); }

TEST(PersonDetectionTest, EachRuleNamesFieldAndValue) {
  PersonDetection d;
  d.p_base.x() = std::nan("");
  EXPECT_NE(ValidateDetection(d).find("p_base"), std::string::npos);
  d = {};
  d.t = INFINITY;
  EXPECT_NE(ValidateDetection(d).find("t = inf"), std::string::npos);
  d = {};
  d.covariance_base << 0.01, 0.02, 0.02, 0.01;  // indefinite
  EXPECT_NE(ValidateDetection(d).find("positive definite"), std::string::npos);
  d = {};
  d.covariance_base << 0.01, 0.005, 0.0, 0.01;  // not symmetric
  EXPECT_NE(ValidateDetection(d).find("covariance_base"), std::string::npos);
  d = {};
  d.confidence = 0.0;
  EXPECT_NE(ValidateDetection(d).find("confidence = 0"), std::string::npos);
  d = {};
  d.body = perception::BodyProbabilities{0.5, 0.6, -0.1};
  EXPECT_NE(ValidateDetection(d).find("body[2]"), std::string::npos);
  d.body = perception::BodyProbabilities{0.5, 0.4, 0.0};
  EXPECT_NE(ValidateDetection(d).find("sum to 0.9"), std::string::npos);
  d.body = perception::BodyProbabilities{0.5, 0.4, 0.1};
  EXPECT_EQ(ValidateDetection(d), "");
}

TEST(PersonDetectionTest, SourceNames) {
  EXPECT_EQ(ToString(DetectionSource::kLegPair), "leg_pair");
  EXPECT_EQ(ToString(DetectionSource::kCamera), "camera");
}

}  // namespace
}  // namespace bcm::estimation

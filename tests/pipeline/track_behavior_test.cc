// Behavior as part of the track (pipeline/track_behavior.h): the Bayes
// filter's step, the class-set check, the per-track streams.
#include "bcm/pipeline/track_behavior.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

#include "pipeline_testing.h"

namespace bcm::pipeline {
namespace {

using perception::BodyProbabilities;

Eigen::VectorXd Q(double stand, double sit, double pick_up) {
  Eigen::VectorXd q(3);
  q << stand, sit, pick_up;
  return q;
}

const BodyProbabilities kUniform{1.0 / 3, 1.0 / 3, 1.0 / 3};

TEST(FilterBodyBelief, RepeatedEvidenceGrowsMoreCertainThanOneWindow) {
  BodyProbabilities b = kUniform;
  b = FilterBodyBelief(b, Q(0.6, 0.3, 0.1), 0.0, 0.05, 0.2);
  // One window of a 5-frame stream counts a fifth: less certain than q.
  EXPECT_GT(b[0], 1.0 / 3);
  EXPECT_LT(b[0], 0.6);
  for (int i = 0; i < 25; ++i) b = FilterBodyBelief(b, Q(0.6, 0.3, 0.1), 0.2, 0.05, 0.2);
  EXPECT_GT(b[0], 0.9);
  EXPECT_NEAR(b[0] + b[1] + b[2], 1.0, 1e-12);
}

TEST(FilterBodyBelief, APersonWhoSitsDownIsFollowedWithinSecondsNotOneFrame) {
  BodyProbabilities b = kUniform;
  for (int i = 0; i < 50; ++i) b = FilterBodyBelief(b, Q(0.9, 0.05, 0.05), 0.2, 0.05, 0.2);
  ASSERT_GT(b[0], 0.99);
  // The network now says sit, frame after frame (5 fps).
  int windows = 0;
  while (b[1] <= b[0] && windows < 100) {
    b = FilterBodyBelief(b, Q(0.05, 0.9, 0.05), 0.2, 0.05, 0.2);
    ++windows;
  }
  EXPECT_GT(windows, 1);   // one odd window does not flip the belief
  EXPECT_LE(windows, 15);  // but three seconds of sitting do
}

TEST(FilterBodyBelief, ALongGapForgetsThePastBelief) {
  BodyProbabilities b{0.98, 0.01, 0.01};
  const BodyProbabilities soon = FilterBodyBelief(b, Q(0.2, 0.7, 0.1), 0.2, 0.05, 1.0);
  const BodyProbabilities later = FilterBodyBelief(b, Q(0.2, 0.7, 0.1), 600.0, 0.05, 1.0);
  EXPECT_GT(soon[0], soon[1]);
  // After 10 minutes the prediction is uniform: the window alone decides.
  EXPECT_NEAR(later[1], 0.7, 1e-6);
  // Rate 0: a behavior never changes, the evidence only accumulates.
  const BodyProbabilities frozen = FilterBodyBelief(b, Q(0.2, 0.7, 0.1), 600.0, 0.0, 1.0);
  EXPECT_GT(frozen[0], frozen[1]);
}

TEST(FilterBodyBelief, AZeroOutputDoesNotRuleABehaviorOutForEver) {
  BodyProbabilities b = FilterBodyBelief(kUniform, Q(1.0, 0.0, 0.0), 0.2, 0.05, 1.0);
  EXPECT_GT(b[1], 0.0);
  for (int i = 0; i < 40; ++i) b = FilterBodyBelief(b, Q(0.01, 0.98, 0.01), 0.2, 0.05, 1.0);
  EXPECT_GT(b[1], 0.9);
}

TEST(FilterBodyBelief, BadInputIsRefused) {
  EXPECT_THROW(FilterBodyBelief(kUniform, Q(0.5, 0.5, 0.0), -0.1, 0.05, 0.2), InputError);
  EXPECT_THROW(FilterBodyBelief(kUniform, Q(0.5, 0.5, NAN), 0.1, 0.05, 0.2), InputError);
  EXPECT_THROW(FilterBodyBelief(kUniform, Q(0.0, 0.0, 0.0), 0.1, 0.05, 0.2), InputError);
  EXPECT_THROW(FilterBodyBelief(kUniform, Eigen::VectorXd::Ones(2), 0.1, 0.05, 0.2), InputError);
}

perception::BodyModel RandomModel(std::vector<std::string> classes) {
  return testing::RandomBodyModel(std::move(classes));
}

TEST(CheckBodyModelClasses, AModelOfOtherClassesIsRefusedNamingBothSets) {
  EXPECT_NO_THROW(CheckBodyModelClasses(RandomModel({"stand", "sit", "pick_up"}), "m"));
  try {
    CheckBodyModelClasses(RandomModel({"sitDown", "standUp", "pickUp"}), "model.bcmbody");
    FAIL() << "a UTKinect transition model was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("model.bcmbody"), std::string::npos) << what;
    EXPECT_NE(what.find("sitDown, standUp, pickUp"), std::string::npos) << what;
    EXPECT_NE(what.find("stand, sit, pick_up"), std::string::npos) << what;
  }
  std::vector<std::string> ten;
  for (int i = 0; i < 10; ++i) ten.push_back("c" + std::to_string(i));
  EXPECT_THROW(TrackBehaviors(RandomModel(ten), {}), InputError);
  // The right names in another order would read sit as stand.
  EXPECT_THROW(CheckBodyModelClasses(RandomModel({"sit", "stand", "pick_up"}), "m"), InputError);
}

// A standing person's COCO-18 skeleton (pixels), moved by `dx`.
perception::Skeleton2D Person(double dx) {
  perception::Skeleton2D s;
  const double xy[perception::kNumCoco18][2] = {{320, 100},
                                                {320, 140},
                                                {290, 140},
                                                {280, 190},
                                                {275, 240},
                                                {350, 140},
                                                {360, 190},
                                                {365, 240},
                                                {305, 250},
                                                {300, 330},
                                                {300, 410},
                                                {335, 250},
                                                {340, 330},
                                                {340, 410},
                                                {315, 95},
                                                {325, 95},
                                                {310, 98},
                                                {330, 98}};
  for (int j = 0; j < perception::kNumCoco18; ++j) {
    s.keypoints[j].p = Eigen::Vector2d(xy[j][0] + dx, xy[j][1]);
    s.keypoints[j].confidence = 0.9;
  }
  return s;
}

TEST(TrackBehaviors, EachTrackHasItsOwnWindowAndBelief) {
  TrackBehaviors::Options o;
  o.max_gap_s = 0.3;
  TrackBehaviors b(RandomModel({"stand", "sit", "pick_up"}), o);
  EXPECT_EQ(b.Find(1), nullptr);
  int classified = 0;
  for (int i = 0; i < 12; ++i) {
    const double t = 0.2 * i;
    classified += b.Push(1, Person(i), t).has_value();
    if (i < 6) (void)b.Push(2, Person(-i), t);
  }
  // A 5-frame window: the 5th frame completes the first.
  EXPECT_EQ(classified, 12 - 4);
  ASSERT_NE(b.Find(1), nullptr);
  EXPECT_EQ(b.Find(1)->windows, 8);
  EXPECT_EQ(b.Find(2)->windows, 2);
  EXPECT_EQ(b.tracks_classified(), 2);
  EXPECT_EQ(b.windows_classified(), 10);
  const auto& p = b.Find(1)->belief;
  EXPECT_NEAR(p[0] + p[1] + p[2], 1.0, 1e-12);
  // A gap restarts the track's window and belief.
  EXPECT_FALSE(b.Push(1, Person(0), 10.0).has_value());
  EXPECT_EQ(b.Find(1)->windows, 0);
  EXPECT_FALSE(b.Find(1)->classified_s.has_value());
  // An earlier or repeated frame time is refused, the track unchanged.
  EXPECT_THROW(b.Push(1, Person(0), 10.0), InputError);
  EXPECT_THROW(b.Push(1, Person(0), NAN), InputError);
  EXPECT_DOUBLE_EQ(b.Find(1)->last_seen_s, 10.0);
  // Forget: tracks last seen long ago go.
  b.Forget(10.0, 5.0);
  EXPECT_EQ(b.Find(2), nullptr);
  EXPECT_NE(b.Find(1), nullptr);
}

TEST(TrackBehaviors, OptionsAreValidated) {
  const auto model = RandomModel({"stand", "sit", "pick_up"});
  TrackBehaviors::Options o;
  o.evidence_exponent = 0.0;
  EXPECT_THROW(TrackBehaviors(model, o), std::invalid_argument);
  o = {};
  o.switch_rate_hz = -1.0;
  EXPECT_THROW(TrackBehaviors(model, o), std::invalid_argument);
  o = {};
  o.max_gap_s = 0.0;
  EXPECT_THROW(TrackBehaviors(model, o), std::invalid_argument);
}

}  // namespace
}  // namespace bcm::pipeline

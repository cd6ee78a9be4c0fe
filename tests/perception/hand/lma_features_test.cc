#include "bcm/perception/hand/lma_features.h"

#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bcm/core/error.h"

namespace bcm::perception {
namespace {

using F = LmaFeature;

double Value(const LmaFrame& f, LmaFeature k) {
  const auto& v = f.values[static_cast<int>(k)];
  EXPECT_TRUE(v.has_value()) << ToString(k);
  return v.value_or(-1e9);
}
bool Has(const LmaFrame& f, LmaFeature k) { return f.values[static_cast<int>(k)].has_value(); }

// A facing person: shoulders 40 px apart, trunk (neck to hip centre) 80 px.
Skeleton2D Person() {
  Skeleton2D s;
  s.Set(Coco18::kNose, {320, 70}, 0.9);
  s.Set(Coco18::kNeck, {320, 100}, 0.9);
  s.Set(Coco18::kRShoulder, {300, 100}, 0.9);
  s.Set(Coco18::kLShoulder, {340, 100}, 0.9);
  s.Set(Coco18::kRElbow, {290, 130}, 0.9);
  s.Set(Coco18::kLElbow, {350, 130}, 0.9);
  s.Set(Coco18::kRWrist, {280, 160}, 0.9);
  s.Set(Coco18::kLWrist, {360, 60}, 0.9);
  s.Set(Coco18::kRHip, {310, 180}, 0.9);
  s.Set(Coco18::kLHip, {330, 180}, 0.9);
  s.Set(Coco18::kREar, {312, 68}, 0.9);
  s.Set(Coco18::kLEar, {328, 72}, 0.9);
  return s;
}

TEST(LmaFeatureExtractor, StaticFeaturesMatchHandComputedValues) {
  LmaFeatureExtractor extractor;
  const LmaFrame f = extractor.Add(0.0, Person());
  const double w = 40.0, b = 80.0;
  EXPECT_NEAR(Value(f, F::kRHandRShoulderDistance), std::hypot(20, 60) / w, 1e-12);
  EXPECT_NEAR(Value(f, F::kLHandLShoulderDistance), std::hypot(20, 40) / w, 1e-12);
  EXPECT_NEAR(Value(f, F::kRElbowRShoulderDistance), std::hypot(10, 30) / w, 1e-12);
  EXPECT_NEAR(Value(f, F::kLElbowLShoulderDistance), std::hypot(10, 30) / w, 1e-12);
  EXPECT_NEAR(Value(f, F::kHandHandDistance), std::hypot(80, 100) / w, 1e-12);
  EXPECT_NEAR(Value(f, F::kRHandHeadDistance), std::hypot(40, 90) / w, 1e-12);
  EXPECT_NEAR(Value(f, F::kLHandHeadDistance), std::hypot(40, 10) / w, 1e-12);
  EXPECT_NEAR(Value(f, F::kRHandRHipDistance), std::hypot(30, 20) / w, 1e-12);
  EXPECT_NEAR(Value(f, F::kLHandLHipDistance), std::hypot(30, 120) / w, 1e-12);
  EXPECT_NEAR(Value(f, F::kRHandHeight), (180.0 - 160.0) / b, 1e-12);
  EXPECT_NEAR(Value(f, F::kLHandHeight), (180.0 - 60.0) / b, 1e-12);
  const double dr = std::hypot(40, 60), dl = std::hypot(40, 40);  // to (320, 100)
  EXPECT_NEAR(Value(f, F::kHandsShoulderCentreRatio), dr / (dr + dl), 1e-12);
  // Triangle (280,160), (360,60), (320,70): |cross| / 2.
  const double tri = 0.5 * std::abs((360 - 280) * (70 - 160) - (60 - 160) * (320 - 280));
  EXPECT_NEAR(Value(f, F::kHandsHeadArea), tri / (w * b), 1e-12);
  // Hull of (280,160), (360,60), (310,180), (330,180) by the shoelace formula
  // in hull order (280,160) -> (310,180) -> (330,180) -> (360,60).
  const double xs[] = {280, 310, 330, 360}, ys[] = {160, 180, 180, 60};
  double twice = 0.0;
  for (int i = 0; i < 4; ++i) twice += xs[i] * ys[(i + 1) % 4] - xs[(i + 1) % 4] * ys[i];
  EXPECT_NEAR(Value(f, F::kHandsHipsArea), 0.5 * std::abs(twice) / (w * b), 1e-12);
  // One frame: no derivative.
  for (auto k : {F::kRHandVelocity, F::kLHandAcceleration, F::kRHandJerk, F::kLHipJerk}) {
    EXPECT_FALSE(Has(f, k)) << ToString(k);
  }
  EXPECT_EQ(f.NumPresent(), 22 - 8);
}

TEST(LmaFeatureExtractor, DerivativesUseTimestampsNotFrameCounts) {
  // Right wrist x(t) = 280 + 0.5 a t^2 with a = 80 px/s^2 = 2 w/s^2, on an
  // irregular clock: divided differences are exact for a quadratic.
  const double a = 80.0;
  const std::vector<double> t = {0.0, 0.2, 0.5, 0.6, 0.9, 1.3};
  LmaFeatureExtractor extractor;
  std::vector<LmaFrame> frames;
  for (double ti : t) {
    Skeleton2D s = Person();
    s.Set(Coco18::kRWrist, {280 + 0.5 * a * ti * ti, 160}, 0.9);
    frames.push_back(extractor.Add(ti, s));
  }
  for (std::size_t k = 1; k < t.size(); ++k) {
    // The velocity of a quadratic over [t_{k-1}, t_k] is a * midpoint.
    EXPECT_NEAR(Value(frames[k], F::kRHandVelocity), a * 0.5 * (t[k] + t[k - 1]) / 40.0, 1e-9);
    EXPECT_NEAR(Value(frames[k], F::kLHandVelocity), 0.0, 1e-12);  // left wrist still
  }
  for (std::size_t k = 2; k < t.size(); ++k) {
    EXPECT_NEAR(Value(frames[k], F::kRHandAcceleration), a / 40.0, 1e-9);
  }
  for (std::size_t k = 3; k < t.size(); ++k) {
    EXPECT_NEAR(Value(frames[k], F::kRHandJerk), 0.0, 1e-8);
  }
  EXPECT_FALSE(Has(frames[2], F::kRHandJerk));
}

TEST(LmaFeatureExtractor, JerkOfACubicOnAUniformClock) {
  // Hip y(t) = c t^3 / 6 with c = 120 px/s^3 = 3 w/s^3 (both hips move).
  const double c = 120.0;
  LmaFeatureExtractor extractor;
  LmaFrame last;
  for (int k = 0; k < 6; ++k) {
    const double t = 0.2 * k;
    Skeleton2D s = Person();
    s.Set(Coco18::kRHip, {310, 180 + c * t * t * t / 6.0}, 0.9);
    s.Set(Coco18::kLHip, {330, 180 + c * t * t * t / 6.0}, 0.9);
    last = extractor.Add(t, s);
  }
  EXPECT_NEAR(Value(last, F::kRHipJerk), c / 40.0, 1e-6);
  EXPECT_NEAR(Value(last, F::kLHipJerk), c / 40.0, 1e-6);
  EXPECT_NEAR(Value(last, F::kRHandJerk), 0.0, 1e-9);
}

TEST(LmaFeatureExtractor, MissingKeypointsGiveMissingFeaturesNeverZeros) {
  LmaFeatureExtractor extractor;
  ASSERT_EQ(extractor.Add(0.0, Person()).NumPresent(), 14);
  Skeleton2D s = Person();
  s.SetMissing(Coco18::kRWrist);
  const LmaFrame f = extractor.Add(0.2, s);
  for (auto k : {F::kRHandRShoulderDistance,
                 F::kHandHandDistance,
                 F::kRHandHeadDistance,
                 F::kRHandRHipDistance,
                 F::kRHandVelocity,
                 F::kRHandHeight,
                 F::kHandsShoulderCentreRatio,
                 F::kHandsHeadArea,
                 F::kHandsHipsArea}) {
    EXPECT_FALSE(Has(f, k)) << ToString(k);
  }
  EXPECT_TRUE(Has(f, F::kLHandVelocity));
  EXPECT_TRUE(Has(f, F::kRElbowRShoulderDistance));
  // The wrist comes back: its velocity needs two frames in which it is seen.
  const LmaFrame back = extractor.Add(0.4, Person());
  EXPECT_TRUE(Has(back, F::kRHandRShoulderDistance));
  EXPECT_FALSE(Has(back, F::kRHandVelocity));
  EXPECT_TRUE(Has(back, F::kLHandAcceleration));
}

TEST(LmaFeatureExtractor, ZeroShoulderWidthMakesDistancesMissing) {
  Skeleton2D s = Person();
  s.Set(Coco18::kLShoulder, {300, 100}, 0.9);  // on top of the right one
  LmaFeatureExtractor extractor;
  const LmaFrame f = extractor.Add(0.0, s);
  for (int k = 0; k <= static_cast<int>(F::kLHandLHipDistance); ++k) {
    EXPECT_FALSE(f.values[k].has_value()) << ToString(static_cast<LmaFeature>(k));
  }
  EXPECT_FALSE(Has(f, F::kHandsHeadArea));
  // Hand heights are normalised by the trunk, not the shoulders.
  EXPECT_TRUE(Has(f, F::kRHandHeight));
}

TEST(LmaFeatureExtractor, HeadFallsBackToTheEarsThenMissing) {
  Skeleton2D s = Person();
  s.SetMissing(Coco18::kNose);
  LmaFeatureExtractor extractor;
  const LmaFrame f = extractor.Add(0.0, s);
  // Ear midpoint (320, 70), the nose's place.
  EXPECT_NEAR(Value(f, F::kRHandHeadDistance), std::hypot(40, 90) / 40.0, 1e-12);
  s.SetMissing(Coco18::kLEar);
  const LmaFrame g = extractor.Add(0.2, s);
  EXPECT_FALSE(Has(g, F::kRHandHeadDistance));
  EXPECT_FALSE(Has(g, F::kHandsHeadArea));
}

TEST(LmaFeatureExtractor, LongStepBreaksTheDerivativeHistory) {
  LmaFeatureExtractor::Options o;
  o.max_step_s = 0.3;
  LmaFeatureExtractor extractor(o);
  (void)extractor.Add(0.0, Person());
  EXPECT_TRUE(Has(extractor.Add(0.2, Person()), F::kRHandVelocity));
  EXPECT_FALSE(Has(extractor.Add(0.6, Person()), F::kRHandVelocity));
  EXPECT_EQ(extractor.history_size(), 1u);
}

TEST(LmaFeatureExtractor, RandomSkeletonsNeverGiveNonFiniteValues) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> px(0.0, 640.0);
  std::bernoulli_distribution present(0.8);
  LmaFeatureExtractor extractor;
  int values = 0;
  for (int k = 0; k < 500; ++k) {
    Skeleton2D s;
    for (int j = 0; j < kNumCoco18; ++j) {
      // Coarse grid so that coincident keypoints (zero widths) happen.
      if (present(rng))
        s.keypoints[j] = {{std::round(px(rng) / 160) * 160, std::round(px(rng) / 160) * 120}, 0.5};
    }
    const LmaFrame f = extractor.Add(0.2 * k, s);
    for (const auto& v : f.values) {
      if (v) {
        EXPECT_TRUE(std::isfinite(*v));
        ++values;
      }
    }
  }
  EXPECT_GT(values, 1000);
}

TEST(LmaFeatureExtractor, RejectsBadTimesAndSkeletonsWithoutChangingState) {
  LmaFeatureExtractor extractor;
  (void)extractor.Add(1.0, Person());
  (void)extractor.Add(1.2, Person());
  try {
    (void)extractor.Add(1.2, Person());
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("strictly increase"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)extractor.Add(1.1, Person()), InputError);
  EXPECT_THROW((void)extractor.Add(std::nan(""), Person()), InputError);
  Skeleton2D bad = Person();
  bad[Coco18::kNeck].confidence = 2.0;
  EXPECT_THROW((void)extractor.Add(1.4, bad), InputError);
  EXPECT_EQ(extractor.history_size(), 2u);
  // Still continues from 1.2 s: the velocity is there at once.
  EXPECT_TRUE(Has(extractor.Add(1.4, Person()), F::kRHandVelocity));
}

TEST(LmaFeatureExtractor, OptionsDefaultsValidAndBadRejected) {
  std::string why;
  EXPECT_TRUE(LmaFeatureExtractor::Options{}.IsValid(&why));
  LmaFeatureExtractor::Options o;
  o.max_step_s = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_step_s"), std::string::npos);
  EXPECT_THROW(LmaFeatureExtractor{o}, std::invalid_argument);
}

TEST(ExtractLmaFeatures, NamesTheBadFrame) {
  try {
    (void)ExtractLmaFeatures({0.0, 0.2, 0.2}, {Person(), Person(), Person()});
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)ExtractLmaFeatures({0.0}, {}), InputError);
}

TEST(LmaFeature, NamesAndUnits) {
  std::set<std::string> names;
  for (int i = 0; i < kNumLmaFeatures; ++i) {
    const auto f = static_cast<LmaFeature>(i);
    names.insert(std::string(ToString(f)));
    EXPECT_EQ(LmaFeatureFromString(ToString(f)), f);
    EXPECT_FALSE(UnitOf(f).empty());
  }
  EXPECT_EQ(names.size(), 22u);
  EXPECT_EQ(UnitOf(F::kRHandVelocity), "w/s");
  EXPECT_EQ(UnitOf(F::kLHipJerk), "w/s^3");
  EXPECT_EQ(UnitOf(F::kHandsHipsArea), "w*b");
  EXPECT_THROW(LmaFeatureFromString("r_hand_speed"), InputError);
}

// ---- IntervalRecorder

// Frames whose features are all f(t) = 2 t + 1, with feature 0 missing at
// the frames listed.
std::vector<LmaFrame> LinearFrames(const std::vector<double>& t,
                                   const std::set<std::size_t>& missing0 = {}) {
  std::vector<LmaFrame> frames;
  for (std::size_t i = 0; i < t.size(); ++i) {
    LmaFrame f;
    f.t_s = t[i];
    for (auto& v : f.values) v = 2.0 * t[i] + 1.0;
    if (missing0.count(i)) f.values[0].reset();
    frames.push_back(f);
  }
  return frames;
}

TEST(IntervalRecorder, AtFiveFpsTakesTheLastFiveFrames) {
  const auto frames = LinearFrames({0.0, 0.2, 0.4, 0.6, 0.8, 1.0});
  IntervalRecorder recorder;
  const IntervalResult r = recorder.Record(frames, 1.0);
  ASSERT_EQ(r.status, IntervalStatus::kOk) << r.message;
  ASSERT_TRUE(r.interval.has_value());
  EXPECT_EQ(r.interval->NumPresent(), 22);
  const Eigen::VectorXd& v = *r.interval->values[3];
  ASSERT_EQ(v.size(), 5);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(v[i], 2.0 * (0.2 + 0.2 * i) + 1.0, 1e-12);
}

TEST(IntervalRecorder, ResamplesAVaryingFrameRateByTimestamp) {
  // Irregular frames; a linear feature is recovered at the grid times.
  const auto frames = LinearFrames({0.0, 0.13, 0.31, 0.52, 0.55, 0.77, 0.98, 1.05, 1.4});
  IntervalRecorder recorder;
  const IntervalResult r = recorder.Record(frames, 1.2);
  ASSERT_EQ(r.status, IntervalStatus::kOk) << r.message;
  const Eigen::VectorXd& v = *r.interval->values[0];
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(v[i], 2.0 * (0.4 + 0.2 * i) + 1.0, 1e-12);
}

TEST(IntervalRecorder, FeatureMissingInABracketingFrameIsMissing) {
  const std::vector<double> t = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2};
  IntervalRecorder recorder;
  // Missing at frame 3 (0.6 s): inside the interval ending at 1.0 s.
  const auto frames = LinearFrames(t, {3});
  const IntervalResult inside = recorder.Record(frames, 1.0);
  ASSERT_EQ(inside.status, IntervalStatus::kOk);
  EXPECT_FALSE(inside.interval->values[0].has_value());
  EXPECT_TRUE(inside.interval->values[1].has_value());
  EXPECT_EQ(inside.interval->NumPresent(), 21);
  // Missing at frame 0 only: the interval ending at 1.2 s does not use it.
  const IntervalResult outside = recorder.Record(LinearFrames(t, {0}), 1.2);
  ASSERT_EQ(outside.status, IntervalStatus::kOk);
  EXPECT_TRUE(outside.interval->values[0].has_value());
}

TEST(IntervalRecorder, UncoveredIntervalsAreNotComputable) {
  IntervalRecorder recorder;
  const auto frames = LinearFrames({0.0, 0.2, 0.4, 0.6, 0.8, 1.0});
  EXPECT_EQ(recorder.Record(frames, 0.6).status, IntervalStatus::kTooEarly);
  EXPECT_EQ(recorder.Record(frames, 1.1).status, IntervalStatus::kNoFrame);
  EXPECT_EQ(recorder.Record({}, 1.0).status, IntervalStatus::kNoFrame);
  const auto gappy = LinearFrames({0.0, 0.2, 0.4, 1.0, 1.2});
  const IntervalResult g = recorder.Record(gappy, 1.2);
  EXPECT_EQ(g.status, IntervalStatus::kGap);
  EXPECT_FALSE(g.interval.has_value());
  EXPECT_NE(g.message.find("max_gap_s"), std::string::npos) << g.message;
}

TEST(IntervalRecorder, RecordSlidingGivesOneResultPerFrame) {
  std::vector<double> t;
  for (int k = 0; k < 12; ++k) t.push_back(0.2 * k);
  IntervalRecorder recorder;
  const auto results = recorder.RecordSliding(LinearFrames(t));
  ASSERT_EQ(results.size(), 12u);
  for (int k = 0; k < 12; ++k) {
    EXPECT_EQ(results[k].status, k < 4 ? IntervalStatus::kTooEarly : IntervalStatus::kOk) << k;
  }
}

TEST(IntervalRecorder, RejectsBadStreams) {
  IntervalRecorder recorder;
  try {
    (void)recorder.Record(LinearFrames({0.0, 0.2, 0.2, 0.4}), 0.4);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)recorder.Record(LinearFrames({0.0, 0.4, 0.2}), 0.4), InputError);
  EXPECT_THROW((void)recorder.RecordSliding(LinearFrames({0.0, 0.4, 0.2})), InputError);
  EXPECT_THROW((void)recorder.Record(LinearFrames({0.0, 0.2}), std::nan("")), InputError);
}

TEST(IntervalRecorder, OptionsDefaultsValidAndBadRejected) {
  std::string why;
  EXPECT_TRUE(IntervalRecorder::Options{}.IsValid(&why));
  auto bad = [](auto mutate, const char* field) {
    IntervalRecorder::Options o;
    mutate(o);
    std::string w;
    EXPECT_FALSE(o.IsValid(&w)) << field;
    EXPECT_NE(w.find(field), std::string::npos) << w;
    EXPECT_THROW(IntervalRecorder{o}, std::invalid_argument);
  };
  bad([](auto& o) { o.interval_s = 0.0; }, "interval_s");
  bad([](auto& o) { o.num_samples = 1; }, "num_samples");
  bad([](auto& o) { o.max_gap_s = -1.0; }, "max_gap_s");
  bad([](auto& o) { o.time_tolerance_s = 0.5; }, "time_tolerance_s");
}

TEST(IntervalStatus, Names) {
  EXPECT_EQ(ToString(IntervalStatus::kOk), "ok");
  EXPECT_EQ(ToString(IntervalStatus::kGap), "gap");
}

}  // namespace
}  // namespace bcm::perception
